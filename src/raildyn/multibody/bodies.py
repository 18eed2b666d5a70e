"""Rigid bodies described in the inertial frame by ``q = [R, theta]`` (7 coordinates).

``R`` (m) is the position of the centre of mass, ``theta = [e0, e1, e2, e3]``
the Euler parameters of the body frame (principal or not) at the centre of
mass. Kinetic energy ``T = 1/2 m R_dot^2 + 1/2 omega_bar^T J_bar omega_bar``
with ``omega_bar = 2 G_bar theta_dot`` gives the mass matrix
``diag(m I, 4 G_bar^T J_bar G_bar)`` and the quadratic velocity vector
``[0, -8 G_bar(theta_dot)^T J_bar G_bar theta_dot]`` (Shabana, *Computational
Dynamics*, 3rd ed., sec. 7.6, eqs. 7.82 and 7.91).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from raildyn.errors import ParameterError, require_positive
from raildyn.multibody import kernels

COORDINATES_PER_BODY = 7
"""Three translations plus four Euler parameters."""


def _inertia_matrix(name: str, inertia) -> np.ndarray:
    """Validate an inertia given as 3 diagonal values or a 3 x 3 matrix (kg m^2)."""
    try:
        arr = np.asarray(inertia, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(name, inertia, "must be 3 numbers or a 3 x 3 matrix") from None
    if arr.shape == (3,):
        arr = np.diag(arr)
    if arr.shape != (3, 3):
        raise ParameterError(name, inertia, "must be 3 numbers or a 3 x 3 matrix")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(name, inertia, "must be finite")
    if not np.allclose(arr, arr.T, rtol=1e-12, atol=1e-12 * np.abs(arr).max()):
        raise ParameterError(name, inertia, "must be symmetric")
    eig = np.linalg.eigvalsh(arr)
    if eig.min() <= 0.0:
        raise ParameterError(
            name, inertia, f"must be positive definite (eigenvalues {eig.tolist()})"
        )
    # Triangle inequality of principal moments: a physical rigid body has
    # I1 + I2 >= I3 for every permutation. Reject only clear violations.
    if eig[0] + eig[1] < eig[2] * (1.0 - 1e-9):
        raise ParameterError(
            name,
            inertia,
            f"principal moments {eig.tolist()} violate I1 + I2 >= I3 (no rigid body has them)",
        )
    return arr


@dataclass(eq=False)
class RigidBody:
    """A rigid body: mass, inertia about its centre of mass in the body frame, a name.

    Parameters
    ----------
    name
        Identifier used in reports and error messages.
    mass
        Mass (kg), > 0.
    inertia
        Inertia tensor about the centre of mass in body axes (kg m^2): three
        principal values or a symmetric positive definite 3 x 3 matrix.
    initial_position
        ``R`` (m) used as the default initial coordinates.
    initial_orientation
        Euler parameters used as the default initial coordinates (normalised).
    """

    name: str
    mass: float
    inertia: np.ndarray
    initial_position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    initial_orientation: np.ndarray = field(default_factory=lambda: np.array([1.0, 0, 0, 0]))

    def __post_init__(self):
        self.mass = require_positive(f"{self.name}.mass", self.mass)
        self.inertia = _inertia_matrix(f"{self.name}.inertia", self.inertia)
        self.initial_position = np.asarray(self.initial_position, dtype=float).reshape(3)
        theta = np.asarray(self.initial_orientation, dtype=float).reshape(4)
        norm = np.linalg.norm(theta)
        if not np.isfinite(norm) or norm == 0.0:
            raise ParameterError(
                f"{self.name}.initial_orientation", theta, "must be a non-zero 4-vector"
            )
        self.initial_orientation = theta / norm

    def initial_coordinates(self) -> np.ndarray:
        """``[R, theta]`` (7,) from the initial position and orientation."""
        return np.concatenate((self.initial_position, self.initial_orientation))

    def mass_matrix(self, theta: np.ndarray) -> np.ndarray:
        """7 x 7 mass matrix ``diag(m I, 4 G_bar^T J_bar G_bar)`` (Shabana eq. 7.82)."""
        out = np.empty((7, 7))
        kernels.body_mass_block(self.mass, self.inertia, np.asarray(theta, dtype=float), out)
        return out

    def quadratic_velocity(self, theta: np.ndarray, theta_dot: np.ndarray) -> np.ndarray:
        """Quadratic velocity vector (7,): zero on ``R``, gyroscopic term on ``theta``."""
        out = np.zeros(7)
        out[3:7] = kernels.body_quadratic_velocity(
            self.inertia, np.asarray(theta, dtype=float), np.asarray(theta_dot, dtype=float)
        )
        return out

    def angular_velocity_body(self, theta: np.ndarray, theta_dot: np.ndarray) -> np.ndarray:
        """``omega_bar = 2 G_bar theta_dot`` (rad/s, body frame)."""
        return 2.0 * kernels.g_bar_mat(np.asarray(theta, float)) @ np.asarray(theta_dot, float)

    def kinetic_energy(self, q7: np.ndarray, qd7: np.ndarray) -> float:
        """``1/2 m R_dot^2 + 1/2 omega_bar^T J_bar omega_bar`` (J)."""
        w = self.angular_velocity_body(q7[3:7], qd7[3:7])
        return 0.5 * self.mass * float(qd7[0:3] @ qd7[0:3]) + 0.5 * float(w @ self.inertia @ w)

    def angular_momentum(self, q7: np.ndarray, qd7: np.ndarray) -> np.ndarray:
        """Angular momentum about the centre of mass in inertial axes, ``A J_bar omega_bar``."""
        w = self.angular_velocity_body(q7[3:7], qd7[3:7])
        return kernels.rotation_h(np.asarray(q7[3:7], float)) @ (self.inertia @ w)
