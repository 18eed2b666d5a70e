"""Euler parameters (unit quaternions) and the matrices built from them.

Conventions (Shabana, *Computational Dynamics*, 3rd ed., ch. 2 and 7;
also Nikravesh, *Computer-Aided Analysis of Mechanical Systems*, ch. 6):

* ``theta = [e0, e1, e2, e3]``, ``e0`` the scalar part, ``|theta| = 1``;
* ``A(theta)`` maps body-fixed components to inertial ones, ``r = R + A u_bar``;
* ``G = [-e, e~ + e0 I]`` and ``G_bar = [-e, -e~ + e0 I]`` (both 3 x 4), so that
  ``A = G G_bar^T``, the angular velocity in the inertial frame is
  ``omega = 2 G theta_dot`` and in the body frame ``omega_bar = 2 G_bar theta_dot``.

All functions take and return plain NumPy arrays; they are small enough for
numba to compile when the hot path needs them (see ``raildyn.multibody.kernels``).
"""

from __future__ import annotations

import numpy as np


def skew(v: np.ndarray) -> np.ndarray:
    """The skew-symmetric matrix ``v~`` with ``v~ w = v x w``."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def rotation_matrix(theta: np.ndarray) -> np.ndarray:
    """Rotation matrix ``A = (2 e0^2 - 1) I + 2 (e e^T + e0 e~)`` (body to inertial)."""
    e0 = theta[0]
    e = theta[1:4]
    return (2.0 * e0 * e0 - 1.0) * np.eye(3) + 2.0 * (np.outer(e, e) + e0 * skew(e))


def g_matrix(theta: np.ndarray) -> np.ndarray:
    """``G`` (3 x 4): ``omega = 2 G theta_dot`` in the inertial frame."""
    e0, e1, e2, e3 = theta
    return np.array([[-e1, e0, -e3, e2], [-e2, e3, e0, -e1], [-e3, -e2, e1, e0]])


def g_bar_matrix(theta: np.ndarray) -> np.ndarray:
    """``G_bar`` (3 x 4): ``omega_bar = 2 G_bar theta_dot`` in the body frame."""
    e0, e1, e2, e3 = theta
    return np.array([[-e1, e0, e3, -e2], [-e2, -e3, e0, e1], [-e3, e2, -e1, e0]])


def from_axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    """Euler parameters of a rotation by ``angle`` (rad) about the unit ``axis``."""
    axis = np.asarray(axis, dtype=float)
    axis = axis / np.linalg.norm(axis)
    return np.concatenate(([np.cos(angle / 2.0)], np.sin(angle / 2.0) * axis))


def from_rotation_sequence(yaw: float, pitch: float, roll: float) -> np.ndarray:
    """Euler parameters of ``A = R_z(yaw) R_y(pitch) R_x(roll)`` (angles in rad)."""
    qz = from_axis_angle(np.array([0.0, 0.0, 1.0]), yaw)
    qy = from_axis_angle(np.array([0.0, 1.0, 0.0]), pitch)
    qx = from_axis_angle(np.array([1.0, 0.0, 0.0]), roll)
    return quaternion_product(quaternion_product(qz, qy), qx)


def quaternion_product(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Hamilton product ``p q``: the rotation ``q`` followed by ``p``."""
    p0, pv = p[0], p[1:4]
    q0, qv = q[0], q[1:4]
    return np.concatenate(([p0 * q0 - pv @ qv], p0 * qv + q0 * pv + np.cross(pv, qv)))


def to_rotation_sequence(theta: np.ndarray) -> tuple[float, float, float]:
    """``(yaw, pitch, roll)`` (rad) of ``A = R_z(yaw) R_y(pitch) R_x(roll)``."""
    A = rotation_matrix(theta)
    yaw = float(np.arctan2(A[1, 0], A[0, 0]))
    pitch = float(-np.arcsin(np.clip(A[2, 0], -1.0, 1.0)))
    roll = float(np.arctan2(A[2, 1], A[2, 2]))
    return yaw, pitch, roll
