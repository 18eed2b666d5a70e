"""C_q, C_s, C_t of every constraint against central differences; Q_d against finite
differences of the velocity equation (raildyn.multibody.finite_difference)."""

import numpy as np
import pytest

from raildyn.multibody.bodies import RigidBody
from raildyn.multibody.constraints import (
    EulerParameterNorm,
    FixedToGround,
    PointOnSurface,
    PrescribedVelocity,
    RotationLock,
    SphericalJoint,
)
from raildyn.multibody.finite_difference import assert_constraint_derivatives, check_constraint

A = RigidBody("a", 2.0, [1.0, 2.0, 2.5])
B = RigidBody("b", 3.0, [1.0, 1.2, 1.5])


def torus(s):
    """A torus patch (two surface parameters), radii 0.8 and 0.3 m: curved in both."""
    big, small = 0.8, 0.3
    u, v = s
    rad = big + small * np.cos(v)
    x = np.array([rad * np.cos(u), rad * np.sin(u), small * np.sin(v)])
    x_s = np.array(
        [
            [-rad * np.sin(u), -small * np.sin(v) * np.cos(u)],
            [rad * np.cos(u), -small * np.sin(v) * np.sin(u)],
            [0.0, small * np.cos(v)],
        ]
    )
    x_ss = np.zeros((3, 2, 2))
    x_ss[:, 0, 0] = [-rad * np.cos(u), -rad * np.sin(u), 0.0]
    x_ss[:, 0, 1] = x_ss[:, 1, 0] = [
        small * np.sin(v) * np.sin(u),
        -small * np.sin(v) * np.cos(u),
        0,
    ]
    x_ss[:, 1, 1] = [
        -small * np.cos(v) * np.cos(u),
        -small * np.cos(v) * np.sin(u),
        -small * np.sin(v),
    ]
    return x, x_s, x_ss


CONSTRAINTS = [
    EulerParameterNorm(A),
    FixedToGround(A, [1, 2, 3], [0.5, 0.5, 0.5, 0.5]),
    RotationLock(A, [1, 0, 0], [0, 0, 1]),
    RotationLock(A, [1, 0, 0], [0, 1, 0], other=B),
    SphericalJoint(A, [0.1, 0.2, 0.3], [0.5, 0, 0]),
    SphericalJoint(A, [0.1, 0.2, 0.3], [0.5, 0, 0.1], other=B),
    PrescribedVelocity(A, 25.0, [1, 1, 0], 0.5),
    PointOnSurface(A, [0.1, 0, 0.2], torus, 2),
    PointOnSurface(A, [0.1, 0, 0.2], torus, 2, other=B),
]


def random_state(constraint, seed):
    """Random, non-unit Euler parameters too: the blocks are exact derivatives in R^4."""
    rng = np.random.default_rng(seed)
    parts = []
    for _ in constraint.bodies:
        theta = rng.normal(size=4)
        parts.append(np.concatenate((rng.normal(size=3), theta / np.linalg.norm(theta))))
    q = np.concatenate(parts)
    ns = constraint.n_surface_parameters
    return q, rng.normal(size=ns), 3.0 * rng.normal(size=q.size), rng.normal(size=ns)


@pytest.mark.parametrize("constraint", CONSTRAINTS, ids=lambda c: repr(c))
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_blocks_match_central_differences(constraint, seed):
    q, s, qd, sd = random_state(constraint, seed)
    errors = assert_constraint_derivatives(constraint, q, s, qd, sd, t=0.37, rtol=1e-6)
    assert set(errors) == {"C_q", "C_s", "C_t", "Q_d"}


def test_fd_helper_detects_a_wrong_jacobian():
    """The checker must fail on a constraint whose Q_d is wrong (guards the guard)."""

    class Broken(SphericalJoint):
        def blocks(self, q, s, qd, sd, t):
            c, cq, cs, ct, qdd = super().blocks(q, s, qd, sd, t)
            return c, cq, cs, ct, 1.01 * qdd

    broken = Broken(A, [0.1, 0.2, 0.3], [0.5, 0, 0])
    q, s, qd, sd = random_state(broken, 3)
    assert check_constraint(broken, q, s, qd, sd)["Q_d"] > 1e-3
    with pytest.raises(AssertionError, match="Q_d"):
        assert_constraint_derivatives(broken, q, s, qd, sd)


def test_pitch_lock_residual_is_minus_sine_of_pitch():
    """Dot-1 lock x_body . z = -sin(pitch) for A = Rz(yaw) Ry(pitch) Rx(roll)."""
    from raildyn.multibody.rotations import from_rotation_sequence

    lock = RotationLock(A, [1, 0, 0], [0, 0, 1])
    for yaw, pitch, roll in [(0.3, 0.0, -0.2), (0.1, 0.05, 0.4), (-1.0, -0.3, 0.0)]:
        q = np.concatenate(([0, 0, 0], from_rotation_sequence(yaw, pitch, roll)))
        assert lock.residual(q, np.zeros(0), 0.0)[0] == pytest.approx(-np.sin(pitch), abs=1e-14)


def test_ground_constraint_zero_only_at_reference_orientation():
    from raildyn.multibody.rotations import from_axis_angle

    theta0 = from_axis_angle([0.0, 0.0, 1.0], 0.4)
    fixed = FixedToGround(A, [1, 2, 3], theta0)
    at_ref = fixed.residual(np.concatenate(([1, 2, 3], theta0)), np.zeros(0), 0.0)
    assert np.max(np.abs(at_ref)) < 1e-15
    rotated = from_axis_angle([1.0, 0.0, 0.0], 1e-3)
    from raildyn.multibody.rotations import quaternion_product

    off = fixed.residual(
        np.concatenate(([1, 2, 3], quaternion_product(theta0, rotated))), np.zeros(0), 0.0
    )
    # vector part of the relative rotation: sin(1e-3 / 2) about body x
    assert off[3:] == pytest.approx([np.sin(5e-4), 0.0, 0.0], abs=1e-15)
