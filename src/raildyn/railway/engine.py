"""The compiled engine: one evaluator for every system built from the library's elements.

A :class:`raildyn.multibody.system.MultibodySystem` describes its model by objects
(bodies, constraints, force elements, state forces). The engine packs every element
type into arrays once (:class:`CompiledSystem`) and evaluates the equations of motion
in one numba call per right-hand side, for any number of bodies and wheel/rail contacts:

1. the built-in elements (Euler-parameter norms, ground fixings, rotation locks,
   spherical joints, prescribed velocities, gravity, linear spring-dampers) by
   :func:`raildyn.multibody.assembly.assemble_builtin`;
2. each wheel/rail contact's five equations (``C, C_q, C_s, Q_d``) by
   :func:`raildyn.railway.wheel_rail.contact_constraint_kernel`, scattered into the
   augmented matrix ``[[M, 0, C_q^T], [0, 0, C_s^T], [C_q, C_s, 0]]`` (Shabana, Zaazaa
   & Sugiyama, *Railroad Vehicle Dynamics*, 2008, sec. 5.4);
3. the time-dependent loads (axle torques, friction brakes, point forces): their
   values at ``t`` come from the user's Python functions, their generalised forces
   from :func:`loads_into` (``Q_theta = 2 G^T M``, Shabana, *Computational Dynamics*,
   eq. 7.97);
4. the creep forces of every contact with their normal force at a fixed point.

The creep forces' dependence on the normal forces (multipliers of the contact
constraints) is resolved without repeated linear solves. For a fixed state the creep
forces' generalised force is linear in the ``3 n`` numbers ``f = [Fx, Fy, Mz]`` of the
``n`` contacts, ``Q_c = B f``; the augmented matrix does not depend on them, so one
solve with ``1 + 3 n`` right sides ``[b, B]`` gives ``x(f) = x_0 + X f`` exactly, the
normal forces ``N = N_0 + S f`` are affine in ``f``, and the fixed point
``N = N_0 + S f(N)`` (Hertz, then the creep model) runs on ``n`` numbers. The solve uses
the system's structure (:func:`block_structure`): each body's block (its coordinates
and the constraints on it alone) is eliminated first, leaving a dense system on the
surface parameters and the contact and joint multipliers only
(:func:`raildyn.multibody.linear_solve.block_solve`).

An element type without a kernel cannot be compiled: :func:`compile_system` names it
and the system keeps the Python object path with a :class:`SlowPathWarning`, never a
silent slow-down. The Python path of :class:`MultibodySystem` stays the reference
implementation; ``tests/unit/railway/test_engine.py`` holds both equal.
"""

from __future__ import annotations

import math
import warnings

import numba
import numpy as np

from raildyn.contact.creep.compiled import (
    MINIMUM_SPEED,
    N_PARAMETERS,
    creep_forces_kernel,
    creep_parameters,
)
from raildyn.contact.creepage import creepage_kernel
from raildyn.contact.normal import hertz_coefficients_kernel
from raildyn.errors import ConstraintError, ContactError, ParameterError
from raildyn.multibody import constraint_kernels as ck
from raildyn.multibody import kernels as mbk
from raildyn.multibody.assembly import assemble_builtin
from raildyn.multibody.constraints import PointOnSurface
from raildyn.multibody.forces import (
    AxisTorque,
    FrictionBrake,
    PointForce,
    piecewise_linear_points,
)
from raildyn.multibody.linear_solve import block_solve, gauss_solve
from raildyn.multibody.maxwell import MaxwellDamper
from raildyn.multibody.maxwell_kernels import internal_forces_into, internal_rates_into
from raildyn.multibody.surfaces import surface_kernel
from raildyn.railway.contact_forces import WheelRailCreepForces
from raildyn.railway.flange_contact import (
    ELASTIC_FIELDS,
    N_ELASTIC,
    N_ELASTIC_INDEX,
    N_ELASTIC_NUMBERS,
    X_CREEP,
    X_IRR,
    X_OUT,
    X_POINTS,
    X_RAIL,
    X_SAMPLES,
    X_U_CONSTRAINED,
    X_WHEEL,
    ElasticWheelRailContact,
    elastic_forces_into,
)
from raildyn.railway.wheel_rail import (
    OK,
    WheelRailConstraint,
    contact_constraint_kernel,
)

NON_CONVEX = 100
"""Status: a contact's Hertz curvature sum ``A`` or ``B`` is not positive."""
SINGULAR = 200
"""Status: the augmented matrix is singular or the accelerations are not finite."""
NOT_CONVERGED = 300
"""Status: the fixed point on the normal forces did not converge."""

CONTACT_FIELDS = ("normal_force", "a", "b", "xi_x", "xi_y", "spin", "v_ref", "fx", "fy", "mz")
"""Columns of the per-contact output rows (SI units; forces on the wheel)."""

NO_CREEP = -1
"""Creep row index of a contact without creep forces."""

# Columns of the contact index table: bodies (rail < 0: ground), first surface parameter,
# first constraint row, creep row, then [start, stop) of the wheel's breaks and
# coefficient columns, the rail's, and the rail's irregularity rows in the packed arrays.
C_WHEEL, C_RAIL, C_SURFACE, C_ROW, C_CREEP = range(5)
C_WB, C_WC, C_RB, C_RC, C_IRR = 5, 7, 9, 11, 13
N_CONTACT_INDEX = 15
# Columns of the contact number table: r0, tape-circle offset, sigma, ground rail q (7),
# the constraint's fixed normal offset (WheelRailConstraint.normal_offset).
N_R0, N_OFFSET, N_SIGMA, N_GROUND = 0, 1, 2, 3
N_NORMAL_OFFSET = N_GROUND + 7
# Load types and columns.
AXIS_TORQUE, BRAKE, POINT_FORCE = 0, 1, 2
L_KIND, L_BODY, L_REACTION = 0, 1, 2
N_KINEMATICS = 29
"""Length of a contact's kinematics row (see
:func:`raildyn.railway.wheel_rail.contact_kinematics_kernel`)."""
_NO_ROWS = np.empty((0, N_KINEMATICS))
"""No kinematics rows: :func:`assemble_system` for the constraints only."""


class SlowPathWarning(UserWarning):
    """A system runs through the Python object path because an element has no kernel."""


# --------------------------------------------------------------------------- kernels
@numba.njit(cache=True, inline="always")
def _body(q, b, ground):
    """The 7 coordinates of body ``b`` (``b < 0``: the ground placement ``ground``)."""
    if b < 0:
        return ground
    return q[7 * b : 7 * b + 7]


@numba.njit(cache=True)
def loads_into(q, qd, index, parameters, values, rhs):
    """Generalised forces of the time-dependent loads into ``rhs``.

    Row ``k``: ``index[k] = [kind, body, reaction]`` (reaction ``< 0``: ground),
    ``parameters[k]`` the body-fixed axis (3) and ``omega_0`` (rad/s) of a brake or the
    body point (3) of a point force, ``values[k]`` the values at ``t``: the torque
    ``T`` (N m) of an axle torque, the limit ``T_max`` (N m) of a friction brake
    (torque ``-T_max tanh(omega_rel / omega_0)``,
    :class:`raildyn.multibody.forces.FrictionBrake`), or the force (3, N) and moment
    (3, N m) of a point force.
    """
    for k in range(index.shape[0]):
        kind, i, j = index[k, L_KIND], index[k, L_BODY], index[k, L_REACTION]
        p = parameters[k]
        v = values[k]
        oi = 7 * i
        theta = q[oi + 3 : oi + 7]
        if kind == POINT_FORCE:
            rhs[oi : oi + 7] += mbk.point_force_generalized(theta, p[0:3].copy(), v[0:3].copy())
            rhs[oi + 3 : oi + 7] += mbk.moment_generalized(theta, v[3:6].copy())
            continue
        direction = mbk.rotate(theta, p[0:3].copy())
        torque = v[0]
        if kind == BRAKE:
            if torque == 0.0:
                continue
            omega = 2.0 * mbk.mv(mbk.g_mat(theta), qd[oi + 3 : oi + 7])
            if j >= 0:
                oj = 7 * j
                omega -= 2.0 * mbk.mv(mbk.g_mat(q[oj + 3 : oj + 7]), qd[oj + 3 : oj + 7])
            torque = -torque * math.tanh(mbk.dot(omega, direction) / p[3])
        moment = torque * direction
        rhs[oi + 3 : oi + 7] += mbk.moment_generalized(theta, moment)
        if j >= 0:
            oj = 7 * j
            rhs[oj + 3 : oj + 7] += mbk.moment_generalized(q[oj + 3 : oj + 7], -moment)


@numba.njit(cache=True)
def tabulated_loads_into(t, times, table, values, left):
    """The load values at ``t`` from their piecewise-linear table into ``values``.

    ``times`` (m,) the nodes (non-decreasing; two equal times a step), ``table`` (m, n, 6)
    the rows of :func:`loads_into` at them (see :meth:`CompiledSystem.load_table`);
    linear between nodes, the first and last rows held outside. At a step the later
    row holds from its time (right-continuous), or the earlier one with ``left`` (the
    limit from the left, for a step that ends at the step). No nodes: nothing.
    """
    m = times.size
    if m == 0:
        return
    i = -1  # the last node at or before t (before t: left)
    for k in range(m):
        if times[k] < t or (times[k] == t and not left):
            i = k
        else:
            break
    if i < 0:
        values[:, :] = table[0]
        return
    if i == m - 1:
        values[:, :] = table[m - 1]
        return
    t0, t1 = times[i], times[i + 1]
    w = (t - t0) / (t1 - t0)
    for a in range(values.shape[0]):
        for b in range(values.shape[1]):
            values[a, b] = table[i, a, b] + (table[i + 1, a, b] - table[i, a, b]) * w


@numba.njit(cache=True)
def points_on_surfaces_into(t, q, s, qd, sd, index, parameters, n_qs, aug, rhs, residual,
                            time_derivative):  # fmt: skip
    """Rows of the points on analytic surfaces.

    :class:`raildyn.multibody.constraints.PointOnSurface` with a surface of
    :mod:`raildyn.multibody.surfaces`.

    ``index[k] = [body i, body j (< 0: ground), first surface parameter, first row,
    n_s, surface code]``, ``parameters[k] = [surface parameters (12), point u_i (3)]``.
    """
    n_q = n_qs - s.size
    zero7 = np.zeros(7)
    for k in range(index.shape[0]):
        i, j, s0, r0, ns, code = index[k]
        ground = j < 0
        x, x_s, x_ss = surface_kernel(code, parameters[k, 0:12].copy(), s[s0 : s0 + ns].copy())
        qj = zero7 if ground else q[7 * j : 7 * j + 7].copy()
        qdj = zero7 if ground else qd[7 * j : 7 * j + 7].copy()
        c, cq, cs, ct, qdd = ck.point_on_surface_blocks(
            q[7 * i : 7 * i + 7].copy(), qd[7 * i : 7 * i + 7].copy(),
            parameters[k, 12:15].copy(), qj, qdj, x, x_s, x_ss, sd[s0 : s0 + ns].copy(), ground,
        )  # fmt: skip
        for a in range(3):
            eq = r0 + a
            g = n_qs + eq
            residual[eq] = c[a]
            time_derivative[eq] = ct[a]
            rhs[g] = qdd[a]
            for col in range(7):
                aug[g, 7 * i + col] = cq[a, col]
                aug[7 * i + col, g] = cq[a, col]
                if not ground:
                    aug[g, 7 * j + col] = cq[a, 7 + col]
                    aug[7 * j + col, g] = cq[a, 7 + col]
            for col in range(ns):
                sc = n_q + s0 + col
                aug[g, sc] = cs[a, col]
                aug[sc, g] = cs[a, col]


@numba.njit(cache=True)
def assemble_system(t, q, s, qd, sd, builtin, contacts, loads, load_values, sizes, aug, rhs,
                    residual, time_derivative, kin):  # fmt: skip
    """Fill ``aug``, ``rhs`` (without creep forces), ``C`` and ``C_t``; return a status.

    ``builtin`` are the system's built-in element tables, ``contacts`` the contact
    tables of :class:`CompiledSystem`, ``loads`` the load tables with ``load_values``
    at ``t``, ``sizes = [n_q, n_s, n_c]``. ``kin`` (n, 29) receives every contact's
    kinematics row (:func:`raildyn.railway.wheel_rail.contact_kinematics_kernel`), from
    the same evaluation of the contact as its constraint; ``kin`` with no rows skips
    them (the projection needs only the constraints). Status ``OK``, or the contact
    kernel's status plus ``10 * (k + 1)`` for contact ``k`` (the profile left).
    """
    masses, inertias, con_codes, con_bi, con_bj, con_params, con_rows = builtin[0:7]
    frc_codes, frc_bi, frc_bj, frc_params, surface_index, surface_params = builtin[7:13]
    index, numbers, breaks, coefficients, irregularities = contacts
    n_q, n_s = sizes[0], sizes[1]
    n_qs = n_q + n_s
    assemble_builtin(
        q, qd, t, masses, inertias, con_codes, con_bi, con_bj, con_params, con_rows,
        frc_codes, frc_bi, frc_bj, frc_params, n_qs, aug, rhs, residual, time_derivative,
    )  # fmt: skip
    rhs[n_q:n_qs] = 0.0
    zero7 = np.zeros(7)
    c = np.empty(5)
    cq_w = np.empty((5, 7))
    cq_r = np.empty((5, 7))
    cs = np.empty((5, 4))
    qdd = np.empty(5)
    no_kinematics = np.empty(0)
    for k in range(index.shape[0]):
        row = index[k]
        w, r, s0, r0 = row[C_WHEEL], row[C_RAIL], row[C_SURFACE], row[C_ROW]
        ground = numbers[k, N_GROUND : N_GROUND + 7].copy()
        kinematics = kin[k] if kin.shape[0] > 0 else no_kinematics
        status = contact_constraint_kernel(
            q[7 * w : 7 * w + 7], _body(q, r, ground), s[s0 : s0 + 4],
            qd[7 * w : 7 * w + 7], _body(qd, r, zero7), sd[s0 : s0 + 4],
            breaks[row[C_WB] : row[C_WB + 1]], coefficients[:, row[C_WC] : row[C_WC + 1]],
            numbers[k, N_R0], numbers[k, N_OFFSET], numbers[k, N_SIGMA],
            numbers[k, N_NORMAL_OFFSET],
            breaks[row[C_RB] : row[C_RB + 1]], coefficients[:, row[C_RC] : row[C_RC + 1]],
            irregularities[row[C_IRR] : row[C_IRR + 1]], c, cq_w, cq_r, cs, qdd, kinematics,
        )  # fmt: skip
        if status != OK:
            return status + 10 * (k + 1)
        for a in range(5):
            eq = r0 + a
            g = n_qs + eq
            residual[eq] = c[a]
            time_derivative[eq] = 0.0
            rhs[g] = qdd[a]
            for col in range(7):
                aug[g, 7 * w + col] = cq_w[a, col]
                aug[7 * w + col, g] = cq_w[a, col]
                if r >= 0:
                    aug[g, 7 * r + col] = cq_r[a, col]
                    aug[7 * r + col, g] = cq_r[a, col]
            for col in range(4):
                sc = n_q + s0 + col
                aug[g, sc] = cs[a, col]
                aug[sc, g] = cs[a, col]
    points_on_surfaces_into(t, q, s, qd, sd, surface_index, surface_params, n_qs, aug, rhs,
                            residual, time_derivative)  # fmt: skip
    loads_into(q, qd, loads[0], loads[1], load_values, rhs)
    return OK


@numba.njit(cache=True)
def _unit_force_columns(q, k, row, kin, wheel, rail, right_sides):
    """Generalised forces of unit ``Fx t1``, ``Fy t2`` and ``Mz n`` of contact ``k``.

    Columns ``1 + 3 k + (0, 1, 2)`` of ``right_sides``: the force on the wheel at its
    material point and the opposite on the rail (Shabana eqs. 7.144 and 7.97).
    """
    theta_w = q[7 * wheel + 3 : 7 * wheel + 7]
    for j in range(2):
        direction = kin[0:3] if j == 0 else kin[3:6]
        col = 1 + 3 * k + j
        right_sides[7 * wheel : 7 * wheel + 7, col] += mbk.point_force_generalized(
            theta_w, kin[9:12], direction
        )
        if rail >= 0:
            theta_r = q[7 * rail + 3 : 7 * rail + 7]
            right_sides[7 * rail : 7 * rail + 7, col] += mbk.point_force_generalized(
                theta_r, kin[12:15], -direction
            )
    col = 3 + 3 * k
    right_sides[7 * wheel + 3 : 7 * wheel + 7, col] += mbk.moment_generalized(theta_w, kin[6:9])
    if rail >= 0:
        theta_r = q[7 * rail + 3 : 7 * rail + 7]
        right_sides[7 * rail + 3 : 7 * rail + 7, col] += mbk.moment_generalized(theta_r, -kin[6:9])


@numba.njit(cache=True)
def contact_creepages(sd, contacts, creep, kin, creepages, hertz):
    """Creepages and Hertz coefficients of every contact from its kinematics row; a status.

    ``kin`` (n, 29) the rows :func:`assemble_system` filled (as
    :func:`raildyn.railway.wheel_rail.contact_kinematics_kernel`), ``sd`` the surface
    parameters' rates; writes ``creepages`` (n, 4) ``[xi_x, xi_y, spin, v_ref]`` and
    ``hertz`` (n, 2) ``[m, n]``. Status ``NON_CONVEX + k`` if contact ``k``'s curvature
    sums are not both positive.
    """
    index = contacts[0]
    for k in range(index.shape[0]):
        row = index[k]
        s0 = row[C_SURFACE]
        kk = kin[k]
        # The contact point slides along the rail at x_dot: only its t1 part enters V_ref.
        contact_velocity = sd[s0 + 2] * kk[0:3]
        minimum_speed = 0.0 if row[C_CREEP] < 0 else creep[row[C_CREEP], MINIMUM_SPEED]
        xi_x, xi_y, spin, v_ref = creepage_kernel(
            kk[0:3], kk[3:6], kk[6:9], kk[15:18], kk[21:24], kk[18:21], kk[24:27],
            contact_velocity, max(minimum_speed, 1e-300),
        )  # fmt: skip
        creepages[k, 0], creepages[k, 1], creepages[k, 2], creepages[k, 3] = xi_x, xi_y, spin, v_ref
        if row[C_CREEP] >= 0:
            if not (kk[27] > 0.0 and kk[28] > 0.0):
                return NON_CONVEX + k
            m, n, _, _ = hertz_coefficients_kernel(kk[27], kk[28])
            hertz[k, 0], hertz[k, 1] = m, n
    return OK


@numba.njit(cache=True)
def _creep_forces(normal, kin, creepages, hertz, index, creep, forces, axes):
    """``forces`` (3 n) of the contacts at the normal forces ``normal``; ``axes`` (n, 2)."""
    for k in range(normal.size):
        cr = index[k, C_CREEP]
        if cr < 0:
            forces[3 * k], forces[3 * k + 1], forces[3 * k + 2] = 0.0, 0.0, 0.0
            axes[k, 0], axes[k, 1] = 0.0, 0.0
            continue
        a, b, fx, fy, mz = creep_forces_kernel(
            normal[k], kin[k, 27], kin[k, 28], hertz[k, 0], hertz[k, 1], creepages[k, 0],
            creepages[k, 1], creepages[k, 2], creepages[k, 3], creep[cr],
        )  # fmt: skip
        forces[3 * k], forces[3 * k + 1], forces[3 * k + 2] = fx, fy, mz
        axes[k, 0], axes[k, 1] = a, b


@numba.njit(cache=True)
def solve_system(t, y, builtin, contacts, creep, elastic, loads, load_values, structure, sizes,
                 control, aug, rhs, residual, time_derivative, out_x, out_contacts):  # fmt: skip
    """Accelerations and multipliers with every contact's creep forces at their fixed point.

    Writes ``out_x = [q_dd, s_dd, lambda]`` (n_aug,) and ``out_contacts`` (n, 10)
    (:data:`CONTACT_FIELDS`); ``control = [tolerance, max_iterations]`` of the fixed
    point on the normal forces. ``elastic`` are the tables of the elastic contact
    points and their output rows (:func:`raildyn.railway.flange_contact.elastic_forces_into`);
    their forces are state functions and join the right side before the solve.
    Returns ``(status, iterations)``.
    """
    n = contacts[0].shape[0]
    kin = np.empty((n, N_KINEMATICS))
    creepages = np.empty((n, 4))
    hertz = np.zeros((n, 2))
    solution = np.empty((sizes[0] + sizes[1] + sizes[2], 1 + 3 * n))
    return _solve_contacts(
        t, y, builtin, contacts, creep, elastic, loads, load_values, structure, sizes, control,
        aug, rhs, residual, time_derivative, out_x, out_contacts, kin, creepages, hertz, solution,
    )  # fmt: skip


@numba.njit(cache=True)
def _solve_contacts(t, y, builtin, contacts, creep, elastic, loads, load_values, structure, sizes,
                    control, aug, rhs, residual, time_derivative, out_x, out_contacts, kin,
                    creepages, hertz, solution):  # fmt: skip
    """:func:`solve_system`, keeping the contacts' kinematics, creepages, Hertz coefficients
    and the solve's ``1 + 3 n`` columns (``kin``, ``creepages``, ``hertz``, ``solution``)
    for :func:`creep_jacobian`."""
    n_q, n_s, n_c = sizes[0], sizes[1], sizes[2]
    n_qs = n_q + n_s
    n_aug = n_qs + n_c
    q = y[0:n_q]
    s = y[n_q:n_qs]
    qd = y[n_qs : n_qs + n_q]
    sd = y[n_qs + n_q : 2 * n_qs]
    status = assemble_system(
        t, q, s, qd, sd, builtin, contacts, loads, load_values, sizes, aug, rhs, residual,
        time_derivative, kin,
    )  # fmt: skip
    if status != OK:
        return status, 0
    elastic_forces_into(q, s, qd, elastic[0:7], creep, rhs, elastic[7])
    # elements with internal states w = y[2 n_qs:] (Maxwell dampers; none: no rows)
    internal_forces_into(q, qd, y[2 * n_qs :], builtin[13], builtin[14], rhs)
    index = contacts[0]
    n = index.shape[0]
    status = contact_creepages(sd, contacts, creep, kin, creepages, hertz)
    if status != OK:
        return status, 0
    right_sides = np.zeros((n_aug, 1 + 3 * n))
    right_sides[:, 0] = rhs
    for k in range(n):
        if index[k, C_CREEP] >= 0:
            _unit_force_columns(q, k, index[k], kin[k], index[k, C_WHEEL], index[k, C_RAIL],
                                right_sides)  # fmt: skip
    solution[:, :] = block_solve(aug, right_sides, *structure)
    # N_k = -lambda_k[0:3] . n_k = base[k] + sens[k] . f
    base = np.zeros(n)
    sens = np.zeros((n, 3 * n))
    for k in range(n):
        for a in range(3):
            r = n_qs + index[k, C_ROW] + a
            nk = kin[k, 6 + a]
            base[k] -= solution[r, 0] * nk
            for j in range(3 * n):
                sens[k, j] -= solution[r, 1 + j] * nk
    forces = np.zeros(3 * n)
    axes = np.zeros((n, 2))
    normal = base.copy()
    iterations, converged = _normal_force_fixed_point(
        base, sens, kin, creepages, hertz, index, creep, control, normal, forces, axes
    )  # fmt: skip
    if not converged:
        return NOT_CONVERGED, iterations
    # The forces of the last evaluation belong to the normal forces before the update;
    # evaluate them again at the converged normal forces so that x and the outputs agree.
    _creep_forces(normal, kin, creepages, hertz, index, creep, forces, axes)
    for r in range(n_aug):
        value = solution[r, 0]
        for j in range(3 * n):
            value += solution[r, 1 + j] * forces[j]
        if not math.isfinite(value):
            return SINGULAR, iterations
        out_x[r] = value
    for k in range(n):
        normal_k = 0.0
        for a in range(3):
            normal_k -= out_x[n_qs + index[k, C_ROW] + a] * kin[k, 6 + a]
        out_contacts[k, 0] = normal_k
        out_contacts[k, 1], out_contacts[k, 2] = axes[k, 0], axes[k, 1]
        for j in range(4):
            out_contacts[k, 3 + j] = creepages[k, j]
        for j in range(3):
            out_contacts[k, 7 + j] = forces[3 * k + j]
    return OK, iterations


@numba.njit(cache=True)
def _normal_force_fixed_point(base, sens, kin, creepages, hertz, index, creep, control, normal,
                              forces, axes):  # fmt: skip
    """Solve ``N = N_0 + S f(N)`` on the ``n`` normal forces; ``(iterations, converged)``.

    ``normal`` holds the start and receives the solution (N), ``forces`` the creep forces
    of the last evaluation. Convergence: the map changes ``N`` by at most ``control[0]``
    of its largest value (the test of the plain fixed point). The first iteration is
    the plain fixed point ``N <- N_0 + S f(N)``; from the second on, a secant-Newton step
    on ``g(N) = N_0 + S f(N) - N``: contact ``k``'s forces depend on its own ``N_k``
    only, so ``df/dN`` is block diagonal and its 3-column of contact ``k`` is the secant
    of the last two evaluations, ``J = S D - I`` (n x n) exactly in that structure
    (a Newton-secant on a separable nonlinearity; Dennis & Schnabel, *Numerical Methods
    for Unconstrained Optimization*, sec. 8.1). A step that is not a clear improvement
    candidate (a vanishing secant, a singular ``J``, a normal force changing sign) falls
    back to the plain fixed point.
    """
    n = normal.size
    previous_normal = np.empty(n)
    previous_forces = np.empty(3 * n)
    residual = np.empty(n)
    jac = np.empty((n, n))
    step = np.empty(n)
    iterations = 0
    while iterations < int(control[1]):
        iterations += 1
        _creep_forces(normal, kin, creepages, hertz, index, creep, forces, axes)
        change = 0.0
        scale = 1e-300
        for k in range(n):
            mapped = base[k]
            for j in range(3 * n):
                mapped += sens[k, j] * forces[j]
            residual[k] = mapped - normal[k]
            change = max(change, abs(residual[k]))
            scale = max(scale, abs(mapped))
        if change <= control[0] * scale:
            for k in range(n):
                normal[k] += residual[k]
            return iterations, True
        newton = iterations > 1 and _secant_step(
            normal, previous_normal, forces, previous_forces, sens, residual, scale, jac, step
        )  # fmt: skip
        previous_normal[:] = normal
        previous_forces[:] = forces
        for k in range(n):
            normal[k] += step[k] if newton else residual[k]
    return iterations, False


@numba.njit(cache=True)
def _secant_step(normal, previous_normal, forces, previous_forces, sens, residual, scale, jac,
                 step):  # fmt: skip
    """The Newton step ``-J^-1 g`` with the secant ``J`` (see the fixed point); ``False``
    (use the plain step) if a secant or ``J`` is degenerate or a force would change sign."""
    n = normal.size
    for k in range(n):
        dn = normal[k] - previous_normal[k]
        if not abs(dn) > 1e-14 * scale:
            return False
        for i in range(n):
            value = 0.0
            for a in range(3):
                value += sens[i, 3 * k + a] * (forces[3 * k + a] - previous_forces[3 * k + a])
            jac[i, k] = value / dn - (1.0 if i == k else 0.0)
    for i in range(n):
        step[i] = -residual[i]
    # J step = -g by the dense kernel of the block solve (a near-singular J: no step)
    if not gauss_solve(jac, step.reshape((n, 1))):
        return False
    for k in range(n):
        if not np.isfinite(step[k]) or abs(step[k]) > 1e12 * scale:
            return False
    for k in range(n):
        if (normal[k] + step[k]) * (normal[k] + residual[k]) <= 0.0:
            return False
    return True


@numba.njit(cache=True)
def rhs_system(t, y, builtin, contacts, creep, elastic, loads, load_values, structure, sizes,
               control, aug, rhs, residual, time_derivative, out_x, out_contacts,
               out_dydt):  # fmt: skip
    """``dy/dt = [q_dot, s_dot, q_dd, s_dd, w_dot]`` into ``out_dydt``; ``(status,
    iterations)``. ``w`` (after ``[q, s, q_dot, s_dot]``) are the internal states of the
    Maxwell elements (:func:`raildyn.multibody.maxwell_kernels.internal_rates_into`)."""
    status, iterations = solve_system(
        t, y, builtin, contacts, creep, elastic, loads, load_values, structure, sizes, control, aug,
        rhs, residual, time_derivative, out_x, out_contacts,
    )  # fmt: skip
    if status != OK:
        return status, iterations
    n_q = sizes[0]
    n_qs = n_q + sizes[1]
    out_dydt[0:n_qs] = y[n_qs : 2 * n_qs]
    out_dydt[n_qs : 2 * n_qs] = out_x[0:n_qs]
    if y.size > 2 * n_qs:
        internal_rates_into(y[0:n_q], y[n_qs : n_qs + n_q], y[2 * n_qs :], builtin[13],
                            builtin[14], out_dydt[2 * n_qs :])  # fmt: skip
    return OK, iterations


@numba.njit(cache=True)
def _creep_slopes(k, normal, kin, creepages, hertz, p):
    """``dF/dxi`` (3, 3) of contact ``k`` at its normal force, by central differences."""
    slopes = np.zeros((3, 3))
    for j in range(3):
        base = creepages[k, j]
        h = 1e-6 * max(abs(base), 1e-4)
        values = np.zeros((2, 3))
        for side in range(2):
            xi = creepages[k, 0:3].copy()
            xi[j] = base + (h if side == 0 else -h)
            _, _, fx, fy, mz = creep_forces_kernel(
                normal, kin[k, 27], kin[k, 28], hertz[k, 0], hertz[k, 1], xi[0], xi[1], xi[2],
                creepages[k, 3], p,
            )  # fmt: skip
            values[side, 0], values[side, 1], values[side, 2] = fx, fy, mz
        for i in range(3):
            slopes[i, j] = (values[0, i] - values[1, i]) / (2.0 * h)
    return slopes


@numba.njit(cache=True)
def _creepage_rates(q, body, kin, sign, reference, out, column):
    """``d(xi_x, xi_y, phi)/d(q_dot of body)`` (3, 7) into ``out[:, column:column+7]``.

    The creepages are ``(v_rail - v_wheel) . (t1, t2)`` and ``(omega_rail - omega_wheel) .
    n`` over ``V_ref`` (held at its value: its change is second order in the creepage),
    linear in each body's velocities; ``sign`` is -1 for the wheel, +1 for the rail.
    """
    q7 = q[7 * body : 7 * body + 7]
    point = kin[9:12] if sign < 0.0 else kin[12:15]
    g = mbk.g_mat(q7[3:7])
    unit = np.zeros(7)
    for j in range(7):
        unit[:] = 0.0
        unit[j] = 1.0
        velocity = mbk.point_velocity(q7, unit, point.copy())
        out[0, column + j] = sign * mbk.dot(velocity, kin[0:3]) / reference
        out[1, column + j] = sign * mbk.dot(velocity, kin[3:6]) / reference
        spin = 0.0
        if j >= 3:
            for a in range(3):
                spin += 2.0 * g[a, j - 3] * kin[6 + a]
        out[2, column + j] = sign * spin / reference


@numba.njit(cache=True)
def creep_jacobian(t, y, builtin, contacts, creep, elastic, loads, load_values, structure,
                   sizes, control, aug, rhs, residual, time_derivative, out_x, out_contacts,
                   out_jacobian):  # fmt: skip
    """The stiff part of ``d(dy/dt)/dy``: positions' rates and the creep forces' velocity terms.

    ``J = [[0, I], [0, X F' Xi]]`` on ``y = [q, s, q_dot, s_dot]``: ``X`` the response of
    the accelerations to unit creep forces (the columns of the creep loop's solve),
    ``F'`` each contact's ``dF/dxi`` at its normal force, ``Xi`` the creepages' rates
    with respect to the bodies' velocities. Rank at most ``3 n`` in the acceleration
    block: the creep modes, which make the problem stiff. Position-dependent forces
    (springs, contact geometry) and the normal forces' dependence are left out: a
    W-method keeps its order with such an approximation. Returns a status.
    """
    n_q, n_s = sizes[0], sizes[1]
    n_qs = n_q + n_s
    q = y[0:n_q]
    index = contacts[0]
    n = index.shape[0]
    kin = np.empty((n, N_KINEMATICS))
    creepages = np.empty((n, 4))
    hertz = np.zeros((n, 2))
    # the creep loop's solve: columns 1 + 3 k + i are the response to unit creep forces
    response = np.empty((n_qs + sizes[2], 1 + 3 * n))
    status, _ = _solve_contacts(
        t, y, builtin, contacts, creep, elastic, loads, load_values, structure, sizes, control,
        aug, rhs, residual, time_derivative, out_x, out_contacts, kin, creepages, hertz,
        response,
    )  # fmt: skip
    if status != OK:
        return status
    out_jacobian[:, :] = 0.0
    for r in range(n_qs):
        out_jacobian[r, n_qs + r] = 1.0
    for k in range(n):
        if index[k, C_CREEP] < 0 or out_contacts[k, 0] <= 0.0:
            continue
        slopes = _creep_slopes(k, out_contacts[k, 0], kin, creepages, hertz,
                               creep[index[k, C_CREEP]])  # fmt: skip
        wheel, rail = index[k, C_WHEEL], index[k, C_RAIL]
        rates = np.zeros((3, 14))
        _creepage_rates(q, wheel, kin[k], -1.0, creepages[k, 3], rates, 0)
        if rail >= 0:
            _creepage_rates(q, rail, kin[k], 1.0, creepages[k, 3], rates, 7)
        gain = np.zeros((3, 14))
        for i in range(3):
            for j in range(14):
                for m in range(3):
                    gain[i, j] += slopes[i, m] * rates[m, j]
        for r in range(n_qs):
            for j in range(14):
                if j >= 7 and rail < 0:
                    break
                column = n_qs + 7 * (wheel if j < 7 else rail) + j % 7
                value = 0.0
                for i in range(3):
                    value += response[r, 1 + 3 * k + i] * gain[i, j]
                out_jacobian[n_qs + r, column] += value
    _brake_slopes(y, loads, load_values, n_q, n_qs, sizes[2], aug, structure, out_jacobian)
    return OK


@numba.njit(cache=True)
def _brake_slopes(y, loads, load_values, n_q, n_qs, n_c, aug, structure, out_jacobian):
    """The friction brakes' velocity terms into the acceleration block of ``J``.

    A brake's generalised force is ``Q = u T(omega)`` with ``u = [2 G_i^T d, -2 G_j^T d]``
    on the Euler parameters of the braked body and of its carrier (``d = A_i a_bar``),
    and ``omega_rel = u . theta_dot``, so ``dQ/d theta_dot = T' u u^T`` with
    ``T' = -T_max / omega_0 sech^2(omega_rel / omega_0)`` (:func:`loads_into`): a rank-one
    term, stiff while the brake holds a locked wheel (``-T_max / (omega_0 I)``, about
    -1530 1/s on the locked reference wheelset). Its accelerations come from one more
    block solve with the augmented matrix, one column per active brake.
    """
    index, parameters = loads
    count = 0
    for k in range(index.shape[0]):
        if index[k, L_KIND] == BRAKE and load_values[k, 0] > 0.0:
            count += 1
    if count == 0:
        return
    q = y[0:n_q]
    qd = y[n_qs : n_qs + n_q]
    units = np.zeros((n_qs + n_c, count))
    gains = np.zeros((count, n_q))
    c = 0
    for k in range(index.shape[0]):
        if index[k, L_KIND] != BRAKE or not load_values[k, 0] > 0.0:
            continue
        i, j = index[k, L_BODY], index[k, L_REACTION]
        oi = 7 * i
        theta = q[oi + 3 : oi + 7]
        direction = mbk.rotate(theta, parameters[k, 0:3].copy())
        u_i = mbk.moment_generalized(theta, direction)
        omega = 0.0
        for a in range(4):
            units[oi + 3 + a, c] = u_i[a]
            gains[c, oi + 3 + a] = u_i[a]
            omega += u_i[a] * qd[oi + 3 + a]
        if j >= 0:
            oj = 7 * j
            u_j = mbk.moment_generalized(q[oj + 3 : oj + 7], direction)
            for a in range(4):
                units[oj + 3 + a, c] -= u_j[a]
                gains[c, oj + 3 + a] -= u_j[a]
                omega -= u_j[a] * qd[oj + 3 + a]
        omega_0 = parameters[k, 3]
        sech = 1.0 / math.cosh(omega / omega_0)
        slope = -load_values[k, 0] / omega_0 * sech * sech
        for a in range(n_q):
            gains[c, a] *= slope
        c += 1
    response = block_solve(aug, units, *structure)
    for r in range(n_qs):
        for b in range(count):
            value = response[r, b]
            if value == 0.0:
                continue
            for a in range(n_q):
                if gains[b, a] != 0.0:
                    out_jacobian[n_qs + r, n_qs + a] += value * gains[b, a]


@numba.njit(cache=True)
def _velocity_violation(aug, time_derivative, v, n_qs, n_c, rates):
    worst = 0.0
    for r in range(n_c):
        rate = time_derivative[r]
        for c in range(n_qs):
            rate += aug[n_qs + r, c] * v[c]
        rates[r] = rate
        worst = max(worst, abs(rate))
    return worst


@numba.njit(cache=True)
def _min_norm_step(aug, n_qs, n_c, residual, structure, out):
    """``out = J^T (J J^T)^-1 residual`` with ``J = aug[n_qs:, :n_qs]``; ``False`` if singular.

    The minimum-norm step is the ``dz`` of ``[[I, J^T], [J, 0]] [dz, -mu] = [0, residual]``
    (``dz = J^T mu``, ``J dz = residual``): the augmented matrix with the identity in
    place of the mass matrix, which has its block structure, so
    :func:`~raildyn.multibody.linear_solve.block_solve` takes it (the coach: 61 rows
    of ``J J^T`` formed and eliminated densely before, four 18-unknown interface groups
    now). ``aug``'s top-left block is restored afterwards.
    """
    n_aug = n_qs + n_c
    saved = aug[0:n_qs, 0:n_qs].copy()
    for i in range(n_qs):
        for j in range(n_qs):
            aug[i, j] = 0.0
        aug[i, i] = 1.0
    right = np.zeros((n_aug, 1))
    for r in range(n_c):
        right[n_qs + r, 0] = residual[r]
    solution = block_solve(aug, right, *structure)
    aug[0:n_qs, 0:n_qs] = saved
    for c in range(n_qs):
        value = solution[c, 0]
        if not math.isfinite(value):
            return False
        out[c] = value
    return True


@numba.njit(cache=True)
def stabilise_system(t, y, builtin, contacts, loads, load_values, structure, sizes, aug, rhs,
                     residual, time_derivative, tolerance, max_iterations, out_y):  # fmt: skip
    """Violation of ``C = 0`` and ``C_dot = 0`` at ``y`` and, above ``tolerance``, projection.

    The coordinate projection of :mod:`raildyn.integrate.projection` in compiled code:
    Gauss-Newton with the minimum-norm step ``dz = -J^T (J J^T)^-1 C`` on ``z = [q, s]``
    until ``max|C| <= tolerance``, then the minimum-norm velocity correction to
    ``J z_dot + C_t = 0`` (Hairer & Wanner, *Solving ODEs II*, sec. VII.2), each step
    solved with the block structure of the augmented system (``_min_norm_step``).
    Returns ``(status, max|C|, max|C_dot|, newton_iterations)`` of the state *before*
    the projection; ``out_y`` is the (projected) state.
    """
    n_q, n_s, n_c = sizes[0], sizes[1], sizes[2]
    n_qs = n_q + n_s
    out_y[:] = y  # internal states (after [z, v]) are kept as they are
    z = out_y[0:n_qs]
    v = out_y[n_qs : 2 * n_qs]
    correction = np.empty(n_qs)
    rates = np.empty(n_c)
    position, velocity = 0.0, 0.0
    iterations = 0
    for iterations in range(max_iterations + 1):
        status = assemble_system(
            t, z[0:n_q], z[n_q:n_qs], v[0:n_q], v[n_q:], builtin, contacts, loads, load_values,
            sizes, aug, rhs, residual, time_derivative, np.empty((0, N_KINEMATICS)),
        )  # fmt: skip
        if status != OK:
            return status, position, velocity, iterations
        norm = 0.0
        for r in range(n_c):
            norm = max(norm, abs(residual[r]))
        if iterations == 0:
            position = norm
            velocity = _velocity_violation(aug, time_derivative, v, n_qs, n_c, rates)
            if position <= tolerance and velocity <= tolerance:
                return OK, position, velocity, 0
        if not math.isfinite(norm):
            return SINGULAR, position, velocity, iterations
        if norm <= tolerance:
            break
        if iterations == max_iterations:
            return NOT_CONVERGED, position, velocity, iterations
        if not _min_norm_step(aug, n_qs, n_c, residual, structure, correction):
            return SINGULAR, position, velocity, iterations
        for c in range(n_qs):
            z[c] -= correction[c]
    # velocities, with J and C_t at the projected positions (the last assembly)
    _velocity_violation(aug, time_derivative, v, n_qs, n_c, rates)
    if not _min_norm_step(aug, n_qs, n_c, rates, structure, correction):
        return SINGULAR, position, velocity, iterations
    for c in range(n_qs):
        v[c] -= correction[c]
    return OK, position, velocity, iterations


# --------------------------------------------------------------------------- packing
def _pack_profiles(contacts):
    """Packed breaks, coefficient columns and irregularity rows of all contacts.

    Returns ``(breaks, coefficients (6, m), irregularities (k, 4), spans)`` with
    ``spans[k]`` the ``[start, stop)`` pairs of contact ``k``'s wheel breaks, wheel
    coefficients, rail breaks, rail coefficients and irregularity rows.
    """
    breaks, coefficients, irregularities, spans = [np.zeros(0)], [np.zeros((6, 0))], [], []
    nb = nc = ni = 0
    for constraint in contacts:
        contact = constraint.contact
        span = []
        for b, c in (
            (contact._wheel_breaks, contact._wheel_coefficients),
            (contact._rail_breaks, contact._rail_coefficients),
        ):
            breaks.append(b)
            coefficients.append(c)
            span += [nb, nb + b.size, nc, nc + c.shape[1]]
            nb += b.size
            nc += c.shape[1]
        irregularity = contact._irregularity.reshape(-1, 4)
        irregularities.append(irregularity)
        span += [ni, ni + irregularity.shape[0]]
        ni += irregularity.shape[0]
        spans.append(span)
    return (
        np.ascontiguousarray(np.concatenate(breaks)),
        np.ascontiguousarray(np.concatenate(coefficients, axis=1)),
        np.ascontiguousarray(np.concatenate([np.zeros((0, 4)), *irregularities]).reshape(-1, 4)),
        spans,
    )


def block_structure(system):
    """Index tables of :func:`raildyn.multibody.linear_solve.block_solve` for ``system``.

    Body ``b``'s block: its 7 coordinates and the rows of the constraints on it alone
    that have no surface parameters (its Euler-parameter norm, a ground fixing, a
    rotation lock against ground, a prescribed speed). The interface: every surface
    parameter and the rows of the other constraints (wheel/rail contacts, joints between
    bodies). A block couples with the rows of the interface constraints that involve its
    body. The interface falls apart into independent groups (:func:`interface_groups`):
    the Schur complement is block diagonal in them and each is solved alone. Returns
    ``(block_ptr, block_idx, coupled_ptr, coupled_idx, interface, group_ptr, group_idx)``.
    """
    n_q, n_qs = system.n_q, system.n_qs
    own = {k: [] for k in range(len(system.bodies))}
    interface = list(range(n_q, n_qs))
    coupled = {k: [] for k in range(len(system.bodies))}
    # positions in the interface of each interface constraint's rows and surface parameters
    members = []
    for c in system.constraints:
        rows = range(n_qs + system.constraint_rows(c).start, n_qs + system.constraint_rows(c).stop)
        bodies = [system.body_index(b) for b in c.bodies]
        if len(bodies) == 1 and c.n_surface_parameters == 0:
            own[bodies[0]].extend(rows)
            continue
        surface = system.surface_slice(c) if c.n_surface_parameters else range(0)
        mine = list(range(surface.start, surface.stop)) if c.n_surface_parameters else []
        for row in rows:
            for k in bodies:
                coupled[k].append(len(interface))
            mine.append(len(interface))
            interface.append(row)
        members.append(mine)
    block_idx, block_ptr, coupled_idx, coupled_ptr = [], [0], [], [0]
    for k in range(len(system.bodies)):
        block_idx += [*range(7 * k, 7 * k + 7), *own[k]]
        block_ptr.append(len(block_idx))
        coupled_idx += coupled[k]
        coupled_ptr.append(len(coupled_idx))
    # a body held by seven rows of its own adds nothing to the Schur complement
    linking = [coupled[k] for k in range(len(system.bodies)) if len(own[k]) != 7]
    groups = interface_groups(len(interface), members + linking)
    group_idx = [i for g in groups for i in g]
    group_ptr = np.cumsum([0] + [len(g) for g in groups])
    return tuple(
        np.array(v, dtype=np.int64)
        for v in (block_ptr, block_idx, coupled_ptr, coupled_idx, interface, group_ptr,
                  group_idx)
    )  # fmt: skip


def interface_groups(size: int, links) -> list[list[int]]:
    """The connected groups of ``range(size)`` when every list in ``links`` is connected.

    The Schur complement on the interface couples two unknowns only if they belong to one
    constraint (its rows and surface parameters: ``C_s`` and the contact's own terms) or
    to constraints on one eliminated body (``A_ib A_bb^-1 A_bi``); the groups of this
    graph (union-find; Tarjan 1975) are the diagonal blocks of the complement, e.g. one
    per wheelset of a vehicle whose rails are fixed to ground. Sorted by first member.
    """
    parent = list(range(size))

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for link in links:
        for i in link[1:]:
            a, b = root(link[0]), root(i)
            if a != b:
                parent[max(a, b)] = min(a, b)
    groups: dict[int, list[int]] = {}
    for i in range(size):
        groups.setdefault(root(i), []).append(i)
    return [groups[k] for k in sorted(groups)]


def unsupported_elements(system) -> list[str]:
    """Names and types of the system's elements that have no compiled kernel."""
    system._ready()
    names = [
        f"constraint {c.name!r} ({type(c).__name__})"
        for c in system._python_constraints
        if not (isinstance(c, WheelRailConstraint) or _compiled_surface(c))
    ]
    names += [
        f"force {f.name!r} ({type(f).__name__})"
        for f in system._python_forces
        if not isinstance(f, AxisTorque | FrictionBrake | PointForce)
    ]
    names += [
        f"force {f.name!r} ({type(f).__name__}: internal states without a compiled kernel)"
        for f, _, _ in system._internal_elements
        if not isinstance(f, MaxwellDamper)
    ]
    for function, _ in system.state_forces:
        if isinstance(function, ElasticWheelRailContact):
            continue
        if not isinstance(function, WheelRailCreepForces):
            names.append(f"state force {function!r}")
        elif _creep_row(function) is None:
            names.append(
                f"creep forces of {[c.name for c in function.contacts]} "
                f"(creep model {type(function.creep_model).__name__} has no compiled form)"
            )
    return names


def _compiled_surface(constraint) -> bool:
    """Whether ``constraint`` is a point on an analytic surface with a kernel."""
    return isinstance(constraint, PointOnSurface) and hasattr(constraint.surface, "kernel_code")


def _pack_surfaces(system, constraints):
    """Index and parameter tables of :func:`points_on_surfaces_into`."""
    index = np.zeros((len(constraints), 6), dtype=np.int64)
    parameters = np.zeros((len(constraints), 15))
    for k, c in enumerate(constraints):
        index[k, 0] = system.body_index(c.bodies[0])
        index[k, 1] = system.body_index(c.bodies[1]) if len(c.bodies) == 2 else -1
        index[k, 2] = system.surface_slice(c).start
        index[k, 3] = system.constraint_rows(c).start
        index[k, 4] = c.n_surface_parameters
        index[k, 5] = c.surface.kernel_code
        parameters[k, 0:12] = c.surface.kernel_parameters()
        parameters[k, 12:15] = c.point
    return index, parameters


def _pack_internal(system):
    """Index and parameter tables of :func:`raildyn.multibody.maxwell_kernels.internal_forces_into`
    (the elements with internal states; empty without)."""
    elements = system._internal_elements
    index = np.zeros((len(elements), 4), dtype=np.int64)
    parameters = np.zeros((len(elements), 14))
    for k, (f, _, sl) in enumerate(elements):
        bodies = [system.body_index(b) for b in f.bodies]
        index[k, 0] = bodies[0]
        index[k, 1] = bodies[1] if len(bodies) == 2 else -1
        index[k, 2] = -1 if f.axis_body is None else bodies[f.axis_body]
        index[k, 3] = sl.start
        parameters[k] = f.kernel_parameters()
    return index, parameters


def _creep_row(creep_forces: WheelRailCreepForces):
    return creep_parameters(
        creep_forces.creep_model,
        creep_forces.friction,
        creep_forces.material,
        creep_forces.minimum_speed,
    )


def compile_system(system, *, tolerance: float = 1e-12, max_iterations: int = 50):
    """Attach a :class:`CompiledSystem` to ``system``, now and after every change.

    The system rebuilds the evaluator whenever an element is added
    (:meth:`MultibodySystem.use_engine`). If an element has no compiled kernel, the
    system keeps the Python object path and a :class:`SlowPathWarning` names the
    elements. Returns the evaluator, or ``None`` on the Python path.
    """

    def build(target):
        missing = unsupported_elements(target)
        if missing:
            warnings.warn(
                "no compiled kernel for " + "; ".join(missing) + ": this system runs through "
                "the Python object path (about 30 times slower)",
                SlowPathWarning,
                stacklevel=4,
            )
            return None
        return CompiledSystem(target, tolerance=tolerance, max_iterations=max_iterations)

    system.use_engine(build)
    return system.evaluator


def _load_functions(load) -> tuple:
    """The functions (or constants) that give a load's values."""
    if isinstance(load, PointForce):
        return (load._force, load._moment)
    return (load.limit,) if isinstance(load, FrictionBrake) else (load.torque,)


def _node_value(nodes, t: float, left: bool) -> float:
    """Value at ``t`` of a piecewise-linear function given by its nodes (see
    :func:`raildyn.multibody.forces.piecewise_linear_points`), the limit from the left
    with ``left``."""
    times = [p[0] for p in nodes]
    before = [k for k, s in enumerate(times) if s < t or (s == t and not left)]
    if not before:
        return float(nodes[0][1])
    last = before[-1]
    if last == len(nodes) - 1:
        return float(nodes[-1][1])
    (t0, v0), (t1, v1) = nodes[last], nodes[last + 1]
    return float(v0 + (v1 - v0) * (t - t0) / (t1 - t0))


class CompiledSystem:
    """Compiled evaluator of a :class:`~raildyn.multibody.system.MultibodySystem`.

    Built by :func:`compile_system` (which checks that every element has a kernel).
    The system sends :meth:`~MultibodySystem.rhs`, :meth:`~MultibodySystem.solve` and
    :meth:`~MultibodySystem.assemble` here (fixed-point coupling, no Baumgarte; otherwise
    the generic path runs).

    Parameters
    ----------
    system
        The finalised system.
    tolerance, max_iterations
        Relative change of the normal forces at which the fixed point stops (-), and
        the iteration limit.
    """

    def __init__(self, system, tolerance: float = 1e-12, max_iterations: int = 50):
        system._ready()
        self.system = system
        python = system._python_constraints
        self.contacts = tuple(c for c in python if isinstance(c, WheelRailConstraint))
        surfaces = [c for c in python if not isinstance(c, WheelRailConstraint)]
        self._creep_forces = [
            f for f, _ in system.state_forces if isinstance(f, WheelRailCreepForces)
        ]
        self.elastic = [f for f, _ in system.state_forces if isinstance(f, ElasticWheelRailContact)]
        self.builtin = tuple(
            np.ascontiguousarray(a)
            for a in (
                system._masses, system._inertias, system._con_codes, system._con_bi,
                system._con_bj, system._con_params, system._con_rows, system._frc_codes,
                system._frc_bi, system._frc_bj, system._frc_params,
                *_pack_surfaces(system, surfaces), *_pack_internal(system),
            )
        )  # fmt: skip
        self._pack_contacts()
        self._pack_elastic()
        self._pack_loads()
        self.structure = block_structure(system)
        self.sizes = np.array([system.n_q, system.n_s, system.n_c], dtype=np.int64)
        self.control = np.array([0.0, 0.0])
        self.tolerance = tolerance
        self.max_iterations = max_iterations
        self.x = np.zeros(system.n_aug)
        self.contact_values = np.zeros((len(self.contacts), len(CONTACT_FIELDS)))
        self.iterations = [0, 0]  # [solves, fixed-point iterations]
        self._dydt = np.zeros(system.n_y)
        self._check_regular()

    def _check_regular(self):
        """Build-time check: the augmented matrix at the initial configuration is regular.

        A redundant or missing constraint makes it singular for every state; the LU's
        zero pivot names the coordinate or constraint row
        (:meth:`MultibodySystem.describe_row`). Skipped when the initial surface
        parameters lie off a profile (the run reports that itself).
        """
        system = self.system
        q, s = system.initial_state()
        status = assemble_system(
            0.0, q, s, np.zeros(system.n_q), np.zeros(system.n_s), self.builtin,
            self.contact_tables, self.loads, np.zeros_like(self._load_values), self.sizes,
            system._aug, system._rhs, system._residual, system._time_derivative, _NO_ROWS,
        )  # fmt: skip
        if status == OK:  # the matrix does not depend on the loads
            system._factor(0.0)

    # -- packing ----------------------------------------------------------------------
    def _pack_contacts(self):
        system = self.system
        creep_rows, creep_of = [], {}
        for forces in self._creep_forces:
            creep_rows.append(_creep_row(forces))
            for contact in forces.contacts:
                creep_of[id(contact)] = len(creep_rows) - 1
        self.creep = np.ascontiguousarray(np.array(creep_rows).reshape(-1, N_PARAMETERS))
        breaks, coefficients, irregularities, spans = _pack_profiles(self.contacts)
        index = np.zeros((len(self.contacts), N_CONTACT_INDEX), dtype=np.int64)
        numbers = np.zeros((len(self.contacts), N_NORMAL_OFFSET + 1))
        for k, constraint in enumerate(self.contacts):
            wheel = constraint.contact.wheel
            rail = constraint.bodies[1] if len(constraint.bodies) == 2 else None
            index[k, C_WHEEL] = system.body_index(constraint.bodies[0])
            index[k, C_RAIL] = -1 if rail is None else system.body_index(rail)
            index[k, C_SURFACE] = system.surface_slice(constraint).start
            index[k, C_ROW] = system.constraint_rows(constraint).start
            index[k, C_CREEP] = creep_of.get(id(constraint), NO_CREEP)
            index[k, C_WB:] = spans[k]
            numbers[k, N_R0] = wheel.nominal_radius
            numbers[k, N_OFFSET] = wheel.tape_circle_offset
            numbers[k, N_SIGMA] = constraint.contact.sigma
            numbers[k, N_GROUND:N_NORMAL_OFFSET] = constraint._ground_rail
        self.contact_tables = (index, numbers, breaks, coefficients, irregularities)
        self.update_offsets()
        self._creep_of_forces = {id(f): k for k, f in enumerate(self._creep_forces)}

    def update_offsets(self) -> None:
        """Copy every contact's ``normal_offset`` (m,
        :class:`~raildyn.railway.wheel_rail.WheelRailConstraint`) into the contact table,
        after a contact jump sets one; the compiled step loop reads the same table."""
        numbers = self.contact_tables[1]
        for k, constraint in enumerate(self.contacts):
            numbers[k, N_NORMAL_OFFSET] = constraint.normal_offset

    def _pack_elastic(self):
        """Tables of :func:`raildyn.railway.flange_contact.elastic_forces_into`."""
        system = self.system
        rows, numbers = [], []
        samples, breaks, coefficients, tables, irregularities = [], [], [], [], []
        counts = [0, 0, 0, 0, 0]  # samples, breaks, coefficient columns, table, irregularity
        n_out = 0
        for element in self.elastic:
            creep_row = NO_CREEP
            if element.creep_forces is not None:
                creep_row = self._creep_of_forces[id(element.creep_forces)]
            for constraint, side in zip(element.constraints, element.sides, strict=True):
                sigma, tape, r0, wb, wc, ug, fg, f1g, rb, rc, lo, vo, cc, sc, eta, zt, ut = side
                irr = constraint.contact.rail.table().reshape(-1, 4)  # with a geometry's block
                row = np.zeros(N_ELASTIC_INDEX, dtype=np.int64)
                row[X_WHEEL] = system.body_index(constraint.bodies[0])
                row[X_RAIL] = (
                    system.body_index(constraint.bodies[1]) if len(constraint.bodies) > 1 else -1
                )
                row[X_U_CONSTRAINED] = (
                    system.surface_slice(constraint).start + 1
                    if isinstance(constraint, WheelRailConstraint)
                    else -1
                )
                row[X_CREEP] = creep_row
                row[X_POINTS] = element.points_per_wheel
                row[X_OUT] = n_out
                n_out += element.points_per_wheel
                span = []
                for j, size in enumerate(
                    (ug.size, wb.size, wc.shape[1], rb.size, rc.shape[1], eta.size, irr.shape[0])
                ):
                    which = (0, 1, 2, 1, 2, 3, 4)[j]
                    span += [counts[which], counts[which] + size]
                    counts[which] += size
                row[X_SAMPLES : X_IRR + 2] = span
                rows.append(row)
                samples.append(np.vstack((ug, fg, f1g)))
                breaks += [wb, rb]
                coefficients += [wc, rc]
                tables.append(np.vstack((eta, zt, ut)))
                irregularities.append(irr)
                numbers.append([
                    sigma, tape, r0, lo, vo, cc, sc, element.damping,
                    element.material.contact_modulus, element.minimum_speed,
                    *constraint._ground_rail,
                ])  # fmt: skip
        self.elastic_values = np.zeros((n_out, N_ELASTIC))
        self.elastic_tables = (
            np.array(rows, dtype=np.int64).reshape(-1, N_ELASTIC_INDEX),
            np.array(numbers, dtype=float).reshape(-1, N_ELASTIC_NUMBERS),
            np.ascontiguousarray(np.hstack([np.zeros((3, 0)), *samples])),
            np.ascontiguousarray(np.concatenate([np.zeros(0), *breaks])),
            np.ascontiguousarray(np.hstack([np.zeros((6, 0)), *coefficients])),
            np.ascontiguousarray(np.hstack([np.zeros((3, 0)), *tables])),
            np.ascontiguousarray(np.vstack([np.zeros((0, 4)), *irregularities])),
            self.elastic_values,
        )

    def _pack_loads(self):
        system = self.system
        self.loads_elements = list(system._python_forces)
        index = np.zeros((len(self.loads_elements), 3), dtype=np.int64)
        parameters = np.zeros((len(self.loads_elements), 4))
        for k, load in enumerate(self.loads_elements):
            index[k, L_BODY] = system.body_index(load.bodies[0])
            index[k, L_REACTION] = (
                system.body_index(load.bodies[1]) if len(load.bodies) == 2 else -1
            )
            if isinstance(load, PointForce):
                index[k, L_KIND] = POINT_FORCE
                parameters[k, 0:3] = load.point
            else:
                index[k, L_KIND] = BRAKE if isinstance(load, FrictionBrake) else AXIS_TORQUE
                parameters[k, 0:3] = load.axis
                if isinstance(load, FrictionBrake):
                    parameters[k, 3] = load.regularisation_speed
        self.loads = (index, parameters)
        self._load_values = np.zeros((len(self.loads_elements), 6))

    @property
    def brakes(self) -> list[FrictionBrake]:
        """The friction brakes among the loads."""
        return [f for f in self.loads_elements if isinstance(f, FrictionBrake)]

    @property
    def tolerance(self) -> float:
        """Relative change of the normal forces at which the fixed point stops (-)."""
        return float(self.control[0])

    @tolerance.setter
    def tolerance(self, value: float):
        value = float(value)
        if not (math.isfinite(value) and value > 0.0):
            raise ParameterError("evaluator.tolerance", value, "must be a number > 0")
        self.control[0] = value

    @property
    def max_iterations(self) -> int:
        """Iteration limit of the fixed point on the normal forces."""
        return int(self.control[1])

    @max_iterations.setter
    def max_iterations(self, value: int):
        if int(value) != value or value < 1:
            raise ParameterError("evaluator.max_iterations", value, "must be an integer >= 1")
        self.control[1] = int(value)

    # -- evaluation -------------------------------------------------------------------
    def load_values(self, t: float) -> np.ndarray:
        """Values of the time-dependent loads at ``t`` (rows of :func:`loads_into`)."""
        values = self._load_values
        for k, load in enumerate(self.loads_elements):
            if isinstance(load, PointForce):
                force = load._force(t) if callable(load._force) else load._force
                moment = load._moment(t) if callable(load._moment) else load._moment
                values[k, 0:3] = force
                values[k, 3:6] = 0.0 if moment is None else moment
                if not np.all(np.isfinite(values[k])):
                    raise ParameterError(f"{load.name}({t})", values[k], "must be finite")
            elif isinstance(load, FrictionBrake):
                values[k, 0] = load.limit_at(t)
            else:
                value = float(load.torque(t))
                if not math.isfinite(value):
                    raise ParameterError(f"{load.name}.torque({t})", value, "must be finite")
                values[k, 0] = value
        return values

    def load_table(self) -> tuple[np.ndarray, np.ndarray] | None:
        """The loads' values as an exact piecewise-linear table in time, or ``None``.

        ``(times (m,), table (m, n_loads, 6))``, evaluated by :func:`tabulated_loads_into`:
        the nodes are every node of every load (a step, two nodes at one time, in any
        load gives two nodes there: the limit from the left and the value from the
        right), so between two nodes every load is linear and the table's linear
        interpolation is the loads' own value. The loads must be constants or declare
        their nodes (:func:`raildyn.multibody.forces.piecewise_linear_points`: the
        scenarios' torque sequences and brake limits do); any other load function
        (a Python callable of ``t``) gives ``None``. No loads: an empty table.
        A friction brake's row is its limit ``T_max(t)``; its torque
        ``-T_max tanh(omega_rel / omega_0)`` is formed from the state by
        :func:`loads_into`, as on the Python path.
        """
        elements = self.loads_elements
        key = tuple(f for load in elements for f in _load_functions(load))
        cached = getattr(self, "_load_table", None)
        if cached is not None and all(a is b for a, b in zip(cached[0], key, strict=True)):
            return cached[1]  # the same load functions (objects, kept here): the same table
        table = self._tabulate(elements)
        self._load_table = (key, table)
        return table

    def _tabulate(self, elements):
        channels = []  # (load, nodes) of every time-dependent value
        for k, load in enumerate(elements):
            if isinstance(load, PointForce):
                if callable(load._force) or callable(load._moment):
                    return None
                continue
            function = load.limit if isinstance(load, FrictionBrake) else load.torque
            nodes = piecewise_linear_points(function)
            if nodes is None:
                return None
            channels.append((k, nodes))
        if not elements:
            return np.zeros(0), np.zeros((0, 0, 6))
        constant = self.load_values(0.0).copy()  # the point forces (constant) and shapes
        distinct = sorted({t for _, nodes in channels for t, _ in nodes}) or [0.0]
        times = []
        for t in distinct:
            jump = any(_node_value(nodes, t, True) != _node_value(nodes, t, False)
                       for _, nodes in channels)  # fmt: skip
            times += [(t, True), (t, False)] if jump else [(t, False)]
        table = np.repeat(constant[None], len(times), axis=0)
        for row, (t, left) in enumerate(times):
            for k, nodes in channels:
                table[row, k, 0] = _node_value(nodes, t, left)
        if not np.all(np.isfinite(table)):
            return None
        return np.array([t for t, _ in times]), np.ascontiguousarray(table)

    def _raise(self, status, t, s):
        if status == NOT_CONVERGED:
            raise ConstraintError(
                "fixed-point iteration on the creep forces' normal forces did not converge in "
                f"{self.max_iterations} iterations at t = {t:.6g} s"
            )
        if status == SINGULAR:
            raise ConstraintError(f"non-finite accelerations at t = {t:.6g} s")
        if status >= NON_CONVEX:
            contact = self.contacts[status - NON_CONVEX]
            raise ContactError(
                f"{contact.name}: non-convex contact at t = {t:.6g} s (Hertz needs both "
                "curvature sums positive)"
            )
        k, code = divmod(status, 10)
        if 1 <= k <= len(self.contacts):
            contact = self.contacts[k - 1]
            contact.contact._raise_outside(code, np.asarray(s)[self.system.surface_slice(contact)])
        raise ContactError(f"compiled engine status {status} at t = {t:.6g} s")

    def _arguments(self, t):
        system = self.system
        return (
            self.builtin, self.contact_tables, self.creep, self.elastic_tables, self.loads,
            self.load_values(t),
            self.structure, self.sizes, self.control, system._aug, system._rhs,
            system._residual, system._time_derivative,
        )  # fmt: skip

    def assemble(self, t, q, s, qd, sd):
        """Fill the system's augmented matrix and right side (no creep forces).

        As the Python path, the right side holds the state forces that need no
        multipliers: the elastic contacts' (:func:`elastic_forces_into`).
        """
        system = self.system
        q, s, qd, sd = (np.ascontiguousarray(v, dtype=float) for v in (q, s, qd, sd))
        status = assemble_system(
            float(t), q, s, qd, sd, self.builtin, self.contact_tables, self.loads,
            self.load_values(t), self.sizes, system._aug, system._rhs, system._residual,
            system._time_derivative, _NO_ROWS,
        )  # fmt: skip
        if status != OK:
            self._raise(status, t, s)
        tables = self.elastic_tables
        elastic_forces_into(q, s, qd, tables[0:7], self.creep, system._rhs, tables[7])
        return system._aug, system._rhs

    def _singular(self, t):
        return ConstraintError(
            f"augmented matrix singular at t = {t:.6g} s (constraints dependent or a "
            "coordinate unconstrained and massless)"
        )

    def _run(self, kernel, t, y, *outputs):
        """Call ``solve_system`` or ``rhs_system`` at ``(t, y)``; raise on a failed status."""
        try:
            status, iterations = kernel(
                float(t), y, *self._arguments(t), self.x, self.contact_values, *outputs
            )
        except np.linalg.LinAlgError:
            raise self._singular(t) from None
        if status != OK:
            self._raise(status, t, y[self.system.n_q : self.system.n_qs])
        self.iterations[0] += 1
        self.iterations[1] += iterations

    def _solve_state(self, t, y):
        if y.shape != self._dydt.shape:  # the kernels read w from y's tail
            raise ParameterError("y", y.shape, f"must have shape {self._dydt.shape}")
        self._run(solve_system, t, y)

    def solve(self, t, q, s, qd, sd, internal=None):
        """``(q_dd, s_dd, lambda)`` (copies), as :meth:`MultibodySystem.solve`."""
        system = self.system
        if system.n_w and internal is None:  # the kernel reads w after [q, s, q_dot, s_dot]
            raise ParameterError("internal", None, f"the system has {system.n_w} internal states")
        parts = (q, s, qd, sd) if internal is None else (q, s, qd, sd, internal)
        y = np.concatenate(parts).astype(float)
        self._solve_state(t, y)
        x = self.x.copy()
        return x[: system.n_q], x[system.n_q : system.n_qs], x[system.n_qs :]

    def rhs(self, t, y) -> np.ndarray:
        """``dy/dt`` (a new array), as :meth:`MultibodySystem.rhs`."""
        if y.shape != self._dydt.shape:  # the kernels read w from y's tail
            raise ParameterError("y", y.shape, f"must have shape {self._dydt.shape}")
        self._run(rhs_system, t, np.ascontiguousarray(y, dtype=float), self._dydt)
        return self._dydt.copy()

    def stiff_jacobian(self, t, y) -> tuple[np.ndarray, np.ndarray]:
        """``(A_z, A_v)``: the acceleration rows of :func:`creep_jacobian`.

        With ``y = [z, v]``, ``z = [q, s]``, ``z' = v``, the stiff Jacobian is
        ``[[0, I], [A_z, A_v]]``; the creep part has ``A_z = 0`` and ``A_v = X F' Xi``
        (each (n_z, n_z)), the form :class:`raildyn.integrate.jacobian.SecondOrderJacobian`
        takes.
        """
        y = np.ascontiguousarray(y, dtype=float)
        out = np.empty((y.size, y.size))
        try:
            status = creep_jacobian(
                float(t), y, *self._arguments(t), self.x, self.contact_values, out
            )
        except np.linalg.LinAlgError:
            raise self._singular(t) from None
        if status != OK:
            self._raise(status, t, y[self.system.n_q : self.system.n_qs])
        n_z = self.system.n_qs  # internal states, if any, follow: their block is the system's
        return out[n_z : 2 * n_z, :n_z].copy(), out[n_z : 2 * n_z, n_z : 2 * n_z].copy()

    def stabilise(self, t, y, tolerance, max_iterations=20):
        """``(y_projected, max|C|, max|C_dot|, projected)`` (see :func:`stabilise_system`);
        ``y`` is returned unchanged (a copy) when both violations are within ``tolerance``."""
        system = self.system
        y = np.ascontiguousarray(y, dtype=float)
        out = np.empty_like(y)
        status, position, velocity, _ = stabilise_system(
            float(t), y, self.builtin, self.contact_tables, self.loads, self.load_values(t),
            self.structure, self.sizes, system._aug, system._rhs, system._residual,
            system._time_derivative, float(tolerance), int(max_iterations), out,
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

    def elastic_outputs(self, t, y) -> dict[str, np.ndarray]:
        """``{field: (n_points,)}`` of the elastic contact points at a state (SI units).

        Fields :data:`raildyn.railway.flange_contact.ELASTIC_FIELDS`; one row per
        element wheel and point (``points_per_wheel`` each), zeros where not in contact.
        """
        self._solve_state(t, np.ascontiguousarray(y, dtype=float))
        return {name: self.elastic_values[:, j].copy() for j, name in enumerate(ELASTIC_FIELDS)}

    def contact_outputs(self, t, y) -> dict[str, np.ndarray]:
        """``{field: (n_contacts,)}`` of :data:`CONTACT_FIELDS` at a state (SI units)."""
        self._solve_state(t, np.ascontiguousarray(y, dtype=float))
        return {name: self.contact_values[:, j].copy() for j, name in enumerate(CONTACT_FIELDS)}
