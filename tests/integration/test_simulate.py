"""``raildyn.simulate``: outputs with names and units, files, and the physics of short runs.

Physics checked against closed forms:

* constant speed: distance ``V t``, rotation angle ``V t / r`` (rolling);
* traction from 10 m/s at 5000 N m: the slip-free rigid estimate
  ``a = (T / r) / (M + I / r^2)`` = 0.995 m/s^2 (the thesis's 1.05 m/s^2 leaves out
  the wheelset's rotary inertia ``I / r^2`` = 620 kg); the wheel spins slightly
  faster than it rolls (negative slip);
* heavy braking: the axle equation ``I omega_dot = -T_b + r F`` with the creep force
  ``0 <= F <= mu N`` bounds the time to lock:
  ``I d_omega / T_b <= t_lock <= I d_omega / (T_b - r mu N)``;
* braking to a stop below the adhesion limit: rigid rolling, ``t = V0 / a``.
"""

from __future__ import annotations

import numpy as np
import pytest

import raildyn as rd
from raildyn.results import Results
from raildyn.results.variables import VARIABLES, required_names
from raildyn.scenarios.summaries import (
    interval_summary,
    rigid_rolling_acceleration,
    wheel_lock_summary,
)
from raildyn.simulation import events_of, run_scenario

SPIN_INERTIA = 112.0  # kg m^2, Table 4.2
TOTAL_MASS = 11200.0  # kg


@pytest.fixture(scope="module")
def model():
    return rd.vehicles.wheelset_in_bogie()


@pytest.fixture(scope="module")
def kink_run(model):
    # the five lines, shortened: kink 2 m ahead so that the wheelset meets it within 0.4 s
    scenario = rd.scenarios.ConstantSpeed(
        speed=25.0, disturbance=rd.scenarios.LateralKink(0.005, at=2.0)
    )
    return rd.simulate(model, scenario, t_end=0.4)


def test_every_required_variable_with_units(kink_run):
    dataset = kink_run.dataset
    for name in (*required_names(), "applied_torque", "rolling_radius", "contact_angle"):
        assert name in dataset.variables, name
    for var in VARIABLES:
        if var.name in dataset.variables:
            assert dataset[var.name].attrs["units"] == var.unit
            assert dataset[var.name].attrs["long_name"] == var.long_name
    assert kink_run.time[-1] == pytest.approx(0.4)
    assert np.allclose(np.diff(kink_run.time), 0.01)  # output interval, no duplicates


def test_constant_speed_kinematics(kink_run):
    t = kink_run.time
    np.testing.assert_allclose(kink_run.distance, 25.0 * t, atol=1e-9)
    radius = kink_run.series("rolling radius", "right")[0]
    spin = kink_run.series("wheelset spin speed")
    assert spin[0] == pytest.approx(25.0 / radius, rel=1e-9)
    # rotation angle: continuous (not wrapped) and the integral of the spin speed
    theta = kink_run.series("wheelset rotation angle")
    assert theta[-1] == pytest.approx(25.0 * 0.4 / radius, rel=1e-3)  # 23.5 rad, > 2 pi
    increments = 0.5 * (spin[1:] + spin[:-1]) * np.diff(t)
    np.testing.assert_allclose(np.diff(theta), increments, rtol=1e-4)


def test_kink_moves_the_wheelset_left(kink_run):
    y = kink_run.series("wheelset lateral displacement")
    x = kink_run.distance
    assert np.max(np.abs(y[x < 1.0])) < 1e-9  # ahead of the kink the track is straight
    assert y[-1] > 0.003  # the track has moved 5 mm to the left under it
    left, right = (kink_run.series("contact point lateral position", c) for c in ("left", "right"))
    np.testing.assert_allclose(left - right, 1.137, atol=0.01)  # both rails moved together
    assert np.max(kink_run.series("constraint violation")) < 1e-9


def test_results_write_and_read_back(kink_run, tmp_path):
    paths = kink_run.save(tmp_path)
    assert [p.name for p in paths] == ["results.nc", "results.csv"]
    back = Results.from_netcdf(tmp_path / "results.nc")
    np.testing.assert_array_equal(
        back.series("normal force", "left"), kink_run.series("normal force", "left")
    )
    lines = (tmp_path / "results.csv").read_text().splitlines()
    header = next(line for line in lines if not line.startswith("#"))  # after the metadata
    assert "wheelset_lateral_displacement_m" in header and "normal_force_right_N" in header


def test_traction_accelerates_like_rigid_rolling(model):
    scenario = rd.scenarios.TorqueSequence(10.0, [(0.0, 5000.0)])
    results = rd.simulate(model, scenario, t_end=1.0, output_interval=0.02)
    speed = results.series("forward speed")
    radius = float(np.mean(results.series("rolling radius", "right")))
    expected = rigid_rolling_acceleration(5000.0, radius, TOTAL_MASS, SPIN_INERTIA)
    # the frame, on springs, follows the wheelset within 0.3 s (damping ratio ~0.5)
    measured = (speed[-1] - speed[0]) / 1.0
    assert measured == pytest.approx(expected, rel=2e-3)
    assert measured < 0.96 * rigid_rolling_acceleration(5000.0, radius, TOTAL_MASS)
    np.testing.assert_allclose(results.series("applied torque"), 5000.0)
    summary = interval_summary(results, 0.2, 1.0, radius)
    assert summary.slip_distance < 0.0  # traction: the wheel turns more than it rolls
    assert abs(summary.slip_distance) < 2e-3 * summary.distance
    assert results.series("longitudinal creep force", "right")[-1] > 0.0  # drives forward


@pytest.mark.parametrize("friction", [0.1, 0.3])
def test_heavy_braking_locks_within_the_axle_equation_bounds(model, friction):
    brake_at, brake = 0.05, 25e3
    scenario = rd.scenarios.HeavyBraking(
        brake_torque=brake, at=brake_at, friction=friction, stop_at_lock=True
    )
    results = rd.simulate(model, scenario, t_end=1.5)
    lock = wheel_lock_summary(results, brake_at)
    assert lock is not None, results.attrs["events"]
    assert results.partial is False and results.time[-1] == pytest.approx(lock.lock_time)
    spin = results.series("wheelset spin speed")
    spin_change = spin[0] - spin[-1]  # the lock is at omega r0 = 0.5 % of V: 0.25 rad/s
    radius = results.series("rolling radius", "right")[0]
    normal = np.max(
        results.series("normal force", "right") + results.series("normal force", "left")
    )
    assert 0.0 < spin[-1] < 0.3
    lower = SPIN_INERTIA * spin_change / brake
    upper = SPIN_INERTIA * spin_change / (brake - radius * friction * normal)
    assert lower < lock.time_to_lock <= upper * (1 + 1e-3)
    assert 20.0 < lock.speed_at_lock < 25.0  # thesis: still over 20 m/s at the lock
    names = [name for name, _ in events_of(results)]
    assert names == ["wheel lock"]


def test_run_scenario_from_a_file(tmp_path):
    case = tmp_path / "case.toml"
    case.write_text(
        """
[model]
friction = 0.25
[scenario]
type = "constant_speed"
speed = 20.0
[scenario.disturbance]
type = "bump"
amplitude = 0.002
length = 1.0
position = 1.0
[simulation]
t_end = 0.2
output_interval = 0.01
[output]
folder = "out"
formats = ["netcdf"]
plots = ["wheelset lateral displacement"]
plot_x = "time"
"""
    )
    results = run_scenario(case)
    assert (tmp_path / "out" / "results.nc").is_file()
    assert not (tmp_path / "out" / "results.csv").exists()
    assert (tmp_path / "out" / "wheelset_lateral_displacement.png").is_file()
    assert "friction 0.25" in results.attrs["model"]
    assert "bump 2 mm" in results.attrs["scenario"]
    assert results.time[-1] == pytest.approx(0.2)


def test_tfr_comparison_finds_run_scenario_and_nothing_is_written(tmp_path, monkeypatch):
    from raildyn.scenarios.config import validate_scenario
    from raildyn.studies.compare import run_inertial

    monkeypatch.chdir(tmp_path)
    config = validate_scenario(
        {
            "scenario": {"type": "torque_sequence", "initial_speed": 20.0, "torque": [[0, 500.0]]},
            "simulation": {"t_end": 0.1, "output_interval": 0.01},
        }
    )
    results, why = run_inertial(config)
    assert why == ""
    assert results.time[-1] == pytest.approx(0.1)
    np.testing.assert_allclose(results.series("applied torque"), 500.0)
    assert list(tmp_path.iterdir()) == []  # write=False: the caller writes its own files


@pytest.mark.slow
def test_braking_to_a_stop_is_not_a_lock(model):
    # 2000 N m from 0.25 m/s: 4.7 kN of braking force, far below the 33 kN of adhesion.
    # The creep stiffness grows like 1/V towards rest, so the explicit DOP853 needs ~1e5
    # steps to get there; the implicit BDF about 40 times fewer.
    scenario = rd.scenarios.TorqueSequence(0.25, [(0.0, -2000.0)])
    results = rd.simulate(model, scenario, 1.0, method="BDF")
    (name, stop), *_ = events_of(results)
    assert name == "wheelset stopped"
    radius = results.series("rolling radius", "right")[0]
    deceleration = rigid_rolling_acceleration(2000.0, radius, TOTAL_MASS, SPIN_INERTIA)
    assert stop == pytest.approx(0.25 / deceleration, rel=2e-3)
    assert abs(results.series("forward speed")[-1]) < 1e-9
