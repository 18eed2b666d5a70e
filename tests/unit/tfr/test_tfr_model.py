"""Nonlinear TFR model: signs of the creep forces, agreement with its linearisation."""

import numpy as np
import pytest

from raildyn.errors import ParameterError
from raildyn.results import metrics
from raildyn.tfr import linear
from raildyn.tfr.model import N_DOF, TFRModel
from raildyn.tfr.simulate import initial_state, simulate_tfr
from raildyn.tfr.speed import SpeedProfile
from raildyn.tfr.tables import conical_table


@pytest.fixture(scope="module")
def model():
    return TFRModel(conical_table(0.054))


def test_a_wheelset_shifted_left_is_steered_back_to_the_centre(model):
    # Shifted left, the left wheel rolls on the larger radius, runs ahead, and the
    # wheelset yaws to the right (psi'' < 0); yawed right while running forward the
    # lateral creep force pushes it to the right (y'' < 0).
    shifted = initial_state(lateral_displacement=0.002)
    rate = model.rhs(0.0, shifted, SpeedProfile(15.0))
    assert rate[N_DOF + 1] < 0.0
    yawed = initial_state(yaw_angle=-0.001)
    rate = model.rhs(0.0, yawed, SpeedProfile(15.0))
    assert rate[N_DOF] < 0.0
    contact = model.contact(shifted, 15.0)
    # rail minus wheel: the larger left wheel's circumference runs ahead, xi_x,L > 0
    np.testing.assert_allclose(
        contact.longitudinal_creepage, [-0.054 * 0.002 / 0.425, 0.054 * 0.002 / 0.425]
    )


def test_simulation_agrees_with_the_linear_hunting_mode(model):
    v = 15.0
    results = simulate_tfr(model, v, 12.0, initial=initial_state(0.002), output_step=0.005)
    y = results.series("wheelset_lateral_displacement")
    t = results.time
    mode = linear.modes(model, v)
    k = mode.hunting()
    wavelength = metrics.wavelength(results.distance, y)
    assert wavelength == pytest.approx(mode.wavelength[k], rel=0.01)
    # decay of the late oscillation (after the fast modes died out) at Re(s)
    late = t > 4.0
    rate = metrics.growth_rate(t[late], y[late])
    assert rate == pytest.approx(mode.eigenvalues[k].real, rel=0.1, abs=0.01)


def test_above_the_critical_speed_the_motion_grows(model):
    results = simulate_tfr(model, 30.0, 6.0, initial=initial_state(0.001), output_step=0.005)
    y = results.series("wheelset_lateral_displacement")
    t = results.time
    assert metrics.growth_rate(t[t > 2.0], y[t > 2.0]) > 0.0


def test_speed_samples_and_constant_speed_give_the_same_run(model):
    # The spline through constant samples differs from the constant by an ulp, which
    # changes the integrator's step choices: compare at a tight integration tolerance.
    tight = {"rtol": 1e-10, "atol": 1e-13}
    constant = simulate_tfr(model, 20.0, 2.0, initial=initial_state(0.002), **tight)
    sampled = simulate_tfr(
        model,
        (np.array([0.0, 1.0, 2.0]), np.full(3, 20.0)),
        2.0,
        initial=initial_state(0.002),
        **tight,
    )
    np.testing.assert_allclose(
        constant.series("wheelset_lateral_displacement"),
        sampled.series("wheelset_lateral_displacement"),
        atol=1e-11,
    )
    np.testing.assert_allclose(constant.distance[-1], 40.0, rtol=1e-9)


def test_bad_speed_names_the_field(model):
    with pytest.raises(ParameterError, match="speed"):
        simulate_tfr(model, -3.0, 1.0)
    with pytest.raises(ParameterError, match="t_end"):
        simulate_tfr(model, 10.0, 0.0)


def test_compiled_and_python_right_hand_sides_agree():
    from raildyn.railway.irregularities import LateralRamp
    from raildyn.tfr.creep_laws import creep_law
    from raildyn.tfr.simulate import _right_hand_side, track_alignment

    kink = LateralRamp(0.004, 5.0, 2.0)
    state = initial_state(0.003, yaw_angle=-0.002, lateral_velocity=0.05, start_distance=5.7)
    state[2:5] = [0.001, 0.0005, 0.002]
    state[7:10] = [-0.01, 0.003, 0.02]
    for law in ("kalker_linear", "polach"):
        model = TFRModel(conical_table(0.054, contact_angle=0.05), creep=creep_law(law))
        speed = SpeedProfile(17.0)
        compiled = _right_hand_side(model, speed, kink, track_alignment(kink))(0.0, state)
        python = model.rhs(0.0, state, speed, track_alignment(kink))
        np.testing.assert_allclose(compiled, python, rtol=1e-12, atol=1e-12)


def test_leaving_the_table_stops_the_run_with_partial_results(model):
    results = simulate_tfr(model, 35.0, 20.0, initial=initial_state(0.002))
    assert results.partial
    assert "left the contact table" in results.failure.cause
    assert results.time[-1] <= results.failure.time
    assert np.abs(results.series("wheelset_lateral_displacement")).max() <= 0.0095
