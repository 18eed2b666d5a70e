"""``method="auto"``: Hairer's stiffness test, the spectral radius, and the switching.

Checked against exact results: the stiffness estimate of a linear ODE is ``h |lambda|``
exactly, the power iteration finds a known spectrum, and an overdamped mass on
springs (eigenvalues known in closed form) is integrated to its exact solution.
"""

import numpy as np
import pytest
from scipy.integrate import DOP853

from raildyn.errors import ParameterError
from raildyn.integrate.initial import static_equilibrium
from raildyn.integrate.solver import simulate
from raildyn.integrate.switching import (
    STIFF_METHOD,
    STIFF_STEPS,
    dop853_stiffness,
    spectral_radius,
)
from raildyn.multibody.bodies import RigidBody
from raildyn.multibody.constraints import RotationLock
from raildyn.multibody.forces import Gravity, LinearSpringDamper
from raildyn.multibody.system import MultibodySystem

MASS = 1200.0  # kg


def test_stiffness_estimate_of_a_linear_ode_is_h_times_lambda():
    """For y' = A y the difference quotient of dop853.f is exact along the eigenvector."""
    rates = np.array([-1e3, -1e3])
    solver = DOP853(lambda t, y: rates * y, 0.0, np.array([1.0, 2.0]), 1.0, first_step=2e-3)
    solver.step()
    h = solver.t - solver.t_old
    assert dop853_stiffness(solver) == pytest.approx(h * 1e3, rel=1e-10)


def test_spectral_radius_of_a_known_spectrum():
    rng = np.random.default_rng(3)
    basis, _ = np.linalg.qr(rng.standard_normal((6, 6)))
    # real eigenvalues and a dominant complex pair -300 +- 400i (|lambda| = 500)
    block = np.diag([-1.0, -20.0, -150.0, 0.0, 0.0, -2.0])
    block[3:5, 3:5] = [[-300.0, -400.0], [400.0, -300.0]]
    jacobian = basis @ block @ basis.T
    assert spectral_radius(jacobian) == pytest.approx(500.0, rel=0.02)
    assert spectral_radius(basis @ np.diag([-1.0, -5.0, -1e4, -3.0, 0.0, -2.0]) @ basis.T) == (
        pytest.approx(1e4, rel=1e-3)
    )


def _mass_on_dampers(stiffness, damping):
    """Mass on two vertical spring-dampers (k/2, c/2 each) and stiff lateral springs."""
    body = RigidBody("m", MASS, [720.0, 112.0, 720.0])
    vertical = [
        LinearSpringDamper(body, [0, y, 0], None, [0, y, 0], [0, 0, 1], stiffness / 2, damping / 2)
        for y in (-0.35, 0.35)
    ]
    lateral = [
        LinearSpringDamper(body, [0, 0, 0], None, [0, 0, 0], axis, 1e5)
        for axis in ([1, 0, 0], [0, 1, 0])
    ]
    locks = [
        RotationLock(body, [1, 0, 0], [0, 1, 0], name="yaw"),
        RotationLock(body, [1, 0, 0], [0, 0, 1], name="pitch"),
    ]
    system = MultibodySystem([body], locks, [*vertical, *lateral, Gravity(body)])
    q0, s0 = system.initial_state()
    eq = static_equilibrium(system, q0, s0)
    y0 = system.pack(eq["q"], s0, np.concatenate(([0, 0, 0.01], np.zeros(4))), s0)
    return system, y0, eq["q"][2]


def test_auto_switches_to_the_stiff_method_on_an_overdamped_mass_and_keeps_the_exact_solution():
    """m z'' + c z' + k z = 0, z(0) = 0, z'(0) = v0: roots r = (-c +- sqrt(c^2 - 4 m k)) / 2m,
    here -1.0001 and -9999 1/s. DOP853 is held at h ~ 6.1 / 9999; auto goes over to the
    stiff method (ROS34PW2)."""
    stiffness, damping = 1.2e7, 1.2e7
    system, y0, z_static = _mass_on_dampers(stiffness, damping)
    discriminant = np.sqrt(damping**2 - 4 * MASS * stiffness)
    slow, fast = (-damping + discriminant) / (2 * MASS), (-damping - discriminant) / (2 * MASS)
    # the amplitude is v0 / (r1 - r2) = 1 um: atol well below it
    tolerances = {"rtol": 1e-8, "atol": 1e-13, "output_interval": 0.05}
    explicit = simulate(system, y0, 1.0, method="DOP853", **tolerances)
    auto = simulate(system, y0, 1.0, method="auto", **tolerances)
    stiff = STIFF_METHOD
    assert auto.method_switches and auto.method_switches[0][1] == stiff
    assert auto.final_method == stiff
    assert auto.method_switches[0][0] < (STIFF_STEPS + 10) * 6.1 / abs(fast)
    assert auto.steps < explicit.steps / 5
    exact = 0.01 / (slow - fast) * (np.exp(slow * auto.t) - np.exp(fast * auto.t))
    peak = np.max(np.abs(exact))
    assert np.max(np.abs(auto.q[:, 2] - z_static - exact)) < 1e-4 * peak


def test_auto_stays_explicit_when_not_stiff_and_hands_back_from_bdf():
    """Undamped mass on springs (omega = 9.1 rad/s): DOP853 only, same run as DOP853;
    started with BDF, auto hands back to DOP853 once BDF has settled."""
    system, y0, _ = _mass_on_dampers(1e5, 0.0)
    explicit = simulate(system, y0, 1.0, method="DOP853")
    auto = simulate(system, y0, 1.0, method="auto")
    assert auto.method_switches == [] and auto.final_method == "DOP853"
    assert auto.steps == explicit.steps
    np.testing.assert_array_equal(auto.y, explicit.y)
    from_bdf = simulate(system, y0, 1.0, method="auto", auto_start="BDF")
    assert [name for _, name in from_bdf.method_switches] == ["DOP853"]


def test_bad_auto_start_is_a_parameter_error():
    system, y0, _ = _mass_on_dampers(1e5, 0.0)
    with pytest.raises(ParameterError, match="auto_start"):
        simulate(system, y0, 1.0, method="auto", auto_start="RK45")
    with pytest.raises(ParameterError, match="method"):
        simulate(system, y0, 1.0, method="stiff")
