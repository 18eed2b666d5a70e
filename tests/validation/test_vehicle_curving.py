"""Issue 10: a rigid two-axle bogie in steady curving, built from the vehicle templates.

The bogie of :func:`raildyn.vehicle.rigid_bogie` (primary axes in the frame) on a
left-hand curve of R = 3000 m with 20 mm cant (:mod:`raildyn.validation.vehicle_curving`):

* its wheelsets' lateral shifts and angles of attack against the linear steady-curving
  theory (:mod:`raildyn.vehicle.steady_curving`: primary yaw and lateral stiffness,
  Kalker's linear creep), within 5 %, at the balance speed and 1.3 times it;
* the balance of the whole vehicle: the lateral contact forces of the track on it, in the
  track plane, sum to zero at the balance speed (to well within the curving forces the
  wheelsets carry, which are thousands of newtons and opposite), and to ``m (V^2/R
  cos(phi) - g sin(phi))`` above it.
"""

from __future__ import annotations

import numpy as np
import pytest

from raildyn.validation.vehicle_curving import BOGIE_RADIUS, bogie_curving_run


@pytest.fixture(scope="module")
def at_balance():
    return bogie_curving_run(BOGIE_RADIUS, 1.0, duration=3.0)


@pytest.fixture(scope="module")
def above_balance():
    return bogie_curving_run(BOGIE_RADIUS, 1.3, duration=3.0)


@pytest.mark.parametrize("run_name", ["at_balance", "above_balance"])
def test_steady_curving_matches_linear_theory(run_name, request):
    run = request.getfixturevalue(run_name)
    assert run["status"] == "completed"
    assert run["shift_change"] < 2e-5  # steady: < 0.02 mm over the last 0.5 s
    # the wheelsets run well outside the pure-rolling line (-1.5 mm here): the primary
    # yaw stiffness holds them against steering
    pure_rolling = -0.425 * run["contact"]["l0"] / (run["contact"]["conicity"] * BOGIE_RADIUS)
    assert np.all(run["shift"] < 2.0 * pure_rolling)
    np.testing.assert_allclose(run["shift"], run["theory_shift"], rtol=0.05)
    np.testing.assert_allclose(run["attack"], run["theory_attack"], rtol=0.05)


def test_a_curve_that_needs_the_flange_stops_the_run_at_the_flange():
    # R 2000 m would need 10.4 mm of shift, beyond the 9.4 mm where the flange meets the
    # rail: the one-point contact cannot carry it, so the run stops there (it ran on,
    # through the rail, before the curving runs had the penetration check).
    run = bogie_curving_run(2000.0, 1.0, duration=3.0)
    assert run["status"] == "event"
    assert run["shift"][0] < -0.009


def test_net_lateral_force_vanishes_at_the_balance_speed(at_balance):
    curving_forces = np.abs(at_balance["Y"])
    assert np.all(curving_forces > 1e3)  # the wheelsets are steered by the rails
    assert at_balance["Y"][0] * at_balance["Y"][1] < 0.0
    assert abs(at_balance["Y_total"]) < 0.005 * curving_forces.max()


def test_wheelsets_carry_the_unbalanced_force_above_balance(above_balance):
    expected = above_balance["expected_total"]
    assert expected > 1e3
    assert above_balance["Y_total"] == pytest.approx(expected, rel=0.01)
    assert above_balance["Y_total"] == pytest.approx(above_balance["first_order_total"], rel=0.01)


@pytest.mark.parametrize("run_name", ["at_balance", "above_balance"])
def test_the_tfr_model_of_the_same_bogie_curves_as_the_inertial_one(run_name, request):
    # Issue 10: the two formulations from one description agree within 5 % (shifts,
    # angles of attack and wheel forces) on a large-radius curve.
    from raildyn.validation.formulations import largest_relative_difference, tfr_steady_curving
    from raildyn.validation.vehicle_curving import BOGIE_CANT, BOGIE_CANT_BASE, _curve
    from raildyn.vehicle import rigid_bogie

    run = request.getfixturevalue(run_name)
    steady = tfr_steady_curving(rigid_bogie(), _curve(BOGIE_RADIUS, BOGIE_CANT, BOGIE_CANT_BASE),
                                run["speed"])  # fmt: skip
    for key in ("shift", "attack", "Y"):
        assert largest_relative_difference(steady[key], run[key]) < 0.05, key


def test_the_coach_hunts_at_one_wavelength_in_both_formulations():
    # Issue 10: hunting wavelength within 3 % (the coach on the coned stand-in, one
    # contact geometry in both; measured 32.49 m inertial, 32.85 m TFR at 30 m/s).
    from raildyn.validation.formulations import hunting_wavelengths
    from raildyn.validation.vehicle_curving import coach_on_the_coned_stand_in

    inertial, tfr = hunting_wavelengths(coach_on_the_coned_stand_in(), 30.0)
    assert 20.0 < inertial < 60.0  # a hunting wavelength, not another mode
    assert tfr == pytest.approx(inertial, rel=0.03)
