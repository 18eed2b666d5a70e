"""raildyn's own linearly implicit methods (Rosenbrock-W, extrapolated linearly implicit Euler).

Convergence orders on problems with known solutions (fixed steps through the solver
contract's ``attempt``), then physics through ``simulate``: a stiff damped pendulum on
a surface parameter, the free rigid body's invariants, event location, bad input.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from raildyn.conventions import GRAVITY
from raildyn.errors import IntegrationError, ParameterError
from raildyn.integrate.events import coordinate_event
from raildyn.integrate.extrapolation import ExtrapolatedEuler
from raildyn.integrate.initial import consistent_initial_state
from raildyn.integrate.jacobian import DenseJacobian, SecondOrderJacobian
from raildyn.integrate.rosenbrock import TABLEAUX, RosenbrockW
from raildyn.integrate.solver import simulate
from raildyn.integrate.spin_frame import SpinFrame
from raildyn.multibody.bodies import RigidBody
from raildyn.multibody.constraints import PointOnSurface
from raildyn.multibody.forces import Gravity, LinearSpringDamper
from raildyn.multibody.kernels import g_bar_mat
from raildyn.multibody.rotations import rotation_matrix
from raildyn.multibody.surfaces import Arc
from raildyn.multibody.system import MultibodySystem

NO_ERROR_CONTROL = {"rtol": 0.5, "atol": 1e9}  # every attempt accepted: fixed steps


def _fixed_step_end(method, fun, y0, t_end, n, jacobian, max_age=10**9):
    """State at ``t_end`` after ``n`` equal steps (``W`` formed once unless ``max_age``)."""
    h = t_end / n
    cls = RosenbrockW if method in TABLEAUX else ExtrapolatedEuler
    solver = cls(fun, 0.0, y0, t_end, method, first_step=h, jacobian=jacobian,
                 jacobian_max_age=max_age, **NO_ERROR_CONTROL)  # fmt: skip
    for _ in range(n):
        assert solver.attempt(min(h, t_end - solver.t)).accepted
    assert solver.t == pytest.approx(t_end)
    return solver.y


def _orders(errors):
    errors = np.asarray(errors)
    return np.log2(errors[:-1] / errors[1:])


# ---------------------------------------------------------------- convergence orders
def _stiff_oscillator():
    """Two unit masses on springs (k = 4 pi^2 N/m to ground and between), a damper of
    2000 N s/m on the first: eigenvalues -2000, -0.0296 and -0.0049 +- 8.89i 1/s."""
    k, c = (2 * np.pi) ** 2, 2e3
    stiffness = np.array([[2 * k, -k], [-k, 2 * k]])
    damping = np.array([[c, 0.0], [0.0, 0.0]])
    a = np.block([[np.zeros((2, 2)), np.eye(2)], [-stiffness, -damping]])
    return a, np.array([0.01, 0.0, 0.0, 0.3])


@pytest.mark.parametrize(
    ("method", "order"), [("ROS34PW2", 3.0), ("ROS3PW", 3.0), ("LIEX3", 3.0), ("LIEX4", 3.5)]
)
def test_order_on_a_stiff_linear_oscillator(method, order):
    """x'' = -K x - C x' with h lambda_stiff from 80 to 10 (the stiff mode damped by the
    method, the error from the oscillating pair): the observed order over 25 -> 200 steps
    per second is the method's (LIEX4: 4.0, 3.0, 3.7 for the halvings, mean 3.55)."""
    a, y0 = _stiff_oscillator()
    exact = expm(a) @ y0

    def fun(t, y):
        return a @ y

    ends = [_fixed_step_end(method, fun, y0, 1.0, n, SecondOrderJacobian(fun, 2))
            for n in (25, 50, 100, 200)]  # fmt: skip
    errors = [np.max(np.abs(end - exact)) for end in ends]
    assert np.mean(_orders(errors)) >= order - 0.1
    assert errors[-1] < 1e-4 * np.max(np.abs(y0))


def test_ros34pw2_keeps_its_order_with_a_wrong_w():
    """W-method: with W = 0.3 df/dy (or 0) instead of the Jacobian the order stays 3
    (the forced oscillator x'' = -4 x - 0.1 x' + sin 3t; reference: DOP853 at rtol 1e-13)."""
    a = np.array([[0.0, 1.0], [-4.0, -0.1]])

    def fun(t, y):
        return a @ y + np.array([0.0, np.sin(3.0 * t)])

    y0 = np.array([1.0, 0.0])
    reference = solve_ivp(fun, (0.0, 1.0), y0, method="DOP853", rtol=1e-13, atol=1e-14).y[:, -1]
    for scale in (0.3, 0.0):
        errors = [
            np.max(np.abs(_fixed_step_end(
                "ROS34PW2", fun, y0, 1.0, n, DenseJacobian(fun, 2, lambda t, y, s=scale: s * a)
            ) - reference))
            for n in (80, 160, 320)
        ]  # fmt: skip
        assert np.all(_orders(errors) > 2.75), (scale, errors)


@pytest.mark.parametrize("stiffness", [-1e4, -1e6])
def test_prothero_robinson_without_order_reduction(stiffness):
    """y' = lambda (y - sin t) + cos t, y(0) = 0, exact y = sin t, for h lambda from -1e3
    to -1e5: ROS3PW converges at order 3 with an error independent of lambda; ROS34PW2's
    error is O(h^2 / |lambda|) (1e-8 and smaller) - no order reduction for either."""

    def fun(t, y):
        return stiffness * (y - np.sin(t)) + np.cos(t)

    y0 = np.zeros(1)
    for method in ("ROS3PW", "ROS34PW2"):
        errors = [
            abs(_fixed_step_end(method, fun, y0, 1.0, n, DenseJacobian(fun, 1))[0] - np.sin(1.0))
            for n in (10, 20, 40, 80)
        ]
        if method == "ROS3PW":
            assert np.all(_orders(errors) > 2.8)
            assert errors[0] < 2e-5
        else:
            assert np.all(_orders(errors) > 1.95)
            assert errors[0] < 1e-3 / abs(stiffness)


# ---------------------------------------------------------------- the turning frame
def test_a_steady_spin_is_constant_in_the_spin_frame():
    """A body turning at a constant body rate omega_bar: e(t) = e0 (x) exp(t w); in the
    frame, y~' = T^-1 f - L y~ vanishes and T(tau) T(-tau) is the identity."""
    omega_bar = np.array([0.1, 58.0, -0.2])
    e0 = np.array([0.9, 0.1, 0.3, -0.2])
    e0 /= np.linalg.norm(e0)
    e_dot = 0.5 * g_bar_mat(e0).T @ omega_bar
    # f of a steady spin: e_dot and e_ddot = e_dot (x) w = -|w|^2 e
    w_size = np.linalg.norm(omega_bar) / 2
    y = np.concatenate((np.zeros(3), e0, np.zeros(3), e_dot))
    f = np.concatenate((np.zeros(3), e_dot, np.zeros(3), -(w_size**2) * e0))
    frame = SpinFrame(7, [3])
    rates = frame.rates(y)
    assert rates is not None
    np.testing.assert_allclose(2 * rates[1][0], omega_bar, rtol=1e-12)
    for tau in (0.0, 0.003, 0.01):
        y_frame = frame.to_frame(rates, tau, frame.from_frame(rates, tau, y))
        np.testing.assert_allclose(y_frame, y, atol=1e-14)
    np.testing.assert_allclose(frame.derivative(rates, 0.0, f, y), 0.0, atol=1e-12)
    slow = SpinFrame(7, [3], threshold=100.0)
    assert slow.rates(y) is None


# ---------------------------------------------------------------- physics through simulate
def _damped_circle_pendulum(damping):
    """A bob on a circle of radius rho about the ground (one surface parameter s), with a
    damper along x to the ground: m rho s'' = -m g s - c rho s' for small s."""
    rho, mass = 1.2, 0.7

    circle = Arc(rho)  # x(s) = rho [sin s, 0, -cos s]
    body = RigidBody("bob", mass, [0.01, 0.01, 0.01])
    s0 = 1e-3
    on_circle = PointOnSurface(body, [0, 0, 0], circle, 1, initial_parameters=[s0])
    body.initial_position = circle([s0])[0]
    damper = LinearSpringDamper(body, [0, 0, 0], None, [0, 0, 0], [1, 0, 0], 0.0, damping)
    system = MultibodySystem([body], [on_circle], [Gravity(body), damper])
    q0, s_init = system.initial_state()
    y0 = consistent_initial_state(system, q0, s_init, np.zeros(7), np.zeros(1))
    return system, y0, rho, mass, s0


@pytest.mark.parametrize("method", ["ROS34PW2", "LIEX4"])
def test_stiff_damped_pendulum_on_a_surface_parameter(method):
    """c / m = 1e4 1/s: roots -1e4 (stiff) and -g / (rho c / m) of s'' + (c/m) s' + (g/rho) s;
    from rest at s0 = 1 mrad the exact linear solution. DOP853 is held at h < 6.1e-4 s;
    the linearly implicit methods follow the slow root with far fewer steps."""
    system, y0, rho, _, s0 = _damped_circle_pendulum(damping=0.7e4)
    ratio, omega2 = 1e4, GRAVITY / rho
    fast = (-ratio - np.sqrt(ratio**2 - 4 * omega2)) / 2
    slow = (-ratio + np.sqrt(ratio**2 - 4 * omega2)) / 2
    result = simulate(system, y0, 2.0, method=method, rtol=1e-7, atol=1e-12,
                      output_interval=0.05)  # fmt: skip
    exact = s0 * (fast * np.exp(slow * result.t) - slow * np.exp(fast * result.t)) / (fast - slow)
    # nonlinearity (sin s ~ s - s^3/6) is 2e-7 of s0; the integration error is below it
    assert np.max(np.abs(result.s[:, 0] - exact)) < 1e-6 * s0
    assert result.s[-1, 0] < s0 * np.exp(slow * 2.0) * (1 + 1e-5)  # it creeps down
    assert result.steps < 200
    assert result.max_position_violation < 1e-9


@pytest.mark.parametrize("method", ["ROS34PW2", "LIEX4"])
def test_free_body_conserves_energy_and_angular_momentum(method):
    """The torque-free body of test_integrate_dynamics (J = 1, 2, 3 kg m^2, 2 rad/s about
    the intermediate axis; stepped in the spin frame, 2 rad/s > 1 rad/s) for 3 s."""
    body = RigidBody("top", 1.5, [1.0, 2.0, 3.0])
    system = MultibodySystem([body])
    theta0 = np.array([1.0, 0.0, 0.0, 0.0])
    omega_bar = np.array([1e-3, 2.0, 1e-3])
    qd = np.concatenate(([0.1, 0.0, 0.0], 0.5 * g_bar_mat(theta0).T @ omega_bar))
    y0 = system.pack(np.concatenate(([0, 0, 0], theta0)), np.zeros(0), qd, np.zeros(0))
    result = simulate(system, y0, 3.0, method=method, rtol=1e-9, atol=1e-12,
                      output_interval=0.05)  # fmt: skip
    pairs = list(zip(result.q, result.qd, strict=True))
    energy = np.array([system.kinetic_energy(q, v) for q, v in pairs])
    momentum = np.array([body.angular_momentum(q, v) for q, v in pairs])
    assert np.max(np.abs(energy / energy[0] - 1.0)) < 1e-7
    spread = np.max(np.linalg.norm(momentum - momentum[0], axis=1)) / np.linalg.norm(momentum[0])
    assert spread < 1e-7
    assert np.max(np.abs(np.linalg.norm(result.q[:, 3:7], axis=1) - 1.0)) < 1e-10
    # the body turned by 6 rad about its y axis: the frame did real work
    assert rotation_matrix(result.q[-1, 3:7])[0, 0] < 0.99


@pytest.mark.parametrize("method", ["ROS34PW2", "ROS3PW", "LIEX3", "LIEX4"])
def test_terminal_event_on_the_dense_output(method):
    """A stone falling from rest stops at z = -1 m: t = sqrt(2 / g) (the cubic Hermite
    output is exact for the parabola)."""
    body = RigidBody("stone", 1.0, [0.1, 0.1, 0.1])
    system = MultibodySystem([body], forces=[Gravity(body)])
    q0, s0 = system.initial_state()
    y0 = system.pack(q0, s0, np.zeros(7), s0)
    floor = coordinate_event(system, body, 2, -1.0, terminal=True, direction=-1)
    result = simulate(system, y0, 5.0, method=method, events=[floor], output_interval=0.1)
    assert result.status == "event"
    assert result.events[0][1] == pytest.approx(np.sqrt(2.0 / GRAVITY), rel=1e-10)
    assert result.q[-1, 2] == pytest.approx(-1.0, abs=1e-10)
    assert result.final_method == method


# ---------------------------------------------------------------- bad input
def test_bad_method_tolerances_and_options_are_parameter_errors():
    body = RigidBody("stone", 1.0, [0.1, 0.1, 0.1])
    system = MultibodySystem([body], forces=[Gravity(body)])
    q0, s0 = system.initial_state()
    y0 = system.pack(q0, s0, np.zeros(7), s0)
    with pytest.raises(ParameterError, match=r"method.*ROS35"):
        simulate(system, y0, 1.0, method="ROS35")
    for bad in (0.0, 1.0, -1e-3, np.nan, np.inf):
        with pytest.raises(ParameterError, match="rtol"):
            simulate(system, y0, 1.0, method="ROS34PW2", rtol=bad)
    for bad in (0.0, np.nan, -1e-9):
        with pytest.raises(ParameterError, match="atol"):
            simulate(system, y0, 1.0, method="ROS34PW2", atol=bad)
    with pytest.raises(ParameterError, match=r"solver_options.*jacobian_age"):
        simulate(system, y0, 1.0, method="ROS34PW2", solver_options={"jacobian_age": 3})
    with pytest.raises(ParameterError, match=r"jacobian_max_age.*0"):
        simulate(system, y0, 1.0, method="LIEX4", solver_options={"jacobian_max_age": 0})
    with pytest.raises(ParameterError, match="spin_frame"):
        simulate(system, y0, 1.0, method="LIEX4", solver_options={"spin_frame": "yes"})


def test_an_error_test_that_keeps_failing_stops_below_min_step_with_the_results():
    """The undamped circle pendulum (period 2.2 s) at rtol 1e-10 needs steps of a few ms;
    with min_step = 50 ms the error test keeps failing: IntegrationError naming the step
    and min_step, with the results up to that time."""
    system, y0, _, _, _ = _damped_circle_pendulum(damping=0.0)
    with pytest.raises(IntegrationError) as info:
        simulate(system, y0, 2.0, method="ROS34PW2", rtol=1e-10, atol=1e-14, min_step=0.05,
                 first_step=0.1, output_interval=0.01)  # fmt: skip
    err = info.value
    assert "below min_step" in err.cause and "error test" in err.cause
    assert err.results.status == "failed"
    assert err.results.t[0] == 0.0 and err.results.t[-1] <= err.time + 1e-12
