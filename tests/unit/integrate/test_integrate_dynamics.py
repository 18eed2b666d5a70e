"""Physics of the core + integrator against analytical results."""

import numpy as np
import pytest

from raildyn.conventions import GRAVITY
from raildyn.integrate.events import Event, coordinate_event
from raildyn.integrate.initial import consistent_initial_state
from raildyn.integrate.solver import simulate
from raildyn.multibody.bodies import RigidBody
from raildyn.multibody.constraints import PointOnSurface, RotationLock, SphericalJoint
from raildyn.multibody.forces import Gravity
from raildyn.multibody.kernels import g_bar_mat
from raildyn.multibody.rotations import from_axis_angle, rotation_matrix
from raildyn.multibody.system import MultibodySystem


def test_free_body_spinning_near_intermediate_axis_conserves_energy_and_momentum():
    """Torque-free body, J = diag(1, 2, 3) kg m^2, spin 2 rad/s about the intermediate
    axis with a 1e-3 rad/s perturbation: it tumbles (growth rate 1.15 /s) within 10 s.
    Kinetic energy and inertial angular momentum are constants of the motion."""
    body = RigidBody("top", 1.5, [1.0, 2.0, 3.0])
    system = MultibodySystem([body])
    theta0 = np.array([1.0, 0.0, 0.0, 0.0])
    omega_bar = np.array([1e-3, 2.0, 1e-3])
    theta_dot = 0.5 * g_bar_mat(theta0).T @ omega_bar  # omega_bar = 2 G_bar theta_dot
    qd = np.concatenate(([0.1, 0.0, 0.0], theta_dot))
    y0 = system.pack(np.concatenate(([0, 0, 0], theta0)), np.zeros(0), qd, np.zeros(0))
    result = simulate(system, y0, 10.0, method="DOP853", rtol=1e-12, atol=1e-12,
                      output_interval=0.05)  # fmt: skip
    energy = np.array(
        [system.kinetic_energy(q, v) for q, v in zip(result.q, result.qd, strict=True)]
    )
    momentum = np.array(
        [body.angular_momentum(q, v) for q, v in zip(result.q, result.qd, strict=True)]
    )
    norms = np.linalg.norm(result.q[:, 3:7], axis=1)
    spin_axis_y = np.array([rotation_matrix(th)[1, 1] for th in result.q[:, 3:7]])
    assert spin_axis_y.min() < -0.9  # it really tumbled: the body y axis flipped
    assert np.max(np.abs(energy / energy[0] - 1.0)) < 1e-8
    assert (
        np.max(np.linalg.norm(momentum - momentum[0], axis=1)) / np.linalg.norm(momentum[0]) < 1e-8
    )
    assert np.max(np.abs(norms - 1.0)) < 1e-10


def _compound_pendulum(pivot_distance, angle):
    body = RigidBody("rod", 2.0, [0.15, 0.2, 0.1])
    pivot = np.array([0.0, 0.0, pivot_distance])  # pivot above the centre of mass
    theta = from_axis_angle([0.0, 1.0, 0.0], angle)
    body.initial_position = -rotation_matrix(theta) @ pivot
    body.initial_orientation = theta
    constraints = [
        SphericalJoint(body, pivot, [0.0, 0.0, 0.0]),
        RotationLock(body, [0, 1, 0], [1, 0, 0], name="revolute.x"),
        RotationLock(body, [0, 1, 0], [0, 0, 1], name="revolute.z"),
    ]
    return body, MultibodySystem([body], constraints, [Gravity(body)])


def _period_from_rising_crossings(result):
    times = [t for name, t in result.events if name == "crossing"]
    return float(np.mean(np.diff(times))), len(times)


def test_compound_pendulum_small_angle_period():
    """Revolute joint from a spherical joint + two dot-1 locks. T0 = 2 pi sqrt(I_O / (m g d)),
    I_O = I_yy + m d^2; finite amplitude phi0 adds T0 phi0^2 / 16 (elliptic integral)."""
    d, phi0 = 0.5, 0.01
    _, system = _compound_pendulum(d, phi0)
    q0, s0 = system.initial_state()
    report = system.dof_report(q0, s0)
    assert report["dof"] == 1 and report["constraints"] == 6
    y0 = consistent_initial_state(system, q0, s0, np.zeros(7), np.zeros(0))
    crossing = Event(lambda t, y: y[0], direction=+1, name="crossing")
    t0_period = 2 * np.pi * np.sqrt((0.2 + 2.0 * d**2) / (2.0 * GRAVITY * d))
    result = simulate(system, y0, 2.6 * t0_period, rtol=1e-11, atol=1e-12, events=[crossing])
    period, n = _period_from_rising_crossings(result)
    assert n >= 2
    assert abs(period / t0_period - 1.0) < 1e-4
    assert abs(period / (t0_period * (1 + phi0**2 / 16)) - 1.0) < 1e-7
    assert result.max_position_violation < 1e-9


def test_pendulum_through_a_surface_parameter_has_the_simple_pendulum_period():
    """A body's centre constrained to a circle x(s) = rho [sin s, 0, -cos s] of the
    ground (one massless surface parameter s): T0 = 2 pi sqrt(rho / g). The reaction
    is normal to the circle (C_s^T lambda = 0) and equals m (g cos s + rho s_dot^2)."""
    rho, phi0 = 1.2, 0.01

    def circle(s):
        a = s[0]
        return (
            rho * np.array([np.sin(a), 0.0, -np.cos(a)]),
            rho * np.array([[np.cos(a)], [0.0], [np.sin(a)]]),
            rho * np.array([-np.sin(a), 0.0, np.cos(a)]).reshape(3, 1, 1),
        )

    body = RigidBody("bob", 0.7, [0.01, 0.01, 0.01])
    on_circle = PointOnSurface(body, [0, 0, 0], circle, 1, initial_parameters=[phi0])
    body.initial_position = circle([phi0])[0]
    system = MultibodySystem([body], [on_circle], [Gravity(body)])
    q0, s0 = system.initial_state()
    assert system.dof_report()["augmented_size"] == 7 + 1 + 4
    y0 = consistent_initial_state(system, q0, s0, np.zeros(7), np.zeros(1))
    crossing = Event(lambda t, y: y[0], direction=+1, name="crossing")
    t0_period = 2 * np.pi * np.sqrt(rho / GRAVITY)
    result = simulate(system, y0, 2.6 * t0_period, rtol=1e-11, atol=1e-12, events=[crossing],
                      output_interval=0.1)  # fmt: skip
    period, _ = _period_from_rising_crossings(result)
    assert abs(period / t0_period - 1.0) < 1e-4
    # normal force: |lambda| of the 3 equations = m (g cos s + rho s_dot^2)
    lam = result.multipliers_of(on_circle)
    s, sd = result.s[:, 0], result.sd[:, 0]
    expected = 0.7 * (GRAVITY * np.cos(s) + rho * sd**2)
    np.testing.assert_allclose(np.linalg.norm(lam, axis=1), expected, rtol=1e-8)


def test_terminal_event_stops_and_keeps_results():
    """A falling body (no constraints but its norm) stops when z reaches -1 m:
    t = sqrt(2 / g)."""
    body = RigidBody("stone", 1.0, [0.1, 0.1, 0.1])
    system = MultibodySystem([body], forces=[Gravity(body)])
    q0, s0 = system.initial_state()
    y0 = system.pack(q0, s0, np.zeros(7), s0)
    floor = coordinate_event(system, body, 2, -1.0, terminal=True, direction=-1)
    result = simulate(system, y0, 5.0, events=[floor], output_interval=0.1, rtol=1e-10)
    assert result.status == "event"
    assert result.events[0][1] == pytest.approx(np.sqrt(2.0 / GRAVITY), rel=1e-9)
    assert result.t[-1] == pytest.approx(np.sqrt(2.0 / GRAVITY), rel=1e-9)
    assert result.q[-1, 2] == pytest.approx(-1.0, abs=1e-9)
    np.testing.assert_allclose(np.diff(result.t[:-1]), 0.1, rtol=1e-12)


def test_wheel_lock_event_under_constant_brake_torque():
    """Axle spinning at 58 rad/s, brake torque 5 kN m about y on I_yy = 112 kg m^2 (free
    body, no gravity): spin reaches zero at t = 58 * 112 / 5000 s."""
    from raildyn.integrate.events import angular_velocity_event
    from raildyn.multibody.forces import AxisTorque

    wheel = RigidBody("wheelset", 1200.0, [720.0, 112.0, 720.0])
    system = MultibodySystem([wheel], forces=[AxisTorque(wheel, [0, 1, 0], -5000.0)])
    q0, s0 = system.initial_state()
    qd0 = np.concatenate((np.zeros(3), 0.5 * g_bar_mat(q0[3:7]).T @ [0.0, 58.0, 0.0]))
    lock = angular_velocity_event(system, wheel, 1, 0.0, terminal=True, direction=-1)
    result = simulate(system, system.pack(q0, s0, qd0, s0), 5.0, rtol=1e-10, atol=1e-12,
                      events=[lock])  # fmt: skip
    assert result.status == "event"
    assert result.events[-1][1] == pytest.approx(58.0 * 112.0 / 5000.0, rel=1e-8)


def test_compound_pendulum_compiled_equals_python_path():
    """The compiled engine gives the Python path's accelerations and multipliers (1e-10),
    and the released pendulum's angular acceleration m g d sin(phi) / (I_y + m d^2)."""
    from raildyn.railway.engine import CompiledSystem, compile_system

    _, compiled = _compound_pendulum(0.4, 0.3)
    _, generic = _compound_pendulum(0.4, 0.3)
    compile_system(compiled)
    assert isinstance(compiled.evaluator, CompiledSystem)
    q0, s0 = compiled.initial_state()
    y0 = compiled.pack(q0, s0, np.zeros(7), np.zeros(0))
    a, b = compiled.rhs(0.0, y0), generic.rhs(0.0, y0)
    assert np.max(np.abs(a - b)) <= 1e-10 * np.max(np.abs(b))
    lam_c = compiled.solve(0.0, q0, s0, np.zeros(7), np.zeros(0))[2]
    lam_g = generic.solve(0.0, q0, s0, np.zeros(7), np.zeros(0))[2]
    assert np.max(np.abs(lam_c - lam_g)) <= 1e-10 * np.max(np.abs(lam_g))
    omega_bar_dot = 2.0 * g_bar_mat(q0[3:7]) @ a[7 + 3 : 7 + 7]
    expected = 2.0 * GRAVITY * 0.4 * np.sin(0.3) / (0.2 + 2.0 * 0.4**2)
    assert abs(omega_bar_dot[1]) == pytest.approx(expected, rel=1e-9)
