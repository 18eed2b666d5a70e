"""Compiled local blocks of the built-in constraints.

Each ``*_blocks`` function returns ``(C, C_q, C_t, Q_d)`` for one constraint,
with ``C_q`` over the 7 coordinates of each of the constraint's bodies in
order, and ``Q_d = -(C_q q_dot)_q q_dot - 2 C_qt q_dot - C_tt`` (Shabana,
*Computational Dynamics*, 3rd ed., eq. 7.117). The same functions are called by
the Python constraint objects and by the batched assembly kernel.

Second derivatives of a rotated vector use the homogeneous form of ``A``
(see :mod:`raildyn.multibody.kernels`): ``d^2/dt^2 (A u) = 2 A(theta_dot) u +
(d(A u)/d theta) theta_ddot``, so the velocity-quadratic part is
``2 A(theta_dot) u``.
"""

from __future__ import annotations

import numba
import numpy as np

from raildyn.multibody.kernels import dot, mtv, mv, rotate, rotated_vector_jacobian, rotation_h

# Type codes of the batched assembly (raildyn.multibody.assembly).
EULER_NORM = 0
FIXED_TO_GROUND = 1
ROTATION_LOCK = 2
SPHERICAL_JOINT = 3
PRESCRIBED_VELOCITY = 4


@numba.njit(cache=True)
def euler_norm_blocks(q7: np.ndarray, qd7: np.ndarray):
    """``C = theta.theta - 1``; ``C_q = [0, 2 theta]``; ``Q_d = -2 theta_dot.theta_dot``.

    Shabana eq. 7.11 (the Euler-parameter normalisation constraint).
    """
    th = q7[3:7]
    thd = qd7[3:7]
    c = np.empty(1)
    c[0] = dot(th, th) - 1.0
    cq = np.zeros((1, 7))
    cq[0, 3:7] = 2.0 * th
    qd = np.empty(1)
    qd[0] = -2.0 * dot(thd, thd)
    return c, cq, np.zeros(1), qd


@numba.njit(cache=True)
def fixed_to_ground_blocks(q7: np.ndarray, position: np.ndarray, orientation: np.ndarray):
    """Body fixed to ground: ``C = [R - R0, G_bar(theta0) theta]`` (6 equations).

    ``G_bar(theta0) theta`` is the vector part of ``theta0* theta`` (the
    relative rotation), zero exactly when ``theta = +-theta0``; together with
    the norm constraint it fixes the orientation with 3 independent linear
    equations (Nikravesh, *Computer-Aided Analysis of Mechanical Systems*,
    sec. 6.4, for the Euler-parameter ground constraint). ``Q_d = 0``: linear.
    """
    gb0 = np.empty((3, 4))
    e0, e1, e2, e3 = orientation[0], orientation[1], orientation[2], orientation[3]
    gb0[0, 0], gb0[0, 1], gb0[0, 2], gb0[0, 3] = -e1, e0, e3, -e2
    gb0[1, 0], gb0[1, 1], gb0[1, 2], gb0[1, 3] = -e2, -e3, e0, e1
    gb0[2, 0], gb0[2, 1], gb0[2, 2], gb0[2, 3] = -e3, e2, -e1, e0
    c = np.empty(6)
    c[0:3] = q7[0:3] - position
    c[3:6] = mv(gb0, q7[3:7])
    cq = np.zeros((6, 7))
    for k in range(3):
        cq[k, k] = 1.0
    cq[3:6, 3:7] = gb0
    return c, cq, np.zeros(6), np.zeros(6)


@numba.njit(cache=True)
def rotation_lock_blocks(
    qi: np.ndarray,
    qdi: np.ndarray,
    axis_i: np.ndarray,
    qj: np.ndarray,
    qdj: np.ndarray,
    axis_j: np.ndarray,
    j_is_ground: bool,
):
    """Dot-1 constraint ``C = (A_j v_j)^T (A_i u_i) = 0`` (Nikravesh sec. 6.3.1).

    Keeps body axis ``u_i`` perpendicular to axis ``v_j`` of body ``j`` (or to
    the fixed inertial vector ``v_j`` if ``j`` is ground), which locks the
    relative rotation about ``u_i x v_j``. Example: the bogie-frame pitch lock
    is body ``x`` perpendicular to inertial ``z``.
    """
    a_i = rotate(qi[3:7], axis_i)
    jac_i = rotated_vector_jacobian(qi[3:7], axis_i)
    ad_i = mv(jac_i, qdi[3:7])
    quad_i = 2.0 * (rotate(qdi[3:7], axis_i))
    if j_is_ground:
        a_j = axis_j.copy()
        ad_j = np.zeros(3)
        quad_j = np.zeros(3)
        cq = np.zeros((1, 7))
    else:
        a_j = rotate(qj[3:7], axis_j)
        jac_j = rotated_vector_jacobian(qj[3:7], axis_j)
        ad_j = mv(jac_j, qdj[3:7])
        quad_j = 2.0 * (rotate(qdj[3:7], axis_j))
        cq = np.zeros((1, 14))
        cq[0, 10:14] = mtv(jac_j, a_i)
    cq[0, 3:7] = mtv(jac_i, a_j)
    c = np.empty(1)
    c[0] = dot(a_j, a_i)
    qd = np.empty(1)
    qd[0] = -(dot(quad_j, a_i) + 2.0 * dot(ad_j, ad_i) + dot(a_j, quad_i))
    return c, cq, np.zeros(1), qd


@numba.njit(cache=True)
def spherical_joint_blocks(
    qi: np.ndarray,
    qdi: np.ndarray,
    point_i: np.ndarray,
    qj: np.ndarray,
    qdj: np.ndarray,
    point_j: np.ndarray,
    j_is_ground: bool,
):
    """Spherical joint ``C = R_i + A_i u_i - R_j - A_j u_j`` (3 equations; Shabana eq. 7.126).

    With ``j`` ground, ``point_j`` is the fixed inertial point.
    """
    c = qi[0:3] + rotate(qi[3:7], point_i)
    qd = -2.0 * (rotate(qdi[3:7], point_i))
    if j_is_ground:
        cq = np.zeros((3, 7))
        c = c - point_j
    else:
        cq = np.zeros((3, 14))
        c = c - qj[0:3] - rotate(qj[3:7], point_j)
        for k in range(3):
            cq[k, 7 + k] = -1.0
        cq[:, 10:14] = -rotated_vector_jacobian(qj[3:7], point_j)
        qd = qd + 2.0 * (rotate(qdj[3:7], point_j))
    for k in range(3):
        cq[k, k] = 1.0
    cq[:, 3:7] = rotated_vector_jacobian(qi[3:7], point_i)
    return c, cq, np.zeros(3), qd


@numba.njit(cache=True)
def prescribed_velocity_blocks(
    q7: np.ndarray, direction: np.ndarray, initial_position: float, speed: float, t: float
):
    """``C = d.R - (x0 + V t)``: the body moves along ``d`` at constant speed ``V``.

    Rheonomic (Shabana sec. 3.6, driving constraints): ``C_t = -V``, ``C_tt = 0``, ``Q_d = 0``.
    """
    c = np.empty(1)
    c[0] = dot(direction, q7[0:3]) - initial_position - speed * t
    cq = np.zeros((1, 7))
    cq[0, 0:3] = direction
    ct = np.empty(1)
    ct[0] = -speed
    return c, cq, ct, np.zeros(1)


@numba.njit(cache=True)
def point_on_surface_blocks(qi, qdi, point_i, qj, qdj, x, x_s, x_ss, s_dot, j_is_ground):
    """Point ``u_i`` of body ``i`` on the surface ``x(s)`` of body ``j`` (or ground).

    ``C = R_i + A_i u_i - R_j - A_j x(s)``; ``x_s`` (3, n_s) and ``x_ss``
    (3, n_s, n_s) are the surface's first and second derivatives at ``s``.
    Returns ``(C, C_q, C_s, C_t, Q_d)`` with
    ``Q_d = -[2 A_i(theta_i_dot) u_i - 2 A_j(theta_j_dot) x
    - 2 (d(A_j x_s)/d theta_j theta_j_dot) s_dot - A_j x_ss[s_dot, s_dot]]``.
    """
    ns = s_dot.size
    c = qi[0:3] + rotate(qi[3:7], point_i)
    qdd = -2.0 * (rotate(qdi[3:7], point_i))
    curv = np.zeros(3)
    for a in range(ns):
        for b in range(ns):
            curv += x_ss[:, a, b] * (s_dot[a] * s_dot[b])
    if j_is_ground:
        cq = np.zeros((3, 7))
        c = c - x
        cs = -x_s
        qdd = qdd + curv
    else:
        cq = np.zeros((3, 14))
        a_j = rotation_h(qj[3:7])
        c = c - qj[0:3] - mv(a_j, x)
        for k in range(3):
            cq[k, 7 + k] = -1.0
        cq[:, 10:14] = -rotated_vector_jacobian(qj[3:7], x)
        cs = -(a_j @ x_s)
        qdd = qdd + 2.0 * rotate(qdj[3:7], x) + mv(a_j, curv)
        for a in range(ns):
            col = x_s[:, a].copy()
            qdd = qdd + 2.0 * s_dot[a] * mv(rotated_vector_jacobian(qj[3:7], col), qdj[3:7])
    for k in range(3):
        cq[k, k] = 1.0
    cq[:, 3:7] = rotated_vector_jacobian(qi[3:7], point_i)
    return c, cq, cs, np.zeros(3), qdd
