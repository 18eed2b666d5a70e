"""Constraints ``C(q, s, t) = 0`` as objects, and the built-in ones.

Interface (:class:`Constraint`)
    A constraint declares the bodies it touches (``bodies``, in order; the
    ground is not a body), its number of equations (``n_equations``) and how
    many surface parameters it owns (``n_surface_parameters``; massless
    coordinates such as contact-point parameters, grouped by owner). All
    methods work on the constraint's *local* vectors: ``q`` is the
    concatenation of the 7 coordinates ``[R, theta]`` of each of its bodies,
    ``s`` its own surface parameters; the system scatters the blocks.

    * ``residual(q, s, t)`` -> ``C`` (m,)
    * ``jacobian_q(q, s, t)`` -> ``C_q`` (m, 7 n_bodies)
    * ``jacobian_s(q, s, t)`` -> ``C_s`` (m, n_s)
    * ``time_derivative(q, s, t)`` -> ``C_t`` (m,)
    * ``quadratic_velocity_term(q, s, qd, sd, t)`` -> ``Q_d`` (m,) =
      ``-(C_q qd + C_s sd)_{q,s} [qd; sd] - 2 (C_qt qd + C_st sd) - C_tt``
      (Shabana, *Computational Dynamics*, 3rd ed., eq. 7.117), so that the
      acceleration equations read ``C_q q_dd + C_s s_dd = Q_d``.

    ``blocks(q, s, qd, sd, t)`` returns all five at once (override it when the
    quantities share work, as a contact search does). Check an implementation
    with :func:`raildyn.multibody.finite_difference.check_constraint`.

Sign of the multipliers
    The equations of motion are ``M q_dd + C_q^T lambda = Q``: the constraint
    force on the coordinates is ``-C_q^T lambda``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence

import numpy as np

from raildyn.errors import ParameterError
from raildyn.multibody import constraint_kernels as ck
from raildyn.multibody.bodies import RigidBody

_DUMMY7 = np.zeros(7)


def _vector(name: str, value, size: int, unit: bool = False) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float).reshape(size)
    except (TypeError, ValueError):
        raise ParameterError(name, value, f"must be {size} numbers") from None
    if not np.all(np.isfinite(arr)):
        raise ParameterError(name, value, "must be finite")
    if unit:
        norm = np.linalg.norm(arr)
        if norm == 0.0:
            raise ParameterError(name, value, "must be a non-zero vector")
        arr = arr / norm
    return arr


class Constraint(ABC):
    """Base class of every constraint (see the module docstring for the interface)."""

    #: Bodies touched, in the order of the local ``q``.
    bodies: tuple[RigidBody, ...] = ()
    n_equations: int = 0
    n_surface_parameters: int = 0
    name: str = "constraint"
    #: Type code of the batched compiled assembly, or ``None`` (Python path).
    kernel_code: int | None = None

    @abstractmethod
    def blocks(self, q, s, qd, sd, t):
        """``(C, C_q, C_s, C_t, Q_d)`` at once (see the module docstring)."""

    def residual(self, q, s, t):
        """``C(q, s, t)`` (m,)."""
        return self.blocks(q, s, np.zeros_like(q), np.zeros_like(s), t)[0]

    def jacobian_q(self, q, s, t):
        """``C_q`` (m, 7 n_bodies)."""
        return self.blocks(q, s, np.zeros_like(q), np.zeros_like(s), t)[1]

    def jacobian_s(self, q, s, t):
        """``C_s`` (m, n_s)."""
        return self.blocks(q, s, np.zeros_like(q), np.zeros_like(s), t)[2]

    def time_derivative(self, q, s, t):
        """``C_t`` (m,)."""
        return self.blocks(q, s, np.zeros_like(q), np.zeros_like(s), t)[3]

    def quadratic_velocity_term(self, q, s, qd, sd, t):
        """``Q_d`` (m,), the right side of the acceleration equations."""
        return self.blocks(q, s, qd, sd, t)[4]

    def initial_surface_parameters(self) -> np.ndarray:
        """Starting values of the owned surface parameters (default zeros)."""
        return np.zeros(self.n_surface_parameters)

    def kernel_parameters(self) -> np.ndarray:
        """Packed float parameters of the compiled path (12,)."""
        return np.zeros(12)

    def __repr__(self) -> str:
        names = ", ".join(b.name for b in self.bodies)
        return f"{type(self).__name__}({self.name!r}; {names}; {self.n_equations} eq.)"


def _second_body(constraint: Constraint, q, qd):
    """``(q, qd, q_j, qd_j, ground)`` of a constraint between a body and another body or
    ground (then ``q_j`` is a placeholder the kernels ignore)."""
    q = np.asarray(q, float)
    qd = np.asarray(qd, float)
    ground = len(constraint.bodies) == 1
    if ground:
        return q, qd, _DUMMY7, _DUMMY7, True
    return q, qd, q[7:14], qd[7:14], False


class EulerParameterNorm(Constraint):
    """``theta^T theta - 1 = 0`` of one body (Shabana eq. 7.11)."""

    kernel_code = ck.EULER_NORM
    n_equations = 1

    def __init__(self, body: RigidBody, name: str | None = None):
        self.bodies = (body,)
        self.name = name or f"{body.name}.euler_norm"

    def blocks(self, q, s, qd, sd, t):
        c, cq, ct, qdd = ck.euler_norm_blocks(np.asarray(q, float), np.asarray(qd, float))
        return c, cq, np.zeros((1, 0)), ct, qdd


class FixedToGround(Constraint):
    """Body fixed to ground: position ``R0`` and orientation ``theta0`` (6 equations).

    ``C = [R - R0, G_bar(theta0) theta]``; with the body's norm constraint the
    orientation equations are 3 independent ones (see
    :func:`raildyn.multibody.constraint_kernels.fixed_to_ground_blocks`).
    """

    kernel_code = ck.FIXED_TO_GROUND
    n_equations = 6

    def __init__(
        self,
        body: RigidBody,
        position: Sequence[float] | None = None,
        orientation: Sequence[float] | None = None,
        name: str | None = None,
    ):
        self.bodies = (body,)
        self.name = name or f"{body.name}.ground"
        pos = body.initial_position if position is None else position
        ori = body.initial_orientation if orientation is None else orientation
        self.position = _vector(f"{self.name}.position", pos, 3)
        self.orientation = _vector(f"{self.name}.orientation", ori, 4, unit=True)

    def blocks(self, q, s, qd, sd, t):
        c, cq, ct, qdd = ck.fixed_to_ground_blocks(
            np.asarray(q, float), self.position, self.orientation
        )
        return c, cq, np.zeros((6, 0)), ct, qdd

    def kernel_parameters(self) -> np.ndarray:
        p = np.zeros(12)
        p[0:3] = self.position
        p[3:7] = self.orientation
        return p


class RotationLock(Constraint):
    """Lock a rotation: body axis ``axis`` stays perpendicular to ``reference_axis``.

    Dot-1 constraint ``(A_j v_j)^T (A_i u_i) = 0`` (Nikravesh, *Computer-Aided
    Analysis of Mechanical Systems*, sec. 6.3.1). With ``other=None`` the
    reference axis is a fixed inertial direction. It removes the rotation about
    ``u_i x v_j``: e.g. the bogie-frame pitch lock is ``axis = x`` (body),
    ``reference_axis = z`` (inertial): for ``A = R_z(yaw) R_y(pitch) R_x(roll)``
    the residual is ``-sin(pitch)`` exactly, yaw and roll stay free.
    """

    kernel_code = ck.ROTATION_LOCK
    n_equations = 1

    def __init__(
        self,
        body: RigidBody,
        axis: Sequence[float],
        reference_axis: Sequence[float],
        other: RigidBody | None = None,
        name: str | None = None,
    ):
        self.bodies = (body,) if other is None else (body, other)
        self.name = name or f"{body.name}.rotation_lock"
        self.axis = _vector(f"{self.name}.axis", axis, 3, unit=True)
        self.reference_axis = _vector(f"{self.name}.reference_axis", reference_axis, 3, unit=True)

    def blocks(self, q, s, qd, sd, t):
        q, qd, qj, qdj, ground = _second_body(self, q, qd)
        c, cq, ct, qdd = ck.rotation_lock_blocks(
            q[0:7], qd[0:7], self.axis, qj, qdj, self.reference_axis, ground
        )
        return c, cq, np.zeros((1, 0)), ct, qdd

    def kernel_parameters(self) -> np.ndarray:
        p = np.zeros(12)
        p[0:3] = self.axis
        p[3:6] = self.reference_axis
        return p


class SphericalJoint(Constraint):
    """Body point ``point`` coincides with ``other_point`` of ``other`` (or of ground).

    ``C = R_i + A_i u_i - R_j - A_j u_j`` (3 equations, Shabana eq. 7.126).
    """

    kernel_code = ck.SPHERICAL_JOINT
    n_equations = 3

    def __init__(
        self,
        body: RigidBody,
        point: Sequence[float],
        other_point: Sequence[float],
        other: RigidBody | None = None,
        name: str | None = None,
    ):
        self.bodies = (body,) if other is None else (body, other)
        self.name = name or f"{body.name}.spherical"
        self.point = _vector(f"{self.name}.point", point, 3)
        self.other_point = _vector(f"{self.name}.other_point", other_point, 3)

    def blocks(self, q, s, qd, sd, t):
        q, qd, qj, qdj, ground = _second_body(self, q, qd)
        c, cq, ct, qdd = ck.spherical_joint_blocks(
            q[0:7], qd[0:7], self.point, qj, qdj, self.other_point, ground
        )
        return c, cq, np.zeros((3, 0)), ct, qdd

    def kernel_parameters(self) -> np.ndarray:
        p = np.zeros(12)
        p[0:3] = self.point
        p[3:6] = self.other_point
        return p


class PrescribedVelocity(Constraint):
    """The body's centre moves along ``direction`` at constant ``speed`` (m/s).

    ``C = d.R - (x0 + V t)`` (a driving constraint, Shabana sec. 3.6); in the
    reference case ``d = x`` gives the constant-speed run (the 64th row).
    """

    kernel_code = ck.PRESCRIBED_VELOCITY
    n_equations = 1

    def __init__(
        self,
        body: RigidBody,
        speed: float,
        direction: Sequence[float] = (1.0, 0.0, 0.0),
        initial_position: float | None = None,
        name: str | None = None,
    ):
        self.bodies = (body,)
        self.name = name or f"{body.name}.prescribed_velocity"
        self.direction = _vector(f"{self.name}.direction", direction, 3, unit=True)
        try:
            self.speed = float(speed)
        except (TypeError, ValueError):
            raise ParameterError(f"{self.name}.speed", speed, "must be a number") from None
        if not np.isfinite(self.speed):
            raise ParameterError(f"{self.name}.speed", speed, "must be finite")
        if initial_position is None:
            initial_position = float(self.direction @ body.initial_position)
        self.initial_position = float(initial_position)

    def blocks(self, q, s, qd, sd, t):
        c, cq, ct, qdd = ck.prescribed_velocity_blocks(
            np.asarray(q, float), self.direction, self.initial_position, self.speed, float(t)
        )
        return c, cq, np.zeros((1, 0)), ct, qdd

    def kernel_parameters(self) -> np.ndarray:
        p = np.zeros(12)
        p[0:3] = self.direction
        p[3] = self.initial_position
        p[4] = self.speed
        return p


SurfaceFunction = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]
"""``x(s) -> (point (3,), dpoint/ds (3, n_s), d2point/ds2 (3, n_s, n_s))`` in body axes."""


class PointOnSurface(Constraint):
    """A body point lies on a parametric surface (or curve) of another body or of ground.

    ``C = R_i + A_i u_i - R_j - A_j x_bar(s) = 0`` (3 equations, ``n_s``
    surface parameters owned by this constraint). With ``s`` massless, the
    ``s`` rows of the equations of motion, ``C_s^T lambda = 0``, make the
    reaction normal to the surface: the pattern of the wheel/rail contact
    constraints (Shabana, Zaazaa & Sugiyama, *Railroad Vehicle Dynamics*,
    2008, ch. 5), here in its simplest form for testing the ``s`` machinery.

    Q_d = -[2 A_i(theta_i_dot) u_i - 2 A_j(theta_j_dot) x - 2 (d(A_j x_s)/d theta_j
    theta_j_dot) s_dot - A_j x_ss[s_dot, s_dot]].
    """

    n_equations = 3

    def __init__(
        self,
        body: RigidBody,
        point: Sequence[float],
        surface: SurfaceFunction,
        n_surface_parameters: int,
        other: RigidBody | None = None,
        initial_parameters: Sequence[float] | None = None,
        name: str | None = None,
    ):
        self.bodies = (body,) if other is None else (body, other)
        self.name = name or f"{body.name}.point_on_surface"
        self.point = _vector(f"{self.name}.point", point, 3)
        self.surface = surface
        self.n_surface_parameters = int(n_surface_parameters)
        init = (
            np.zeros(self.n_surface_parameters)
            if initial_parameters is None
            else initial_parameters
        )
        self._initial = _vector(f"{self.name}.initial_parameters", init, self.n_surface_parameters)

    def initial_surface_parameters(self) -> np.ndarray:
        return self._initial.copy()

    def blocks(self, q, s, qd, sd, t):
        q = np.asarray(q, float)
        qd = np.asarray(qd, float)
        ns = self.n_surface_parameters
        x, x_s, x_ss = self.surface(np.asarray(s, float))
        ground = len(self.bodies) == 1
        return ck.point_on_surface_blocks(
            q[0:7],
            qd[0:7],
            self.point,
            _DUMMY7 if ground else q[7:14],
            _DUMMY7 if ground else qd[7:14],
            np.asarray(x, float).reshape(3),
            np.ascontiguousarray(x_s, dtype=float).reshape(3, ns),
            np.ascontiguousarray(x_ss, dtype=float).reshape(3, ns, ns),
            np.asarray(sd, float).reshape(ns),
            ground,
        )
