"""Scenario objects: disturbances, torque sequences, presets, configuration of the model."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import raildyn as rd
from raildyn.conventions import SIDES
from raildyn.errors import ParameterError, ScenarioError
from raildyn.railway.irregularities import LateralBump as RailBump
from raildyn.railway.irregularities import LateralRamp
from raildyn.scenarios import (
    ConstantSpeed,
    HeavyBraking,
    LateralBump,
    LateralKink,
    PiecewiseLinearTorque,
    TorqueSequence,
    reference_scenarios,
    reference_traction_braking,
    scenario_from_config,
)
from raildyn.scenarios.config import TorqueSequenceScenario, load_scenario_file
from raildyn.scenarios.summaries import rigid_rolling_acceleration

EXAMPLES = Path(__file__).resolve().parents[3] / "examples" / "scenarios"


@pytest.fixture(scope="module")
def model():
    return rd.vehicles.wheelset_in_bogie()


# ------------------------------------------------------------------ disturbances
def test_kink_moves_both_rails_by_the_amplitude():
    kink = LateralKink(0.005, at=20.0, length=2.0)
    rails = kink.irregularities()
    assert set(rails) == set(SIDES)
    x = np.array([0.0, 19.99, 20.0, 21.0, 22.0, 50.0])
    expected = LateralRamp(0.005, 20.0, 2.0)(x)
    for side in SIDES:
        np.testing.assert_array_equal(rails[side](x), expected)
    # before: straight; halfway: half the shift (the smoothstep is odd about xi = 1/2); after: all
    np.testing.assert_allclose(rails[SIDES[0]](x), [0, 0, 0, 0.0025, 0.005, 0.005], atol=1e-15)
    assert kink.equilibrium == 0.005


def test_bump_returns_to_the_straight_track():
    bump = LateralBump(-0.002, at=5.0, length=4.0)
    shape = bump.irregularities()[SIDES[1]]
    np.testing.assert_array_equal(shape([6.0, 7.0]), RailBump(-0.002, 5.0, 4.0)([6.0, 7.0]))
    np.testing.assert_allclose(shape([5.0, 7.0, 9.0, 20.0]), [0.0, -0.002, 0.0, 0.0], atol=1e-15)
    assert bump.equilibrium == 0.0


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: LateralKink(0.0, at=1.0), "disturbance.amplitude"),
        (lambda: LateralKink(0.005, at=1.0, length=-2.0), "disturbance.length"),
        (lambda: LateralBump(0.005, at=float("nan"), length=1.0), "disturbance.at"),
        (lambda: ConstantSpeed(-15.0), "speed"),
        (lambda: ConstantSpeed(15.0, disturbance=0.005), "disturbance"),
        (lambda: TorqueSequence(0.0, [(0.0, 1.0)]), "initial_speed"),
        (lambda: TorqueSequence(10.0, []), "points"),
        (lambda: TorqueSequence(10.0, [(1.0, 0.0), (0.5, 1.0)]), "points[1].time"),
        (lambda: TorqueSequence(10.0, [(0.0, float("inf"))]), "points[0].torque"),
        (lambda: HeavyBraking(brake_torque=-1.0), "brake_torque"),
        (lambda: HeavyBraking(friction=0.0), "friction"),
    ],
)
def test_bad_input_names_the_field(make, field):
    with pytest.raises(ParameterError) as info:
        make()
    assert info.value.name == field


# ------------------------------------------------------------------ torque
def test_reference_torque_sequence_values():
    torque = reference_traction_braking().torque
    times = [0.0, 7.5, 14.999, 15.0, 18.0, 20.999, 21.0, 30.0, 31.0, 40.0]
    expected = [5000, 5000, 5000, 0, 0, 0, -5000, -5000, 0, 0]
    assert [torque(t) for t in times] == expected
    assert torque.breakpoints == (0.0, 15.0, 21.0, 31.0)


def test_torque_is_linear_between_points_and_held_outside():
    torque = PiecewiseLinearTorque(((1.0, 0.0), (3.0, 1000.0), (5.0, -1000.0)))
    assert torque(0.0) == 0.0
    assert torque(2.0) == pytest.approx(500.0)
    assert torque(4.5) == pytest.approx(-500.0)
    assert torque(9.0) == -1000.0


def test_torque_matches_the_scenario_file_rule():
    points = [[0.0, 100.0], [2.0, 300.0], [2.0, -50.0], [4.0, 0.0], [7.0, 250.0]]
    section = TorqueSequenceScenario(type="torque_sequence", initial_speed=10.0, torque=points)
    scenario = scenario_from_config(section)
    for t in np.linspace(-1.0, 9.0, 101):
        assert scenario.torque(t) == pytest.approx(section.torque_at(t), abs=1e-9)


def test_heavy_braking_preset():
    brake = HeavyBraking(friction=0.1)
    assert brake.initial_speed == 25.0
    assert brake.friction == 0.1
    assert brake.torque(1.999) == 0.0
    assert brake.torque(2.0) == -25e3
    assert brake.limit(2.0) == 25e3
    assert not brake.stop_at_lock  # a friction brake holds the locked wheel: the run goes on


def test_reference_scenarios_are_the_thesis_runs():
    runs = reference_scenarios()
    assert {runs[f"constant_{v}"].speed for v in (15, 25, 30)} == {15.0, 25.0, 30.0}
    assert runs["braking_from_32"].initial_speed == 32.0
    assert runs["braking_from_32"].torque(2.6) < 0.0 < runs["traction_from_20"].torque(2.6)
    assert runs["traction_from_20"].torque(2.4) == 0.0
    assert runs["heavy_braking_mu_0.1"].friction == 0.1


def test_rigid_rolling_estimate_of_the_thesis():
    # 5000 N m, r = 0.425 m, 11 200 kg: 1.05 m/s^2 (thesis), 0.995 with I = 112 kg m^2
    assert rigid_rolling_acceleration(5000.0, 0.425, 11200.0) == pytest.approx(1.0504, abs=1e-4)
    assert rigid_rolling_acceleration(5000.0, 0.425, 11200.0, 112.0) == pytest.approx(
        5000.0 / 0.425 / (11200.0 + 112.0 / 0.425**2)
    )


# ------------------------------------------------------------------ scenario files
def test_example_files_become_scenario_objects():
    kink_case = scenario_from_config(
        load_scenario_file(EXAMPLES / "reference_15ms_kink.toml").scenario
    )
    assert isinstance(kink_case, ConstantSpeed)
    assert kink_case.speed == 15.0
    assert kink_case.disturbance == LateralKink(0.005, at=20.0, length=2.0)
    torque_case = scenario_from_config(
        load_scenario_file(EXAMPLES / "traction_braking.toml").scenario
    )
    assert isinstance(torque_case, TorqueSequence)
    assert torque_case.disturbance is None
    reference = reference_traction_braking()
    for t in np.linspace(0.0, 35.0, 141):
        assert torque_case.torque(t) == reference.torque(t)


def test_unknown_section_is_a_scenario_error():
    with pytest.raises(ScenarioError, match=r"scenario\.type"):
        scenario_from_config(object())


# ------------------------------------------------------------------ configure
def test_constant_speed_adds_the_speed_constraint(model):
    configured = ConstantSpeed(15.0, LateralKink(0.005, at=20.0)).configure(model)
    report = configured.dof_report()
    assert (report["dof"], report["augmented_size"]) == (8, 64)
    assert configured.constant_speed == 15.0
    assert set(configured.irregularities) == set(SIDES)
    # the static pose at x = 0 does not depend on a kink 20 m ahead: carried over
    np.testing.assert_array_equal(configured.static_pose[0], model.static_state()[0])


def test_torque_sequence_sets_torque_and_friction(model):
    configured = HeavyBraking(friction=0.1).configure(model)
    report = configured.dof_report()
    assert (report["dof"], report["augmented_size"]) == (9, 63)
    assert configured.parameters.friction == 0.1
    assert configured.torque is None and configured.brake(3.0) == 25e3
    names = [event.name for event in HeavyBraking().events(configured)]
    assert names == ["wheel lock", "wheelset stopped", "speed floor", "flange contact"]


def test_scenario_objects_accept_config_disturbances():
    from raildyn.scenarios.config import BumpDisturbance, NoDisturbance

    section = BumpDisturbance(type="bump", amplitude=0.002, length=3.0, position=10.0)
    assert ConstantSpeed(20.0, section).disturbance == LateralBump(0.002, at=10.0, length=3.0)
    assert TorqueSequence(20.0, [(0, 0)], NoDisturbance(type="none")).disturbance is None


@pytest.mark.parametrize("shape", ["LateralKink", "LateralBump"])
def test_a_disturbance_behind_the_start_is_rejected(shape):
    from raildyn import scenarios
    from raildyn.errors import ParameterError

    with pytest.raises(ParameterError, match=r"disturbance\.at"):
        getattr(scenarios, shape)(0.005, at=-1.0, length=2.0)
