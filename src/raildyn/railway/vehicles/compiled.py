"""Compiled right-hand side of the wheelset-in-bogie model (one numba call per evaluation).

The generic path of :class:`raildyn.multibody.system.MultibodySystem` evaluates the
wheel/rail constraints, the axle torque and the creep forces through Python objects
and resolves the creep forces' dependence on the multipliers by a fixed-point
iteration with one back-substitution per iteration. This module does the same
mathematics in compiled code, for the elements of
:func:`raildyn.railway.vehicles.wheelset_in_bogie` (it is the reference
implementation for the tests, ``tests/unit/railway/test_compiled_rhs.py``):

1. the built-in elements (norms, ground, pitch lock, prescribed speed, gravity,
   springs) by :func:`raildyn.multibody.assembly.assemble_builtin`;
2. both contacts' ``C, C_q, C_s, Q_d`` by
   :func:`raildyn.railway.wheel_rail.contact_pair_kernel`, scattered by index
   arithmetic into the augmented matrix
   ``[[M, 0, C_q^T], [0, 0, C_s^T], [C_q, C_s, 0]]`` (Shabana, Zaazaa & Sugiyama,
   *Railroad Vehicle Dynamics*, 2008, sec. 5.4);
3. the axle torque ``Q_theta = 2 G^T M`` (Shabana, *Computational Dynamics*, eq. 7.97),
   with the friction brake's torque ``-T_max(t) tanh(omega_rel / omega_0)``
   (:class:`raildyn.multibody.forces.FrictionBrake`) added to it: both act about the
   axle with their reaction on the bogie frame, so the kernel applies their sum;
   ``omega_rel`` comes from the state by :func:`brake_torque_kernel`;
4. the contact kinematics (as :meth:`raildyn.railway.wheel_rail.WheelRailContact.kinematics`).

The creep forces on the wheel are ``F = Fx t1 + Fy t2``, ``M = Mz n`` at the wheel's
material point. For a fixed state their generalised force is linear in the six numbers
``f = [Fx, Fy, Mz]`` (right, left): ``Q_c = B f`` with ``B`` the generalised forces of unit
forces (Shabana eq. 7.144 and 7.97). The augmented matrix does not depend on the forces,
so one LU solve with seven right sides ``[b, B]`` gives ``x(f) = x_0 + X f`` exactly and
the normal forces ``N_k = -lambda_k[0:3] . n_k`` (:func:`raildyn.railway.wheel_rail.
normal_force_from_multipliers`) are affine in ``f``: ``N = N_0 + S f`` with ``S`` (2, 6).
The fixed point ``N = N_0 + S f(N)`` (Hertz -> creep model) is then iterated on two
numbers without further linear solves; the result is the same fixed point as the
generic path's, to the iteration tolerance.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from raildyn.contact.creep.base import as_friction
from raildyn.contact.creep.kalker_linear import KalkerLinear
from raildyn.contact.creep.polach import Polach, polach_contact_kernel
from raildyn.contact.creepage import creepage_kernel
from raildyn.contact.kalker import kalker_kernel
from raildyn.contact.normal import hertz_coefficients_kernel
from raildyn.errors import ConstraintError, ContactError, ParameterError
from raildyn.multibody import kernels as mbk
from raildyn.multibody.assembly import assemble_builtin
from raildyn.multibody.forces import LinearSpringDamper
from raildyn.profiles.kernels import evaluate
from raildyn.railway.irregularities import lateral_displacement
from raildyn.railway.wheel_rail import OK, contact_pair_kernel

POLACH = 0
"""Creep-model code: Polach (1999/2005)."""
KALKER_LINEAR = 1
"""Creep-model code: Kalker's linear theory (optionally saturated at mu N)."""

NON_CONVEX = 100
"""Status: a contact's Hertz curvature sum ``A`` or ``B`` is not positive."""
SINGULAR = 200
"""Status: the augmented matrix is singular or the accelerations are not finite."""
NOT_CONVERGED = 300
"""Status: the fixed point on the normal forces did not converge."""

CONTACT_FIELDS = ("normal_force", "a", "b", "xi_x", "xi_y", "spin", "v_ref", "fx", "fy", "mz")
"""Columns of the per-contact output rows (SI units; forces on the wheel)."""

# Layout of the integer index table passed to the kernels.
_N_Q, _N_S, _N_C, _WS, _RAIL_R, _RAIL_L, _S_R, _S_L, _ROW_R, _ROW_L, _REACTION = range(11)
# Layout of the float parameter table.
(
    _MODEL,
    _G,
    _NU,
    _E_STAR,
    _MU0,
    _KINETIC,
    _DECAY,
    _K_A,
    _K_S,
    _V_MIN,
    _LIMIT,
    _C33,
    _TOL,
    _MAX_IT,
    _HAS_TORQUE,
    _AXIS,
) = range(16)
_N_PARAMS = 19  # _AXIS takes 3


@numba.njit(cache=True, inline="always")
def _rotate_rate(a, b, u0, u1, u2):
    """``d(A(theta) u)/dt = 2 B(theta, theta_dot) u`` for ``a = theta``, ``b = theta_dot``.

    ``A(theta) u = B(theta, theta) u`` with the symmetric bilinear form
    ``B(a, b) u = (a0 b0 - a.b) u + a (b.u) + b (a.u) + a0 (b x u) + b0 (a x u)``, so the
    rate is exact for the homogeneous form (equal to ``(d(A u)/d theta) theta_dot``).
    """
    a0, a1, a2, a3 = a[0], a[1], a[2], a[3]
    b0, b1, b2, b3 = b[0], b[1], b[2], b[3]
    s = a0 * b0 - (a1 * b1 + a2 * b2 + a3 * b3)
    bu = b1 * u0 + b2 * u1 + b3 * u2
    au = a1 * u0 + a2 * u1 + a3 * u2
    return (
        2.0 * (s * u0 + a1 * bu + b1 * au + a0 * (b2 * u2 - b3 * u1) + b0 * (a2 * u2 - a3 * u1)),
        2.0 * (s * u1 + a2 * bu + b2 * au + a0 * (b3 * u0 - b1 * u2) + b0 * (a3 * u0 - a1 * u2)),
        2.0 * (s * u2 + a3 * bu + b3 * au + a0 * (b1 * u1 - b2 * u0) + b0 * (a1 * u1 - a2 * u0)),
    )


@numba.njit(cache=True, inline="always")
def _add_point_force(rhs, o, theta, u0, u1, u2, f0, f1, f2):
    """``rhs[o:o+7] += [F, 2 G_bar^T (u x A^T F)]`` (Shabana eq. 7.144), allocation-free."""
    e0, e1, e2, e3 = theta[0], theta[1], theta[2], theta[3]
    # A^T F = A(theta with -e) F for the homogeneous form
    g0, g1, g2 = mbk.rotate_components(e0, -e1, -e2, -e3, f0, f1, f2)
    m0 = u1 * g2 - u2 * g1
    m1 = u2 * g0 - u0 * g2
    m2 = u0 * g1 - u1 * g0
    rhs[o] += f0
    rhs[o + 1] += f1
    rhs[o + 2] += f2
    rhs[o + 3] += 2.0 * (-e1 * m0 - e2 * m1 - e3 * m2)
    rhs[o + 4] += 2.0 * (e0 * m0 - e3 * m1 + e2 * m2)
    rhs[o + 5] += 2.0 * (e3 * m0 + e0 * m1 - e1 * m2)
    rhs[o + 6] += 2.0 * (-e2 * m0 + e1 * m1 + e0 * m2)


@numba.njit(cache=True)
def add_spring_dampers(q, qd, body_i, body_j, params, rhs):
    """Linear spring-dampers along fixed axes into ``rhs`` (allocation-free).

    The same element as :func:`raildyn.multibody.assembly.spring_damper_local`
    (``params = [u_i(3), u_j(3), d(3), k, c, L0]``, ``F = -(k (d.(r_i - r_j) - L0) +
    c d.(v_i - v_j)) d`` on ``i`` at ``u_i``, ``-F`` on ``j`` at ``u_j``; ``j < 0`` is
    ground with ``u_j`` inertial). Written with scalars: the twelve suspension elements
    cost 1-2 us here against ~9 us through the array helpers.
    """
    for k in range(body_i.size):
        p = params[k]
        oi = 7 * body_i[k]
        ti = q[oi + 3 : oi + 7]
        ri = mbk.rotate_components(ti[0], ti[1], ti[2], ti[3], p[0], p[1], p[2])
        vi = _rotate_rate(ti, qd[oi + 3 : oi + 7], p[0], p[1], p[2])
        gap = 0.0
        rate = 0.0
        if body_j[k] < 0:
            for a in range(3):
                gap += p[6 + a] * (q[oi + a] + ri[a] - p[3 + a])
                rate += p[6 + a] * (qd[oi + a] + vi[a])
        else:
            oj = 7 * body_j[k]
            tj = q[oj + 3 : oj + 7]
            rj = mbk.rotate_components(tj[0], tj[1], tj[2], tj[3], p[3], p[4], p[5])
            vj = _rotate_rate(tj, qd[oj + 3 : oj + 7], p[3], p[4], p[5])
            for a in range(3):
                gap += p[6 + a] * (q[oi + a] + ri[a] - q[oj + a] - rj[a])
                rate += p[6 + a] * (qd[oi + a] + vi[a] - qd[oj + a] - vj[a])
        magnitude = -(p[9] * (gap - p[11]) + p[10] * rate)
        f0, f1, f2 = magnitude * p[6], magnitude * p[7], magnitude * p[8]
        _add_point_force(rhs, oi, ti, p[0], p[1], p[2], f0, f1, f2)
        if body_j[k] >= 0:
            oj = 7 * body_j[k]
            _add_point_force(rhs, oj, q[oj + 3 : oj + 7], p[3], p[4], p[5], -f0, -f1, -f2)


@numba.njit(cache=True)
def brake_torque_kernel(q, qd, body, reaction, axis, limit, regularisation_speed):
    """Friction-brake torque (N m) about ``A_i axis``: ``-T_max tanh(omega_rel / omega_0)``.

    The compiled form of :meth:`raildyn.multibody.forces.FrictionBrake.torque`:
    ``omega_rel = (omega_i - omega_j) . A_i a_bar``, ``omega = 2 G theta_dot``; ``body``
    and ``reaction`` are body indices (``reaction < 0``: ground).
    """
    if limit == 0.0:
        return 0.0
    oi = 7 * body
    theta = q[oi + 3 : oi + 7]
    direction = mbk.rotate(theta, axis)
    omega = 2.0 * mbk.mv(mbk.g_mat(theta), qd[oi + 3 : oi + 7])
    if reaction >= 0:
        oj = 7 * reaction
        omega -= 2.0 * mbk.mv(mbk.g_mat(q[oj + 3 : oj + 7]), qd[oj + 3 : oj + 7])
    return -limit * math.tanh(mbk.dot(omega, direction) / regularisation_speed)


@numba.njit(cache=True)
def assemble_wheelset_in_bogie(
    t, q, s, qd, sd, torque, tables, layout, geometry, aug, rhs, residual, time_derivative
):
    """Fill ``aug`` and ``rhs`` (without creep forces), ``C`` and ``C_t``; return a status.

    ``tables`` are the system's built-in element tables, ``geometry`` the profile
    arrays of both contacts (order of :func:`contact_pair_kernel`), ``torque`` the
    axle torque (N m) at ``t`` with its axis in ``layout``-indexed parameters.
    """
    (masses, inertias, con_codes, con_bi, con_bj, con_params, con_rows) = tables[0:7]
    (frc_codes, frc_bi, frc_bj, frc_params, torque_axis) = tables[7:12]
    (spring_bi, spring_bj, spring_params) = tables[12:15]
    n_q, n_s = layout[_N_Q], layout[_N_S]
    n_qs = n_q + n_s
    assemble_builtin(
        q, qd, t, masses, inertias, con_codes, con_bi, con_bj, con_params, con_rows,
        frc_codes, frc_bi, frc_bj, frc_params, n_qs, aug, rhs, residual, time_derivative,
    )  # fmt: skip
    rhs[n_q:n_qs] = 0.0
    add_spring_dampers(q, qd, spring_bi, spring_bj, spring_params, rhs)
    ws = 7 * layout[_WS]
    rails = (7 * layout[_RAIL_R], 7 * layout[_RAIL_L])
    s_starts = (layout[_S_R], layout[_S_L])
    rows = (layout[_ROW_R], layout[_ROW_L])
    surface = np.empty(8)
    surface_dot = np.empty(8)
    for k in range(2):
        for a in range(4):
            surface[4 * k + a] = s[s_starts[k] + a]
            surface_dot[4 * k + a] = sd[s_starts[k] + a]
    c = np.empty(10)
    cq_w = np.empty((10, 7))
    cq_r = np.empty((10, 7))
    cs = np.empty((10, 4))
    qdd = np.empty(10)
    (wb_r, wc_r, wb_l, wc_l, numbers, rb_r, rc_r, rb_l, rc_l, irr_r, irr_l) = geometry
    status = contact_pair_kernel(
        q[ws : ws + 7], q[rails[0] : rails[0] + 7], q[rails[1] : rails[1] + 7], surface,
        qd[ws : ws + 7], qd[rails[0] : rails[0] + 7], qd[rails[1] : rails[1] + 7], surface_dot,
        wb_r, wc_r, wb_l, wc_l, numbers, rb_r, rc_r, rb_l, rc_l, irr_r, irr_l,
        c, cq_w, cq_r, cs, qdd,
    )  # fmt: skip
    if status != OK:
        return status
    for k in range(2):
        for a in range(5):
            src = 5 * k + a
            r = rows[k] + a
            row = n_qs + r
            residual[r] = c[src]
            time_derivative[r] = 0.0
            rhs[row] = qdd[src]
            for col in range(7):
                aug[row, ws + col] = cq_w[src, col]
                aug[ws + col, row] = cq_w[src, col]
                aug[row, rails[k] + col] = cq_r[src, col]
                aug[rails[k] + col, row] = cq_r[src, col]
            for col in range(4):
                sc = n_q + s_starts[k] + col
                aug[row, sc] = cs[src, col]
                aug[sc, row] = cs[src, col]
    if torque != 0.0:
        theta = q[ws + 3 : ws + 7]
        moment = torque * mbk.rotate(theta, torque_axis)
        rhs[ws + 3 : ws + 7] += mbk.moment_generalized(theta, moment)
        reaction = layout[_REACTION]
        if reaction >= 0:
            o = 7 * reaction
            rhs[o + 3 : o + 7] += mbk.moment_generalized(q[o + 3 : o + 7], -moment)
    return OK


@numba.njit(cache=True)
def contact_kinematics(qw, qwd, qr, qrd, surface, breaks_w, coef_w, r0, offset, sigma,
                       breaks_r, coef_r, irregularity, out):  # fmt: skip
    """Contact frame, material points and velocities, curvatures of one contact.

    The compiled form of :meth:`raildyn.railway.wheel_rail.WheelRailContact.kinematics`.
    ``out`` (29,): ``t1, t2, n, wheel point u_w (wheelset frame), rail point u_r (rail
    frame), wheel velocity, rail velocity, wheel omega, rail omega`` (3 each), then
    the Hertz curvature sums ``A, B`` (1/m).
    """
    phi, u_w, x, u_r = surface[0], surface[1], surface[2], surface[3]
    f, f1, f2, _ = evaluate(breaks_w, coef_w, u_w)
    g, g1, g2, _ = evaluate(breaks_r, coef_r, u_r)
    d0, d1, _, _ = lateral_displacement(irregularity, x)
    radius = r0 + f
    wheel_body = np.empty(3)
    wheel_body[0] = radius * math.sin(phi)
    wheel_body[1] = sigma * (offset + u_w)
    wheel_body[2] = -radius * math.cos(phi)
    theta_r = qr[3:7]
    rail_local = np.empty(3)
    rail_local[0] = x
    rail_local[1] = sigma * u_r
    rail_local[2] = g
    rail_arm = mbk.rotate(theta_r, rail_local)
    rail_arm[1] += d0
    e_x = np.zeros(3)
    e_x[0] = 1.0
    t1 = mbk.rotate(theta_r, e_x)
    t1[1] += d1
    t2_local = np.empty(3)
    t2_local[0] = 0.0
    t2_local[1] = sigma
    t2_local[2] = g1
    t2 = mbk.rotate(theta_r, t2_local)
    # n = sigma t1 x t2 (points from the rail into the wheel on both sides)
    n = np.empty(3)
    n[0] = sigma * (t1[1] * t2[2] - t1[2] * t2[1])
    n[1] = sigma * (t1[2] * t2[0] - t1[0] * t2[2])
    n[2] = sigma * (t1[0] * t2[1] - t1[1] * t2[0])
    n /= math.sqrt(mbk.dot(n, n))
    t1 /= math.sqrt(mbk.dot(t1, t1))
    lateral = np.empty(3)
    lateral[0] = n[1] * t1[2] - n[2] * t1[1]
    lateral[1] = n[2] * t1[0] - n[0] * t1[2]
    lateral[2] = n[0] * t1[1] - n[1] * t1[0]
    rail_material = mbk.rotate_transpose(theta_r, rail_arm)
    out[0:3] = t1
    out[3:6] = lateral
    out[6:9] = n
    out[9:12] = wheel_body
    out[12:15] = rail_material
    out[15:18] = mbk.point_velocity(qw, qwd, wheel_body)
    out[18:21] = mbk.point_velocity(qr, qrd, rail_material)
    out[21:24] = 2.0 * mbk.mv(mbk.g_mat(qw[3:7]), qwd[3:7])
    out[24:27] = 2.0 * mbk.mv(mbk.g_mat(theta_r), qrd[3:7])
    slope = 1.0 + f1 * f1
    rolling = 1.0 / (math.sqrt(slope) * radius)
    wheel_lateral = -f2 / slope**1.5
    rail_lateral = -g2 / (1.0 + g1 * g1) ** 1.5
    out[27] = 0.5 * rolling
    out[28] = 0.5 * (wheel_lateral + rail_lateral)


@numba.njit(cache=True)
def hertz_semi_axes(normal_force, curvature_a, curvature_b, m, n, contact_modulus):
    """Hertz semi-axes ``(a, b)`` (m) from the coefficients ``m, n`` of the curvatures.

    The same formulas as :func:`raildyn.contact.normal.hertz_kernel`,
    ``c = (3 N / (4 E* (A + B)))^(1/3)``, major ``m c`` along the smaller curvature
    sum, minor ``n c`` (Johnson, *Contact Mechanics*, 1985, sec. 4.2); ``m, n``
    depend on the curvatures only, so they are computed once per state.
    """
    scale = (3.0 * normal_force / (4.0 * contact_modulus * (curvature_a + curvature_b))) ** (
        1.0 / 3.0
    )
    if curvature_a <= curvature_b:
        return m * scale, n * scale
    return n * scale, m * scale


@numba.njit(cache=True)
def creep_forces_kernel(normal_force, curvature_a, curvature_b, m, n, xi_x, xi_y, spin, v_ref,
                        p):  # fmt: skip
    """``(a, b, Fx, Fy, Mz)`` of one contact: Hertz ellipse, then the creep model.

    ``m, n`` are the Hertz coefficients of the curvature sums
    (:func:`raildyn.contact.normal.hertz_coefficients_kernel`). Zero ellipse and
    forces when ``normal_force <= 0`` (the wheel lifts).
    """
    if normal_force <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    a, b = hertz_semi_axes(normal_force, curvature_a, curvature_b, m, n, p[_E_STAR])
    g = p[_G]
    if p[_MODEL] == POLACH:
        fx, fy, mz = polach_contact_kernel(
            normal_force, a, b, g, p[_NU], xi_x, xi_y, spin, p[_MU0], p[_KINETIC], p[_DECAY],
            v_ref, p[_K_A], p[_K_S],
        )  # fmt: skip
        return a, b, fx, fy, mz
    # Kalker's linear theory (raildyn.contact.creep.kalker_linear)
    c11, c22, c23 = kalker_kernel(a / b, p[_NU])
    c = math.sqrt(a * b)
    fx = g * c * c * c11 * xi_x
    fy = g * c * c * c22 * xi_y + g * c**3 * c23 * spin
    mz = -g * c**3 * c23 * xi_y
    if not math.isnan(p[_C33]):
        mz += g * c**4 * p[_C33] * spin
    if p[_LIMIT] != 0.0:
        slip = abs(v_ref) * math.hypot(xi_x, xi_y)
        mu = p[_MU0] * ((1.0 - p[_KINETIC]) * math.exp(-p[_DECAY] * slip) + p[_KINETIC])
        bound = mu * normal_force
        total = math.hypot(fx, fy)
        if total > bound:
            scale = bound / total
            fx, fy, mz = fx * scale, fy * scale, mz * scale
    return a, b, fx, fy, mz


@numba.njit(cache=True)
def gauss_solve(a, b):
    """Solve ``a x = b`` (``b`` (n, k)) by Gaussian elimination with partial pivoting.

    ``a`` and ``b`` are overwritten (``b`` holds ``x``); returns ``False`` if a pivot
    is zero. For the small blocks of :func:`condensed_solve` plain loops beat the
    LAPACK call, whose fixed cost (layout copies, checks) dominates below ~40 rows.
    """
    n = a.shape[0]
    k = b.shape[1]
    for col in range(n):
        pivot = col
        big = abs(a[col, col])
        for r in range(col + 1, n):
            if abs(a[r, col]) > big:
                big = abs(a[r, col])
                pivot = r
        if big == 0.0:
            return False
        if pivot != col:
            for j in range(n):
                a[col, j], a[pivot, j] = a[pivot, j], a[col, j]
            for j in range(k):
                b[col, j], b[pivot, j] = b[pivot, j], b[col, j]
        inverse = 1.0 / a[col, col]
        for r in range(col + 1, n):
            factor = a[r, col] * inverse
            if factor != 0.0:
                for j in range(col + 1, n):
                    a[r, j] -= factor * a[col, j]
                for j in range(k):
                    b[r, j] -= factor * b[col, j]
    for col in range(n - 1, -1, -1):
        inverse = 1.0 / a[col, col]
        for j in range(k):
            value = b[col, j]
            for c in range(col + 1, n):
                value -= a[col, c] * b[c, j]
            b[col, j] = value * inverse
    return True


@numba.njit(cache=True)
def condensed_solve(aug, right_sides, condensation):
    """Solve ``aug X = right_sides`` with the bodies fixed to ground eliminated first.

    ``condensation = (kept, coordinates, rows)``: augmented indices kept, the fixed
    bodies' coordinates ``E_c`` and the rows ``E_r`` of their ground and norm
    constraints (``aug[E_r, E_c]`` square and regular, ``aug[kept, E_r] = 0``).
    Block elimination of the symmetric system:
    ``u = aug[E_r, E_c]^-1 b[E_r]`` (their accelerations),
    ``x_K = aug[K, K]^-1 (b[K] - aug[K, E_c] u)``,
    ``v = aug[E_r, E_c]^-T (b[E_c] - aug[E_c, E_c] u - aug[E_c, K] x_K)`` (their multipliers).
    With no fixed bodies it is one dense solve.
    """
    kept, coords, rows = condensation
    if coords.size == 0:
        return np.linalg.solve(aug, right_sides)
    n_rhs = right_sides.shape[1]
    nk, ne = kept.size, coords.size
    a_kk = np.empty((nk, nk))
    for i in range(nk):
        for j in range(nk):
            a_kk[i, j] = aug[kept[i], kept[j]]
    g = np.empty((ne, ne))
    for i in range(ne):
        for j in range(ne):
            g[i, j] = aug[rows[i], coords[j]]
    b_e = np.empty((ne, n_rhs))
    for i in range(ne):
        b_e[i] = right_sides[rows[i]]
    g_t = np.ascontiguousarray(g.T)
    ok = gauss_solve(g, b_e)
    u = b_e
    b_k = np.empty((nk, n_rhs))
    for i in range(nk):
        b_k[i] = right_sides[kept[i]]
        for j in range(ne):
            coupling = aug[kept[i], coords[j]]
            if coupling != 0.0:
                for c in range(n_rhs):
                    b_k[i, c] -= coupling * u[j, c]
    ok = ok and gauss_solve(a_kk, b_k)
    x_k = b_k
    b_c = np.empty((ne, n_rhs))
    for i in range(ne):
        b_c[i] = right_sides[coords[i]]
        for j in range(ne):
            coupling = aug[coords[i], coords[j]]
            if coupling != 0.0:
                for c in range(n_rhs):
                    b_c[i, c] -= coupling * u[j, c]
        for j in range(nk):
            coupling = aug[coords[i], kept[j]]
            if coupling != 0.0:
                for c in range(n_rhs):
                    b_c[i, c] -= coupling * x_k[j, c]
    ok = ok and gauss_solve(g_t, b_c)
    v = b_c
    out = np.empty_like(right_sides)
    if not ok:
        out[:] = np.nan  # reported as SINGULAR by the caller
    for i in range(nk):
        out[kept[i]] = x_k[i]
    for i in range(ne):
        out[coords[i]] = u[i]
        out[rows[i]] = v[i]
    return out


@numba.njit(cache=True)
def solve_wheelset_in_bogie(t, y, torque, tables, layout, geometry, condensation, p, aug, rhs,
                            residual, time_derivative, out_x, out_contacts):  # fmt: skip
    """Accelerations and multipliers with the creep forces at their fixed point.

    Writes ``out_x = [q_dd, s_dd, lambda]`` (n_aug,) and ``out_contacts`` (2, 10)
    (:data:`CONTACT_FIELDS`); returns ``(status, iterations)``.
    """
    n_q, n_s, n_c = layout[_N_Q], layout[_N_S], layout[_N_C]
    n_qs = n_q + n_s
    n_aug = n_qs + n_c
    q = y[0:n_q]
    s = y[n_q:n_qs]
    qd = y[n_qs : n_qs + n_q]
    sd = y[n_qs + n_q :]
    status = assemble_wheelset_in_bogie(
        t, q, s, qd, sd, torque, tables, layout, geometry, aug, rhs, residual, time_derivative
    )
    if status != OK:
        return status, 0
    (wb_r, wc_r, wb_l, wc_l, numbers, rb_r, rc_r, rb_l, rc_l, irr_r, irr_l) = geometry
    ws = 7 * layout[_WS]
    rails = (7 * layout[_RAIL_R], 7 * layout[_RAIL_L])
    s_starts = (layout[_S_R], layout[_S_L])
    rows = (layout[_ROW_R], layout[_ROW_L])
    # Right sides: [b, unit Fx, Fy, Mz of the right contact, the same of the left].
    right_sides = np.zeros((n_aug, 7))
    right_sides[:, 0] = rhs
    kin = np.empty((2, 29))
    creep = np.empty((2, 4))  # xi_x, xi_y, spin, v_ref
    for k in range(2):
        sk = s_starts[k]
        rk = rails[k]
        if k == 0:
            breaks_w, coef_w, breaks_r, coef_r, irr = wb_r, wc_r, rb_r, rc_r, irr_r
            sigma = -1.0
        else:
            breaks_w, coef_w, breaks_r, coef_r, irr = wb_l, wc_l, rb_l, rc_l, irr_l
            sigma = 1.0
        contact_kinematics(
            q[ws : ws + 7], qd[ws : ws + 7], q[rk : rk + 7], qd[rk : rk + 7], s[sk : sk + 4],
            breaks_w, coef_w, numbers[k], numbers[2 + k], sigma, breaks_r, coef_r, irr, kin[k],
        )  # fmt: skip
        row = kin[k]
        t1, t2, n = row[0:3], row[3:6], row[6:9]
        # The contact point slides along the rail at x_dot: only its t1 part enters V_ref.
        contact_velocity = sd[sk + 2] * t1
        xi_x, xi_y, spin, v_ref = creepage_kernel(
            t1, t2, n, row[15:18], row[21:24], row[18:21], row[24:27], contact_velocity,
            p[_V_MIN],
        )  # fmt: skip
        creep[k, 0], creep[k, 1], creep[k, 2], creep[k, 3] = xi_x, xi_y, spin, v_ref
        theta_w = q[ws + 3 : ws + 7]
        theta_r = q[rk + 3 : rk + 7]
        for j in range(2):
            direction = row[0:3] if j == 0 else row[3:6]
            gw = mbk.point_force_generalized(theta_w, row[9:12], direction)
            gr = mbk.point_force_generalized(theta_r, row[12:15], -direction)
            col = 1 + 3 * k + j
            right_sides[ws : ws + 7, col] = gw
            right_sides[rk : rk + 7, col] = gr
        col = 3 + 3 * k
        right_sides[ws + 3 : ws + 7, col] = mbk.moment_generalized(theta_w, n)
        right_sides[rk + 3 : rk + 7, col] = mbk.moment_generalized(theta_r, -n)
    hertz = np.empty((2, 2))
    for k in range(2):
        if not (kin[k, 27] > 0.0 and kin[k, 28] > 0.0):
            return NON_CONVEX + k, 0
        m, n, _, _ = hertz_coefficients_kernel(kin[k, 27], kin[k, 28])
        hertz[k, 0], hertz[k, 1] = m, n
    solution = condensed_solve(aug, right_sides, condensation)
    # N_k = -lambda_k[0:3] . n_k = base[k] + sens[k] . f
    base = np.zeros(2)
    sens = np.zeros((2, 6))
    for k in range(2):
        for a in range(3):
            r = n_qs + rows[k] + a
            nk = kin[k, 6 + a]
            base[k] -= solution[r, 0] * nk
            for j in range(6):
                sens[k, j] -= solution[r, 1 + j] * nk
    forces = np.zeros(6)
    normal = base.copy()
    tol = p[_TOL]
    iterations = 0
    converged = False
    while iterations < int(p[_MAX_IT]):
        iterations += 1
        for k in range(2):
            a, b, fx, fy, mz = creep_forces_kernel(
                normal[k], kin[k, 27], kin[k, 28], hertz[k, 0], hertz[k, 1], creep[k, 0],
                creep[k, 1], creep[k, 2], creep[k, 3], p,
            )  # fmt: skip
            forces[3 * k], forces[3 * k + 1], forces[3 * k + 2] = fx, fy, mz
        change = 0.0
        scale = 1e-300
        for k in range(2):
            mapped = base[k]
            for j in range(6):
                mapped += sens[k, j] * forces[j]
            change = max(change, abs(mapped - normal[k]))
            scale = max(scale, abs(mapped))
            normal[k] = mapped
        if change <= tol * scale:
            converged = True
            break
    if not converged:
        return NOT_CONVERGED, iterations
    # Forces of the last evaluation belong to the normal forces before the update;
    # re-evaluate at the converged normal forces so that x and the outputs agree.
    for k in range(2):
        a, b, fx, fy, mz = creep_forces_kernel(
            normal[k], kin[k, 27], kin[k, 28], hertz[k, 0], hertz[k, 1], creep[k, 0],
            creep[k, 1], creep[k, 2], creep[k, 3], p,
        )  # fmt: skip
        forces[3 * k], forces[3 * k + 1], forces[3 * k + 2] = fx, fy, mz
        out_contacts[k, 1], out_contacts[k, 2] = a, b
    for r in range(n_aug):
        value = solution[r, 0]
        for j in range(6):
            value += solution[r, 1 + j] * forces[j]
        if not math.isfinite(value):
            return SINGULAR, iterations
        out_x[r] = value
    for k in range(2):
        normal_k = 0.0
        for a in range(3):
            normal_k -= out_x[n_qs + rows[k] + a] * kin[k, 6 + a]
        out_contacts[k, 0] = normal_k
        for j in range(4):
            out_contacts[k, 3 + j] = creep[k, j]
        for j in range(3):
            out_contacts[k, 7 + j] = forces[3 * k + j]
    return OK, iterations


@numba.njit(cache=True)
def rhs_wheelset_in_bogie(t, y, torque, tables, layout, geometry, condensation, p, aug, rhs,
                          residual, time_derivative, out_x, out_contacts, out_dydt):  # fmt: skip
    """``dy/dt = [q_dot, s_dot, q_dd, s_dd]`` into ``out_dydt``; ``(status, iterations)``."""
    status, iterations = solve_wheelset_in_bogie(
        t, y, torque, tables, layout, geometry, condensation, p, aug, rhs, residual,
        time_derivative, out_x, out_contacts,
    )  # fmt: skip
    if status != OK:
        return status, iterations
    n_qs = layout[_N_Q] + layout[_N_S]
    out_dydt[0:n_qs] = y[n_qs:]
    out_dydt[n_qs:] = out_x[0:n_qs]
    return OK, iterations


@numba.njit(cache=True)
def _min_norm_correction(aug, n_qs, n_c, residual, out):
    """``out = J^T (J J^T)^-1 residual`` with ``J = aug[n_qs:, :n_qs]``; ``False`` if singular."""
    jjt = np.zeros((n_c, n_c))
    for i in range(n_c):
        for j in range(i, n_c):
            acc = 0.0
            for c in range(n_qs):
                acc += aug[n_qs + i, c] * aug[n_qs + j, c]
            jjt[i, j] = acc
            jjt[j, i] = acc
    y = np.empty((n_c, 1))
    y[:, 0] = residual
    if not gauss_solve(jjt, y):
        return False
    for c in range(n_qs):
        acc = 0.0
        for i in range(n_c):
            acc += aug[n_qs + i, c] * y[i, 0]
        out[c] = acc
    return True


@numba.njit(cache=True)
def stabilise_wheelset_in_bogie(t, y, torque, tables, layout, geometry, aug, rhs, residual,
                                time_derivative, tolerance, max_iterations, out_y):  # fmt: skip
    """Violation of ``C = 0`` and ``C_dot = 0`` at ``y`` and, above ``tolerance``, projection.

    The coordinate projection of :mod:`raildyn.integrate.projection` in compiled
    code: Gauss-Newton with the minimum-norm step ``dz = -J^T (J J^T)^-1 C`` on
    ``z = [q, s]`` until ``max|C| <= tolerance``, then the minimum-norm velocity
    correction to ``J z_dot + C_t = 0`` (Hairer & Wanner, *Solving ODEs II*,
    sec. VII.2). Returns ``(status, max|C|, max|C_dot|, newton_iterations)`` of the
    state *before* the projection; ``out_y`` is the (projected) state.
    """
    n_q, n_s, n_c = layout[_N_Q], layout[_N_S], layout[_N_C]
    n_qs = n_q + n_s
    out_y[:] = y
    z = out_y[0:n_qs]
    v = out_y[n_qs:]
    correction = np.empty(n_qs)
    position, velocity = 0.0, 0.0
    iterations = 0
    for iterations in range(max_iterations + 1):
        status = assemble_wheelset_in_bogie(
            t, z[0:n_q], z[n_q:n_qs], v[0:n_q], v[n_q:], torque, tables, layout, geometry,
            aug, rhs, residual, time_derivative,
        )  # fmt: skip
        if status != OK:
            return status, position, velocity, iterations
        norm = 0.0
        for r in range(n_c):
            norm = max(norm, abs(residual[r]))
        if iterations == 0:
            position = norm
            for r in range(n_c):
                rate = time_derivative[r]
                for c in range(n_qs):
                    rate += aug[n_qs + r, c] * v[c]
                velocity = max(velocity, abs(rate))
            if position <= tolerance and velocity <= tolerance:
                return OK, position, velocity, 0
        if not math.isfinite(norm):
            return SINGULAR, position, velocity, iterations
        if norm <= tolerance:
            break
        if iterations == max_iterations:
            return NOT_CONVERGED, position, velocity, iterations
        if not _min_norm_correction(aug, n_qs, n_c, residual, correction):
            return SINGULAR, position, velocity, iterations
        for c in range(n_qs):
            z[c] -= correction[c]
    # velocities, with J and C_t at the projected positions (the last assembly)
    rates = np.empty(n_c)
    for r in range(n_c):
        rate = time_derivative[r]
        for c in range(n_qs):
            rate += aug[n_qs + r, c] * v[c]
        rates[r] = rate
    if not _min_norm_correction(aug, n_qs, n_c, rates, correction):
        return SINGULAR, position, velocity, iterations
    for c in range(n_qs):
        v[c] -= correction[c]
    return OK, position, velocity, iterations


def creep_parameters(creep_model, friction, material, minimum_speed) -> np.ndarray | None:
    """Float table of a creep model for the kernels, or ``None`` if it has no compiled form.

    ``friction`` is resolved as the Python path does (``as_friction(friction,
    model.friction)``).
    """
    p = np.zeros(_N_PARAMS)
    if isinstance(creep_model, Polach):
        p[_MODEL] = POLACH
        p[_K_A], p[_K_S] = creep_model.k_adhesion, creep_model.k_slip
        law = as_friction(friction, creep_model.friction)
    elif isinstance(creep_model, KalkerLinear):
        p[_MODEL] = KALKER_LINEAR
        p[_LIMIT] = 1.0 if creep_model.limit_to_friction else 0.0
        coefficient = creep_model.spin_moment_coefficient
        p[_C33] = np.nan if coefficient is None else float(coefficient)
        if friction is None and creep_model.friction is None:
            law = None
        else:
            law = as_friction(friction, creep_model.friction)
        if law is None and creep_model.limit_to_friction:
            return None  # the Python path raises its own error for this case
    else:
        return None
    if law is not None:
        p[_MU0], p[_KINETIC], p[_DECAY] = law.static, law.kinetic_ratio, law.decay
    else:
        p[_MU0], p[_KINETIC] = 1.0, 1.0
    p[_G] = material.shear_modulus
    p[_NU] = material.poisson_ratio
    p[_E_STAR] = material.contact_modulus
    p[_V_MIN] = minimum_speed
    return p


def _ground_condensation(system):
    """Index sets of :func:`condensed_solve` for the bodies held only by their own constraints.

    A body qualifies when the constraints on it alone (its norm, a ground fixing)
    have exactly 7 equations: its accelerations follow from them, its multipliers
    from its own rows. Other constraints (the contacts) may involve it.
    """
    n_qs = system.n_qs
    coords, rows = [], []
    for k, body in enumerate(system.bodies):
        own = [c for c in system.constraints if len(c.bodies) == 1 and c.bodies[0] is body]
        own_rows = [r for c in own for r in range(*system.constraint_rows(c).indices(system.n_c))]
        if len(own_rows) == 7 and any(type(c).__name__ == "FixedToGround" for c in own):
            coords.extend(range(7 * k, 7 * k + 7))
            rows.extend(n_qs + r for r in own_rows)
    eliminated = set(coords) | set(rows)
    kept = [i for i in range(system.n_aug) if i not in eliminated]
    return (
        np.array(kept, dtype=np.int64),
        np.array(coords, dtype=np.int64),
        np.array(rows, dtype=np.int64),
    )


class CompiledWheelsetInBogie:
    """Evaluator of the wheelset-in-bogie system in compiled code.

    Attach it with :meth:`raildyn.multibody.system.MultibodySystem.attach_evaluator`;
    the system then sends :meth:`~MultibodySystem.rhs`, :meth:`~MultibodySystem.solve`
    and :meth:`~MultibodySystem.assemble` here (fixed-point coupling, no Baumgarte;
    otherwise the generic path runs).

    Parameters
    ----------
    system
        The finalised :class:`MultibodySystem` built by the model.
    contacts
        The two :class:`raildyn.railway.wheel_rail.WheelRailConstraint` (right, left).
    creep_parameters
        Table from :func:`creep_parameters`.
    wheelset, reaction_body
        Wheelset body and the body carrying the axle torque's and the brake's
        reaction (or ``None``).
    torque
        ``T(t)`` (N m) about the wheelset's body ``y`` axis, or ``None``.
    brake
        A :class:`raildyn.multibody.forces.FrictionBrake` on the wheelset about the
        same axis with the same reaction body, or ``None``.
    tolerance, max_iterations
        Relative change of the normal forces at which the fixed point stops, and
        the iteration limit.
    """

    def __init__(
        self,
        system,
        contacts,
        creep_parameters: np.ndarray,
        wheelset,
        torque=None,
        torque_axis=(0.0, 1.0, 0.0),
        reaction_body=None,
        brake=None,
        tolerance: float = 1e-12,
        max_iterations: int = 50,
    ):
        system._ready()
        self.system = system
        self.contacts = tuple(contacts)
        right, left = self.contacts
        if system._python_constraints != [right, left]:
            raise ConstraintError(
                "compiled wheelset-in-bogie: the system's Python constraints must be exactly "
                f"the two contacts, got {[c.name for c in system._python_constraints]}"
            )
        python_forces = [f for f in system._python_forces]
        expected = (0 if torque is None else 1) + (0 if brake is None else 1)
        if len(python_forces) > expected:
            raise ConstraintError(
                "compiled wheelset-in-bogie: unsupported Python force elements "
                f"{[f.name for f in python_forces]}"
            )
        self.torque = torque
        self.brake = brake
        if brake is not None:
            if brake.bodies[0] is not wheelset or not np.allclose(brake.axis, torque_axis):
                raise ConstraintError(
                    "compiled wheelset-in-bogie: the brake must act on the wheelset about the "
                    "axle torque's axis"
                )
            brake_reaction = brake.bodies[1] if len(brake.bodies) == 2 else None
            if brake_reaction is not reaction_body:
                raise ConstraintError(
                    "compiled wheelset-in-bogie: the brake's reaction body must be the axle "
                    "torque's"
                )
        # spring-dampers go to the scalar routine, the other built-in forces (gravity)
        # to the system's batched assembly
        spring = system._frc_codes == LinearSpringDamper.kernel_code
        other = ~spring
        tables = (
            system._masses, system._inertias, system._con_codes, system._con_bi,
            system._con_bj, system._con_params, system._con_rows, system._frc_codes[other],
            system._frc_bi[other], system._frc_bj[other], system._frc_params[other],
            np.asarray(torque_axis, dtype=float), system._frc_bi[spring],
            system._frc_bj[spring], system._frc_params[spring],
        )  # fmt: skip
        self.tables = tuple(np.ascontiguousarray(a) for a in tables)
        layout = np.zeros(11, dtype=np.int64)
        layout[_N_Q], layout[_N_S], layout[_N_C] = system.n_q, system.n_s, system.n_c
        layout[_WS] = system.body_index(wheelset)
        layout[_RAIL_R] = system.body_index(right.bodies[1])
        layout[_RAIL_L] = system.body_index(left.bodies[1])
        layout[_S_R] = system.surface_slice(right).start
        layout[_S_L] = system.surface_slice(left).start
        layout[_ROW_R] = system.constraint_rows(right).start
        layout[_ROW_L] = system.constraint_rows(left).start
        layout[_REACTION] = -1 if reaction_body is None else system.body_index(reaction_body)
        self.layout = layout
        self.condensation = _ground_condensation(system)
        cr, cl = right.contact, left.contact
        numbers = np.array(
            [
                cr.wheel.nominal_radius,
                cl.wheel.nominal_radius,
                cr.wheel.tape_circle_offset,
                cl.wheel.tape_circle_offset,
            ]
        )
        self.geometry = (
            cr._wheel_breaks, cr._wheel_coefficients, cl._wheel_breaks, cl._wheel_coefficients,
            numbers, cr._rail_breaks, cr._rail_coefficients, cl._rail_breaks,
            cl._rail_coefficients, cr._irregularity, cl._irregularity,
        )  # fmt: skip
        p = np.array(creep_parameters, dtype=float)
        p[_TOL] = tolerance
        p[_MAX_IT] = max_iterations
        self.parameters = p
        n_aug = system.n_aug
        self.x = np.zeros(n_aug)
        self.contact_values = np.zeros((2, len(CONTACT_FIELDS)))
        self.iterations = [0, 0]  # [solves, fixed-point iterations]
        self._dydt = np.zeros(2 * system.n_qs)

    @property
    def tolerance(self) -> float:
        """Relative change of the normal forces at which the fixed point stops (-)."""
        return float(self.parameters[_TOL])

    @tolerance.setter
    def tolerance(self, value: float):
        value = float(value)
        if not (math.isfinite(value) and value > 0.0):
            raise ParameterError("evaluator.tolerance", value, "must be a number > 0")
        self.parameters[_TOL] = value

    def _torque(self, t, q, qd) -> float:
        """Axle torque plus brake torque (N m) about the axle at ``(t, q, qd)``."""
        value = 0.0
        if self.torque is not None:
            value = float(self.torque(t))
            if not math.isfinite(value):
                raise ParameterError(f"axle_torque.torque({t})", value, "must be finite")
        if self.brake is not None:
            value += brake_torque_kernel(
                np.ascontiguousarray(q, dtype=float), np.ascontiguousarray(qd, dtype=float),
                self.layout[_WS], self.layout[_REACTION], self.tables[11],
                self.brake.limit_at(t), self.brake.regularisation_speed,
            )  # fmt: skip
        return value

    def _state_torque(self, t, y) -> float:
        n_q, n_qs = self.system.n_q, self.system.n_qs
        return self._torque(t, y[0:n_q], y[n_qs : n_qs + n_q])

    def _raise(self, status, t, s):
        if status == NOT_CONVERGED:
            raise ConstraintError(
                f"fixed-point iteration on the creep forces' normal forces did not converge in "
                f"{int(self.parameters[_MAX_IT])} iterations at t = {t:.6g} s"
            )
        if status == SINGULAR:
            raise ConstraintError(f"non-finite accelerations at t = {t:.6g} s")
        if status >= NON_CONVEX:
            contact = self.contacts[status - NON_CONVEX]
            raise ContactError(
                f"{contact.name}: non-convex contact at t = {t:.6g} s (Hertz needs both "
                "curvature sums positive)"
            )
        for k, code in enumerate((status % 10, status // 10)):
            if code != OK:
                ss = self.system.surface_slice(self.contacts[k])
                self.contacts[k].contact._raise_outside(code, np.asarray(s)[ss])
        raise ContactError(f"contact kernel status {status} at t = {t:.6g} s")

    def assemble(self, t, q, s, qd, sd):
        """Fill the system's augmented matrix and right side (no creep forces)."""
        system = self.system
        status = assemble_wheelset_in_bogie(
            float(t), np.ascontiguousarray(q, dtype=float), np.ascontiguousarray(s, dtype=float),
            np.ascontiguousarray(qd, dtype=float), np.ascontiguousarray(sd, dtype=float),
            self._torque(t, q, qd), self.tables, self.layout, self.geometry, system._aug,
            system._rhs, system._residual, system._time_derivative,
        )  # fmt: skip
        if status != OK:
            self._raise(status, t, s)
        return system._aug, system._rhs

    def _solve_state(self, t, y):
        system = self.system
        status, iterations = solve_wheelset_in_bogie(
            float(t), y, self._state_torque(t, y), self.tables, self.layout, self.geometry,
            self.condensation, self.parameters, system._aug, system._rhs, system._residual,
            system._time_derivative, self.x, self.contact_values,
        )  # fmt: skip
        if status != OK:
            self._raise(status, t, y[system.n_q : system.n_qs])
        self.iterations[0] += 1
        self.iterations[1] += iterations

    def solve(self, t, q, s, qd, sd):
        """``(q_dd, s_dd, lambda)`` (copies), as :meth:`MultibodySystem.solve`."""
        system = self.system
        y = np.concatenate((q, s, qd, sd)).astype(float)
        self._solve_state(t, y)
        x = self.x.copy()
        return x[: system.n_q], x[system.n_q : system.n_qs], x[system.n_qs :]

    def rhs(self, t, y) -> np.ndarray:
        """``dy/dt`` (a new array), as :meth:`MultibodySystem.rhs`."""
        system = self.system
        y = np.ascontiguousarray(y, dtype=float)
        status, iterations = rhs_wheelset_in_bogie(
            float(t), y, self._state_torque(t, y), self.tables, self.layout, self.geometry,
            self.condensation, self.parameters, system._aug, system._rhs, system._residual,
            system._time_derivative, self.x, self.contact_values, self._dydt,
        )  # fmt: skip
        if status != OK:
            self._raise(status, t, y[system.n_q : system.n_qs])
        self.iterations[0] += 1
        self.iterations[1] += iterations
        return self._dydt.copy()

    def stabilise(self, t, y, tolerance, max_iterations=20):
        """``(y_projected, max|C|, max|C_dot|, projected)`` (see
        :func:`stabilise_wheelset_in_bogie`); ``y`` is returned unchanged (a copy)
        when both violations are within ``tolerance``."""
        system = self.system
        y = np.ascontiguousarray(y, dtype=float)
        out = np.empty_like(y)
        status, position, velocity, _ = stabilise_wheelset_in_bogie(
            float(t), y, self._state_torque(t, y), self.tables, self.layout, self.geometry,
            system._aug,
            system._rhs, system._residual, system._time_derivative, float(tolerance),
            int(max_iterations), out,
        )  # fmt: skip
        if status == NOT_CONVERGED:
            raise ConstraintError(
                f"position projection did not converge at t = {t:.6g} s after "
                f"{max_iterations} Newton iterations (tolerance {tolerance:.3g})"
            )
        if status == SINGULAR:
            raise ConstraintError(
                f"projection: singular J J^T or non-finite state at t = {t:.6g} s"
            )
        if status != OK:
            self._raise(status, t, y[system.n_q : system.n_qs])
        projected = position > tolerance or velocity > tolerance
        return out, position, velocity, projected

    def contact_outputs(self, t, y) -> dict[str, np.ndarray]:
        """``{field: (right, left)}`` of :data:`CONTACT_FIELDS` at a state (SI units)."""
        self._solve_state(t, np.ascontiguousarray(y, dtype=float))
        return {name: self.contact_values[:, j].copy() for j, name in enumerate(CONTACT_FIELDS)}
