"""Linearisation of the inertial-frame model about steady rolling (raildyn.studies.linear).

Checks: the chart's angle kinematics against finite differences; modes that have closed
forms (frame bounce, longitudinal and roll on the primary suspension, with the wheelset
held on the rails and at constant speed); the hunting mode against the independently
formulated TFR linear model (raildyn.tfr.linear) on the same contact geometry.
"""

import numpy as np
import pytest

from raildyn.errors import ParameterError
from raildyn.multibody.rotations import g_matrix
from raildyn.railway.vehicles import wheelset_in_bogie
from raildyn.railway.vehicles.parameters import WheelsetInBogieParameters
from raildyn.studies import linear

PARAMS = WheelsetInBogieParameters()
FRAME_MASS = 10000.0  # Table 4.2
K_X, C_X = 2 * 20e4, 2 * 10e3  # Table 4.1, both sides
K_Z, C_Z = 2 * 5e4, 2 * 4e3
HALF_SPACING = 0.35


@pytest.fixture(scope="module")
def model_15():
    return wheelset_in_bogie(constant_speed=15.0)


@pytest.fixture(scope="module")
def modes_15(model_15):
    return linear.modes(model_15)


def test_zxy_angles_round_trip():
    angles = np.array([0.3, -0.2, 2.5])
    theta = linear.quaternion_zxy(*angles)
    assert np.linalg.norm(theta) == pytest.approx(1.0)
    np.testing.assert_allclose(linear.angles_zxy(theta), angles, atol=1e-12)


def test_angular_velocity_matrix_and_bias_match_finite_differences():
    a0, rate, accel = np.array([0.1, 0.05, 1.0]), np.array([0.3, -0.4, 35.0]), np.array([1, 2, -3])

    def angles(t):
        return a0 + rate * t + 0.5 * accel * t**2

    def omega(t, h=1e-6):  # omega = 2 G theta_dot (inertial), theta_dot by differences
        theta_dot = linear.quaternion_zxy(*angles(t + h)) - linear.quaternion_zxy(*angles(t - h))
        return 2.0 * g_matrix(linear.quaternion_zxy(*angles(t))) @ theta_dot / (2 * h)

    t_matrix = linear.angular_velocity_matrix(a0[0], a0[1])
    np.testing.assert_allclose(omega(0.0), t_matrix @ rate, rtol=1e-7, atol=1e-7)
    h = 1e-4
    omega_dot = (omega(h) - omega(-h)) / (2 * h)
    expected = t_matrix @ accel + linear.angular_velocity_bias(a0[0], a0[1], rate)
    np.testing.assert_allclose(omega_dot, expected, rtol=1e-5, atol=1e-4)


def test_chart_reproduces_the_rolling_state_and_it_is_steady(model_15):
    chart = linear.SteadyRollingChart(model_15)
    y0 = model_15.initial_state(15.0)
    np.testing.assert_allclose(chart.state(np.zeros(8), np.zeros(8)), y0, atol=1e-14)
    lin = linear.linearise(model_15)
    assert lin.matrix.shape == (16, 16)
    assert np.max(np.abs(lin.reference_acceleration)) < 1e-9


def test_perturbed_state_satisfies_the_constraints(model_15):
    chart = linear.SteadyRollingChart(model_15)
    p = np.array([2e-3, 1e-3, 1e-3, 2e-4, 1e-3, 1e-3, 1e-3, 0.3])
    y = chart.state(p, 1e-2 * np.ones(8))
    system = model_15.system
    q, s, qd, sd = system.unpack(y)
    c, jac, c_t = system.position_level(q, s, 0.0)
    assert np.max(np.abs(c)) < 1e-12
    assert np.max(np.abs(jac @ np.concatenate((qd, sd)) + c_t)) < 1e-10


def _mode_on(modes, coordinate):
    row = modes.coordinates.index(coordinate)
    k = int(np.argmax(np.abs(modes.shapes[row]) * (modes.eigenvalues.imag > 0)))
    return modes.eigenvalues[k]


def _damped_oscillator(stiffness, damping, inertia):
    sigma = -damping / (2 * inertia)
    return complex(sigma, np.sqrt(stiffness / inertia - sigma**2))


def test_frame_bounce_and_longitudinal_modes_are_the_spring_mass_closed_forms(modes_15):
    # Wheelset x prescribed and z on the rails: the frame bounces and surges on the
    # primary springs alone, s = -c/2m +- i sqrt(k/m - (c/2m)^2).
    bounce = _mode_on(modes_15, "bogie frame vertical displacement")
    surge = _mode_on(modes_15, "bogie frame longitudinal displacement")
    assert bounce == pytest.approx(_damped_oscillator(K_Z, C_Z, FRAME_MASS), rel=1e-6)
    assert surge == pytest.approx(_damped_oscillator(K_X, C_X, FRAME_MASS), rel=1e-6)


def test_frame_roll_mode_is_close_to_the_suspension_roll_closed_form(modes_15):
    # Roll stiffness and damping of the vertical elements 0.35 m either side: k b^2, c b^2
    # (each side); the frame's weight acts at the spring height, so this is the whole story
    # but for small lateral coupling.
    roll = _mode_on(modes_15, "bogie frame roll angle")
    expected = _damped_oscillator(K_Z * HALF_SPACING**2, C_Z * HALF_SPACING**2, 20000.0)
    assert roll == pytest.approx(expected, rel=2e-3)


def test_hunting_mode_agrees_with_the_tfr_linear_model(modes_15):
    from raildyn.studies import compare
    from raildyn.tfr import linear as tfr_linear

    table, _ = compare.reference_table()
    tfr = tfr_linear.modes(compare.tfr_model_for(compare.load_case("v15"), table), 15.0)
    k, j = modes_15.hunting(), tfr.hunting()
    assert modes_15.frequency[k] == pytest.approx(tfr.frequency[j], rel=0.01)
    assert modes_15.wavelength[k] == pytest.approx(tfr.wavelength[j], rel=0.01)
    assert modes_15.damping_ratio[k] == pytest.approx(tfr.damping_ratio[j], rel=0.15)
    # Wheelset-dominated mode: lateral and yaw with the frame following.
    assert abs(modes_15.shapes[0, k]) == pytest.approx(1.0)


def test_hunting_real_part_changes_sign_between_20_and_25_ms(model_15):
    assert linear.hunting_real_part(model_15, 20.0) < 0.0
    assert linear.hunting_real_part(model_15, 25.0) > 0.0


def test_root_locus_shapes_and_json(model_15):
    locus = linear.root_locus(model_15, [15.0, 25.0])
    assert locus.eigenvalues.shape[0] == 2
    assert locus.hunting_frequency[1] > locus.hunting_frequency[0]
    assert locus.hunting_damping[1] < 0.0 < locus.hunting_damping[0]
    data = locus.as_dict()
    assert len(data["eigenvalues_per_s"]) == 2


def test_model_without_speed_and_bad_speed_are_rejected(model_15):
    with pytest.raises(ParameterError, match="constant_speed"):
        linear.SteadyRollingChart(wheelset_in_bogie())
    with pytest.raises(ParameterError, match="speed"):
        linear.linearise(model_15, speed=-3.0)
    with pytest.raises(ParameterError, match="speed_range"):
        linear.critical_speed(model_15, speed_range=(30.0, 20.0))
