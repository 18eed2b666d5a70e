"""The core issue's tests on the reference case (thesis ch. 4).

* at rest each wheel carries half the total weight, (1200 + 10000) kg * 9.81 / 2
  = 54.94 kN, as the vertical component of its contact force (normal plus
  tangential); the normal force itself is ``W / (2 cos delta)`` on the 1:20 cone;
* the centred wheelset touches the rails 1140 +- 5 mm apart (thesis: 1140 mm;
  the stand-in profiles give 1137.0 mm);
* DOF report: 28 coordinates, 8 surface parameters, 27 constraints, 9 DOF, 63 x 63
  (28 constraints, 8 DOF, 64 x 64 at constant speed);
* straight running at 15 m/s on a perfect track stays centred (< 1e-9 m) with a
  constraint violation below 1e-9 m;
* a failing integration raises IntegrationError naming the time and the cause,
  and keeps and saves the results up to that time.
"""

from __future__ import annotations

import numpy as np
import pytest

import raildyn as rd
from raildyn.conventions import GRAVITY, Side
from raildyn.errors import IntegrationError, ParameterError
from raildyn.railway.vehicles import RigidBodyInertia, SpringDamper, Suspension
from raildyn.railway.vehicles.outputs import wheel_contact_forces
from raildyn.results import Results

WEIGHT = (1200.0 + 10000.0) * GRAVITY  # N, wheelset + bogie frame


@pytest.fixture(scope="module")
def model():
    return rd.vehicles.wheelset_in_bogie()


@pytest.fixture(scope="module")
def at_rest(model):
    q, s = model.static_state()
    system = model.system
    qd, sd = np.zeros(system.n_q), np.zeros(system.n_s)
    multipliers = system.solve(0.0, q, s, qd, sd)[2]
    return q, s, qd, sd, multipliers


def test_each_wheel_carries_half_the_weight_at_rest(model, at_rest):
    forces = wheel_contact_forces(model, 0.0, *at_rest)
    assert WEIGHT / 2.0 == pytest.approx(54.9e3, rel=1e-3)
    np.testing.assert_allclose(forces[:, 2], WEIGHT / 2.0, rtol=1e-3)
    # no lateral resultant on the wheelset: the two lateral components cancel
    assert forces[0, 1] + forces[1, 1] == pytest.approx(0.0, abs=1e-6 * WEIGHT)


def test_normal_force_at_rest_is_half_weight_over_cos_contact_angle(model, at_rest):
    for state in model.creep_forces.states(0.0, *at_rest):
        delta = state.kinematics.contact_angle
        assert delta == pytest.approx(np.arctan(1.0 / 20.0), abs=1e-3)  # cone on 1:20 head
        assert state.normal_force == pytest.approx(WEIGHT / (2.0 * np.cos(delta)), rel=1e-3)
        assert state.creep_force == (0.0, 0.0, 0.0)  # nothing rolls


def test_centred_wheelset_and_contact_distance(model, at_rest):
    q = at_rest[0]
    ws = model.coordinates("wheelset")
    assert abs(q[ws.start + 1]) < 1e-12
    yaw, _, roll = model.body_angles(q, "wheelset")
    assert abs(yaw) < 1e-12 and abs(roll) < 1e-12
    right, left = model.creep_forces.states(0.0, *at_rest)
    distance = left.kinematics.point[1] - right.kinematics.point[1]
    assert distance == pytest.approx(1.140, abs=0.005)  # thesis, 1140 mm
    # A 1:20 cone on a head inclined 1:20 touches where the inclined crown's normal is
    # tilted by exactly 1/20: the head's own crown point, the rail frame's origin. So the
    # contact points sit at the rail origins, placed by the gauge point alone.
    from raildyn.railway.reference_case import reference_track

    placement = reference_track().placement(Side.LEFT)
    assert distance == pytest.approx(2 * placement.lateral_offset, abs=1e-9)
    assert right.kinematics.point[1] == pytest.approx(-left.kinematics.point[1], abs=1e-12)


def test_dof_report(model):
    report = model.dof_report()
    assert [report[k] for k in ("coordinates", "surface_parameters", "constraints")] == [28, 8, 27]
    assert (report["dof"], report["augmented_size"]) == (9, 63)
    constant = model.rebuild(constant_speed=15.0).dof_report()
    assert (constant["constraints"], constant["dof"], constant["augmented_size"]) == (28, 8, 64)


def _straight_run(model, t_end):
    results = rd.simulate(model, rd.scenarios.ConstantSpeed(15.0), t_end, output_interval=0.01)
    assert not results.partial
    assert results.time[-1] == pytest.approx(t_end)
    for name in ("wheelset lateral displacement", "bogie frame lateral displacement"):
        assert np.max(np.abs(results.series(name))) < 1e-9, name
    assert np.max(np.abs(results.series("wheelset yaw angle"))) < 1e-9
    assert np.max(results.series("constraint violation")) < 1e-9
    np.testing.assert_allclose(results.series("forward speed"), 15.0, rtol=1e-9)
    np.testing.assert_allclose(results.distance, 15.0 * results.time, rtol=1e-9, atol=1e-9)
    return results


def test_straight_running_stays_centred(model):
    _straight_run(model, 1.0)


@pytest.mark.slow
def test_straight_running_stays_centred_for_10_s(model):
    _straight_run(model, 10.0)


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"wheelset": RigidBodyInertia(-1200.0, 720.0, 112.0, 720.0)}, "wheelset.mass"),
        # principal moments 720, 112, 2000 violate the triangle inequality: no real body
        ({"bogie_frame": RigidBodyInertia(1e4, 720.0, 112.0, 2000.0)}, "bogie_frame.inertia"),
        (
            {"suspension": Suspension(lateral=SpringDamper(-8e4, 6e3))},
            "suspension.lateral.stiffness",
        ),
    ],
)
def test_bad_parameters_are_named_before_integration(changes, field):
    with pytest.raises(ParameterError) as info:
        rd.vehicles.wheelset_in_bogie(**changes)
    assert info.value.name == field


def test_profiles_that_do_not_meet_are_named():
    from raildyn.contact.layout import Track
    from raildyn.errors import ContactError
    from raildyn.railway.reference_case import reference_track

    wide = Track(rail=reference_track().rail, gauge=1.435, inclination=1.0 / 20.0)
    # the reference wheels (contact 1137 mm apart) cannot reach the heads of a 1435 mm track
    with pytest.raises(ContactError, match=r"right rail: .*outside the rail profile"):
        rd.vehicles.wheelset_in_bogie(track=wide)


def test_bad_model_and_scenario_are_named(model):
    from raildyn.errors import ScenarioError

    with pytest.raises(ParameterError, match="model"):
        rd.simulate("reference", rd.scenarios.ConstantSpeed(15.0), 1.0)
    with pytest.raises(ScenarioError, match=r"scenario\.type"):
        rd.simulate(model, {"speed": 15.0}, 1.0)
    with pytest.raises(ParameterError, match="output_interval"):
        rd.simulate(model, rd.scenarios.ConstantSpeed(15.0), 1.0, output_interval=2.0)


@pytest.mark.parametrize("t_end", [0.0, -1.0, float("nan")])
def test_bad_end_time(model, t_end):
    with pytest.raises(ParameterError, match="t_end"):
        rd.simulate(model, rd.scenarios.ConstantSpeed(15.0), t_end)


# ---------------------------------------------------- failure keeps the results
class _FailingTorque:
    """A torque sequence whose torque turns NaN at ``fail_at`` (s): an integration failure."""

    def __init__(self, fail_at):
        self.inner = rd.scenarios.TorqueSequence(15.0, [(0.0, 1000.0)])
        self.fail_at = fail_at
        self.initial_speed = 15.0

    def torque(self, t):
        return float("nan") if t >= self.fail_at else 1000.0

    def configure(self, model):
        return model.rebuild(constant_speed=None, torque=self.torque)

    def events(self, model):
        return []

    def describe(self):
        return "torque that fails"


def test_failed_integration_keeps_and_saves_results(model, tmp_path):
    with pytest.raises(IntegrationError) as info:
        rd.simulate(model, _FailingTorque(0.105), 0.3, output_interval=0.01, out=tmp_path)
    error = info.value
    assert 0.09 < error.time <= 0.105 + 1e-9
    assert "torque" in error.cause
    results = error.results
    assert isinstance(results, Results) and results.partial
    assert results.failure.time == pytest.approx(error.time)
    assert results.time[-1] <= error.time + 1e-12
    assert results.time[-1] >= 0.09  # everything up to the last output before the failure
    saved = Results.from_netcdf(tmp_path / "results.nc")
    assert saved.partial and saved.failure.cause == error.cause
    np.testing.assert_array_equal(saved.time, results.time)
    assert (tmp_path / "results.csv").is_file()


def test_interrupted_run_is_kept_and_marked(model, tmp_path):
    calls = []

    def progress(t, t_end):
        calls.append(t)
        if len(calls) == 3:
            raise KeyboardInterrupt

    results = rd.simulate(
        model, rd.scenarios.ConstantSpeed(15.0), 1.0, progress=progress, out=tmp_path
    )
    assert results.partial and results.failure.cause == "interrupted"
    assert results.time[-1] == pytest.approx(calls[-1])
    assert Results.from_netcdf(tmp_path / "results.nc").failure.cause == "interrupted"
