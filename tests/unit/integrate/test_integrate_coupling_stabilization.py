"""Multiplier-dependent forces (fixed point vs lagging) and constraint stabilization."""

import numpy as np
import pytest

from raildyn.conventions import GRAVITY
from raildyn.integrate.initial import consistent_initial_state, consistent_velocities
from raildyn.integrate.projection import constraint_violation
from raildyn.integrate.solver import simulate
from raildyn.multibody.bodies import RigidBody
from raildyn.multibody.constraints import PointOnSurface, RotationLock, SphericalJoint
from raildyn.multibody.forces import Gravity
from raildyn.multibody.kernels import g_bar_mat
from raildyn.multibody.system import MultibodySystem


def plane(s):
    return np.array([s[0], s[1], 0.0]), np.eye(3)[:, :2], np.zeros((3, 2, 2))


def sliding_block(coupling, mu=0.3, downforce=0.5):
    """Block on the ground plane (point on surface, 2 surface parameters) with Coulomb
    friction mu N and a 'downforce' downforce * N, N the contact normal force = -lambda_z.
    Exactly: N = m g / (1 - downforce), deceleration mu g / (1 - downforce) (the
    block stops at 2 m/s / 5.886 m/s^2 = 0.34 s; the runs end before)."""
    block = RigidBody("block", 10.0, [1.0, 1.0, 1.0])
    contact = PointOnSurface(block, [0, 0, 0], plane, 2)
    system = MultibodySystem([block], [contact], [Gravity(block)], multiplier_coupling=coupling)
    rows = system.constraint_rows(contact)

    def friction(t, q, s, qd, sd, multipliers):
        normal = -multipliers[rows][2]
        force = np.zeros(system.n_q)
        force[0] = -mu * normal * np.tanh(qd[0] / 1e-3)
        force[2] = -downforce * normal
        return force, None

    system.add_state_force(friction, uses_multipliers=True)
    q0, s0 = system.initial_state()
    qd0 = np.concatenate(([2.0, 0, 0], np.zeros(4)))
    y0 = consistent_initial_state(system, q0, s0, qd0, np.array([2.0, 0.0]))
    return system, contact, y0


def test_fixed_point_resolves_multiplier_dependent_forces_exactly():
    mu, downforce = 0.3, 0.5
    system, contact, y0 = sliding_block("fixed_point", mu, downforce)
    result = simulate(system, y0, 0.3, rtol=1e-10, atol=1e-12, output_interval=0.03)
    deceleration = mu * GRAVITY / (1 - downforce)
    np.testing.assert_allclose(result.qd[:, 0], 2.0 - deceleration * result.t, rtol=1e-9)
    normal = -result.multipliers_of(contact)[:, 2]
    np.testing.assert_allclose(normal, 10.0 * GRAVITY / (1 - downforce), rtol=1e-9)
    solves, iterations = system.fixed_point_counts
    # warm-started from the last multipliers: mostly one pass, more where lambda moved
    assert solves < iterations < 3 * solves


def test_lagged_multipliers_converge_to_the_same_motion_more_loosely():
    mu, downforce = 0.3, 0.5
    system, _, y0 = sliding_block("lagged", mu, downforce)
    result = simulate(system, y0, 0.3, rtol=1e-8, atol=1e-10, output_interval=0.03)
    deceleration = mu * GRAVITY / (1 - downforce)
    error = np.max(np.abs(result.qd[:, 0] - (2.0 - deceleration * result.t)))
    assert error < 1e-2 * 2.0


def spinning_axle(method="DOP853"):
    """A wheelset-like body spinning at 58 rad/s about its axle y, on a revolute joint
    to ground (spherical joint + two dot-1 locks). The Euler parameters cycle."""
    wheel = RigidBody("wheelset", 1200.0, [720.0, 112.0, 720.0])
    constraints = [
        SphericalJoint(wheel, [0, 0, 0], [0, 0, 0]),
        RotationLock(wheel, [0, 1, 0], [1, 0, 0], name="axle.x"),
        RotationLock(wheel, [0, 1, 0], [0, 0, 1], name="axle.z"),
    ]
    system = MultibodySystem([wheel], constraints, [Gravity(wheel)])
    q0, s0 = system.initial_state()
    theta_dot = 0.5 * g_bar_mat(q0[3:7]).T @ np.array([0.0, 58.0, 0.0])
    qd0 = np.concatenate((np.zeros(3), theta_dot))
    return system, system.pack(q0, s0, qd0, s0)


@pytest.mark.parametrize("method", ["DOP853", "Radau"])
def test_projection_keeps_violation_at_tolerance_where_plain_integration_drifts(method):
    t_end = 1.0 if method == "DOP853" else 0.3
    system, y0 = spinning_axle()
    plain = simulate(system, y0, t_end, method=method, rtol=1e-5, atol=1e-7,
                     stabilization="none", store_multipliers=False)  # fmt: skip
    projected = simulate(system, y0, t_end, method=method, rtol=1e-5, atol=1e-7,
                         stabilization="projection", projection_tolerance=1e-10)  # fmt: skip
    drift = max(constraint_violation(system, plain.y[-1], plain.t[-1]))
    final = max(constraint_violation(system, projected.y[-1], projected.t[-1]))
    assert final <= 1e-10 < drift
    assert projected.projections > 0
    # the spin rate is conserved (no torque about the axle) to the integration error
    # (rtol 1e-5 over ~20 large steps of 2 rad each: measured 2e-5)
    omega = 2.0 * g_bar_mat(projected.q[-1, 3:7]) @ projected.qd[-1, 3:7]
    assert omega[1] == pytest.approx(58.0, rel=1e-4)


def test_baumgarte_option_bounds_the_drift_at_a_cost_in_steps():
    """Measured (docs/multibody.md): at rtol 1e-5 over 1 s the plain run drifts to
    4.5e-5; Baumgarte (100, 100) 1/s keeps 3e-8 but needs ~5x the steps (the
    stabilization terms add fast eigenvalues); projection gives 0 at the same steps."""
    system, y0 = spinning_axle()
    plain = simulate(system, y0, 1.0, rtol=1e-5, atol=1e-7, stabilization="none",
                     store_multipliers=False)  # fmt: skip
    system.baumgarte = (100.0, 100.0)
    result = simulate(system, y0, 1.0, rtol=1e-5, atol=1e-7, stabilization="baumgarte",
                      store_multipliers=False)  # fmt: skip
    drift = constraint_violation(system, plain.y[-1], plain.t[-1])[0]
    assert constraint_violation(system, result.y[-1], result.t[-1])[0] < 1e-2 * drift
    assert result.steps > 2 * plain.steps


def test_consistent_velocities_keep_the_prescribed_ones():
    system, y0 = spinning_axle()
    q, s, qd, sd = system.unpack(y0)
    wrong = qd.copy()
    wrong[0:3] = [1.0, 2.0, 3.0]  # violates the joint
    fixed = [3, 4, 5, 6]  # keep the Euler-parameter rates (the spin)
    qd_new, _ = consistent_velocities(system, q, s, wrong, sd, fixed=fixed)
    np.testing.assert_allclose(qd_new[0:3], 0.0, atol=1e-14)
    np.testing.assert_allclose(qd_new[3:7], qd[3:7], atol=0)
