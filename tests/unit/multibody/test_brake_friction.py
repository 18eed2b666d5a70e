"""The friction brake: Coulomb friction about an axle, regularised by tanh.

Checks against closed forms: a braked free wheel decelerates at ``T_max / I``,
stops and stays stopped (no reversal); the work of the brake equals the kinetic
energy lost; with the reaction on a second free body the angular momentum about
the axis is conserved and both end at the common spin ``L / (I_1 + I_2)``.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import simpson

from raildyn.errors import ParameterError
from raildyn.integrate.solver import simulate
from raildyn.multibody.bodies import RigidBody
from raildyn.multibody.forces import (
    BRAKE_REGULARISATION_SPEED,
    AxisTorque,
    FrictionBrake,
    regularised_sign,
)
from raildyn.multibody.kernels import g_bar_mat
from raildyn.multibody.system import MultibodySystem

SPIN_INERTIA = 112.0  # kg m^2, the reference wheelset's axle (thesis Table 4.2)
LIMIT = 2000.0  # N m
OMEGA_START = 10.0  # rad/s


def _spinning(system, spins):
    """State with each body spinning about its y axis at ``spins[k]`` (rad/s)."""
    q, s = system.initial_state()
    qd = np.zeros(system.n_q)
    for k, spin in enumerate(spins):
        theta = q[7 * k + 3 : 7 * k + 7]
        qd[7 * k + 3 : 7 * k + 7] = 0.5 * g_bar_mat(theta).T @ np.array([0.0, spin, 0.0])
    return system.pack(q, s, qd, np.zeros(system.n_s))


def _spins(result, n_bodies, k=0):
    n_q = 7 * n_bodies
    out = []
    for y in result.y:
        theta, theta_dot = y[7 * k + 3 : 7 * k + 7], y[n_q + 7 * k + 3 : n_q + 7 * k + 7]
        out.append(2.0 * (g_bar_mat(theta) @ theta_dot)[1])
    return np.array(out)


@pytest.fixture(scope="module")
def free_wheel_run():
    wheel = RigidBody("wheel", 1200.0, [720.0, SPIN_INERTIA, 720.0])
    brake = FrictionBrake(wheel, [0, 1, 0], LIMIT)
    system = MultibodySystem([wheel], forces=[brake])
    y0 = _spinning(system, [OMEGA_START])
    result = simulate(system, y0, 1.5, rtol=1e-10, atol=1e-12, output_interval=1e-3)
    return system, brake, result


def test_free_wheel_decelerates_at_limit_over_inertia(free_wheel_run):
    _, _, result = free_wheel_run
    spin = _spins(result, 1)
    sliding = spin > 10.0 * BRAKE_REGULARISATION_SPEED  # tanh(10) = 1 - 4e-9: Coulomb
    expected = OMEGA_START - LIMIT / SPIN_INERTIA * result.t[sliding]
    np.testing.assert_allclose(spin[sliding], expected, rtol=1e-8)
    assert sliding.sum() > 440  # 0.45 s of the 0.56 s of sliding


def test_free_wheel_stops_and_stays_stopped(free_wheel_run):
    _, _, result = free_wheel_run
    spin = _spins(result, 1)
    stop = OMEGA_START * SPIN_INERTIA / LIMIT  # 0.56 s
    # no reversal: a constant -T_max would reach -17.9 rad/s by the end; what is left is
    # the integrator's error near zero (rtol 1e-10, atol 1e-12)
    assert spin.min() > -1e-8
    after = result.t > stop + 0.2
    # below omega_0 the decay is exponential with time constant I omega_0 / T_max = 11 ms:
    # 0.2 s later the wheel has practically stopped
    assert np.all(spin[after] < 1e-6)
    assert spin[result.t > stop - 0.05][0] > 0.5  # still turning shortly before


def test_brake_work_equals_kinetic_energy_lost(free_wheel_run):
    _, brake, result = free_wheel_run
    n_q = 7
    power = np.array([
        brake.torque(y[0:n_q], y[n_q + 0 : n_q + 7], t) * _spins_one(y)
        for t, y in zip(result.t, result.y, strict=True)
    ])  # fmt: skip
    dissipated = -simpson(power, x=result.t)
    spin = _spins(result, 1)
    kinetic_lost = 0.5 * SPIN_INERTIA * (spin[0] ** 2 - spin[-1] ** 2)
    assert np.all(power <= 0.0)  # the brake only dissipates
    assert dissipated == pytest.approx(kinetic_lost, rel=1e-4)
    assert kinetic_lost == pytest.approx(0.5 * SPIN_INERTIA * OMEGA_START**2, rel=1e-9)


def _spins_one(y):
    theta, theta_dot = y[3:7], y[10:14]
    return 2.0 * (g_bar_mat(theta) @ theta_dot)[1]


def test_reaction_body_conserves_angular_momentum():
    """Wheel braked against a frame free in space: I_w w_w + I_f w_f is conserved and the
    relative spin goes to zero (both turn at L / (I_w + I_f) in the end)."""
    wheel = RigidBody("wheel", 1200.0, [720.0, SPIN_INERTIA, 720.0])
    frame = RigidBody("frame", 10000.0, [20000.0, 1500.0, 20000.0])
    brake = FrictionBrake(wheel, [0, 1, 0], LIMIT, reaction_body=frame)
    system = MultibodySystem([wheel, frame], forces=[brake])
    y0 = _spinning(system, [OMEGA_START, 0.0])
    result = simulate(system, y0, 1.5, rtol=1e-10, atol=1e-12, output_interval=1e-2)
    wheel_spin, frame_spin = _spins(result, 2, 0), _spins(result, 2, 1)
    momentum = SPIN_INERTIA * wheel_spin + 1500.0 * frame_spin
    np.testing.assert_allclose(momentum, SPIN_INERTIA * OMEGA_START, rtol=1e-8)
    common = SPIN_INERTIA * OMEGA_START / (SPIN_INERTIA + 1500.0)
    assert wheel_spin[-1] == pytest.approx(common, abs=1e-6)
    assert frame_spin[-1] == pytest.approx(common, abs=1e-6)
    # while sliding, the relative deceleration is T (1/I_w + 1/I_f)
    relative = wheel_spin - frame_spin
    rate = LIMIT * (1.0 / SPIN_INERTIA + 1.0 / 1500.0)
    early = result.t < 0.3
    np.testing.assert_allclose(relative[early], OMEGA_START - rate * result.t[early], rtol=1e-8)


def test_sliding_brake_equals_an_axle_torque_of_minus_the_limit():
    rng = np.random.default_rng(7)
    wheel = RigidBody("wheel", 1200.0, [720.0, SPIN_INERTIA, 720.0])
    frame = RigidBody("frame", 10000.0, [20000.0, 15000.0, 20000.0])
    brake = FrictionBrake(wheel, [0, 1, 0], lambda t: 25e3 * t, reaction_body=frame)
    torque = AxisTorque(wheel, [0, 1, 0], lambda t: -25e3 * t, reaction_body=frame)
    theta = [v / np.linalg.norm(v) for v in rng.normal(size=(2, 4))]
    q = np.concatenate(([0, 0, 0], theta[0], [1, 2, 3], theta[1]))
    qd = np.zeros(14)
    qd[3:7] = 0.5 * g_bar_mat(theta[0]).T @ np.array([0.1, 58.0, -0.2])
    qd[10:14] = 0.5 * g_bar_mat(theta[1]).T @ np.array([0.01, 0.0, 0.02])
    assert brake.relative_spin(q, qd) > 50.0
    np.testing.assert_allclose(
        brake.generalized_forces(q, qd, 0.7), torque.generalized_forces(q, qd, 0.7), rtol=1e-12
    )


def test_torque_slope_at_zero_is_limit_over_regularisation_speed():
    wheel = RigidBody("wheel", 1200.0, [720.0, SPIN_INERTIA, 720.0])
    brake = FrictionBrake(wheel, [0, 1, 0], 25e3, regularisation_speed=0.2)
    q = np.array([0, 0, 0, 1.0, 0, 0, 0])

    def torque(spin):
        qd = np.zeros(7)
        qd[3:7] = 0.5 * g_bar_mat(q[3:7]).T @ np.array([0.0, spin, 0.0])
        return brake.torque(q, qd, 0.0)

    h = 1e-7
    assert (torque(h) - torque(-h)) / (2 * h) == pytest.approx(-25e3 / 0.2, rel=1e-9)
    assert torque(0.0) == 0.0
    # the stiffness the default costs on the reference wheelset: 1116 1/s < ~2000 1/s
    assert 25e3 / (BRAKE_REGULARISATION_SPEED * SPIN_INERTIA) < 2000.0
    assert regularised_sign(BRAKE_REGULARISATION_SPEED, BRAKE_REGULARISATION_SPEED) == (
        pytest.approx(np.tanh(1.0))
    )


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"limit": -1.0}, "brake.limit"),
        ({"limit": float("inf")}, "brake.limit"),
        ({"limit": 10.0, "regularisation_speed": 0.0}, "brake.regularisation_speed"),
        ({"limit": 10.0, "axis": [0, 0, 0]}, "brake.axis"),
    ],
)
def test_bad_parameters_raise_parameter_errors(kwargs, field):
    wheel = RigidBody("wheel", 1200.0, [720.0, SPIN_INERTIA, 720.0])
    axis = kwargs.pop("axis", [0, 1, 0])
    with pytest.raises(ParameterError, match=field.replace(".", r"\.")):
        FrictionBrake(wheel, axis, name="brake", **kwargs)


def test_bad_limit_function_raises_at_evaluation():
    wheel = RigidBody("wheel", 1200.0, [720.0, SPIN_INERTIA, 720.0])
    brake = FrictionBrake(wheel, [0, 1, 0], lambda t: float("nan"), name="brake")
    with pytest.raises(ParameterError, match=r"brake\.limit"):
        brake.generalized_forces(np.array([0, 0, 0, 1.0, 0, 0, 0]), np.zeros(7), 0.0)
