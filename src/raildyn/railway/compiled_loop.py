"""The step loop of the extrapolated linearly implicit Euler methods in compiled code.

Why
    On the reference case one right-hand side costs ~40 us compiled, but a step of
    :class:`~raildyn.integrate.extrapolation.ExtrapolatedEuler` driven from Python
    cost ~0.7 ms more: the stages' frame changes, the LU factors, the error norm, the
    projection, the events and the output, each a Python call (profile in
    ``docs/performance.md``). This module takes many accepted steps per call ("block
    stepping") for any system with a
    :class:`~raildyn.railway.engine.CompiledSystem`: the engine's kernels
    (:func:`~raildyn.railway.engine.rhs_system`,
    :func:`~raildyn.railway.engine.creep_jacobian`,
    :func:`~raildyn.railway.engine.stabilise_system`) are called with its packed arrays,
    nothing in here knows a model.

What one call does
    Exactly the steps of the Python method and driver (:mod:`raildyn.integrate.solver`):
    the linearly implicit Euler sequences ``n_j = 1 .. K`` extrapolated by
    Aitken-Neville (Deuflhard 1985; Hairer & Wanner, *Solving ODEs II*, sec. IV.9), in
    the frame turning with the spinning bodies (:mod:`raildyn.integrate.spin_frame`),
    with the creep ``W`` transported with the bodies' rotations and renewed by the
    same age rule (:mod:`raildyn.integrate.jacobian`); error test and step proposal of
    :mod:`raildyn.integrate.contract`; a trial step whose right-hand side fails is
    retried with the step divided by 4; each accepted step is projected onto ``C = 0``
    and ``C_dot = 0`` and the output times it covers are interpolated (cubic Hermite
    in the step's frame), projected, and their multipliers solved.

One difference from the Python loop
    The right-hand side at the end of a step is evaluated once, at the projected state
    (the Python loop evaluates it before the projection for the dense output and again
    after it): the next step starts from the same slope as in Python, and the dense
    output of a projected step ends at the projected state with its slope. The steps
    are the same; the outputs inside projected steps differ by the projection's
    change (on the reference case 4e-6 of the velocities in 1 s), and one right-hand
    side in nine is saved. It stops after
    ``capacity`` accepted steps, at ``t_bound`` or at anything the Python path would
    report (a step below ``min_step``, a projection failure, a non-finite state):
    then it returns the steps accepted so far and the driver takes one step in Python
    from there, which raises the error with its message or recovers.

Time-dependent loads
    Come from the loads' exact piecewise-linear table
    (:meth:`~raildyn.railway.engine.CompiledSystem.load_table`, ``engine[15:17]``),
    interpolated at the time of every kernel call
    (:func:`~raildyn.railway.engine.tabulated_loads_into`); a step ends exactly at the
    table's next node (as the Python loop's, :meth:`OneStepMethod.segment_end`), and a
    step that ends where a load steps takes its end slope for the dense output from the
    left. Loads that cannot be tabulated keep the Python loop (the driver's choice).

Events
    Are the driver's (:func:`raildyn.integrate.solver.simulate`): it evaluates them at
    every accepted (projected) state of the block, vectorised where the event has a
    ``batch`` form, and locates a crossing in step ``k`` on that step's dense output
    (:func:`dense_state`); a terminal event truncates the block there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from raildyn.integrate.block_stepping import register_loop
from raildyn.integrate.jacobian import (
    DIFFERENCE_STEP,
    _lu_factor,
    _lu_solve,
    _solve_reduced,
    _transported,
    spin_rotation,
)
from raildyn.integrate.spin_frame import drift, half_rates, rotate_blocks
from raildyn.railway.engine import (
    OK,
    SINGULAR,
    CompiledSystem,
    creep_jacobian,
    rhs_system,
    solve_system,
    stabilise_system,
    tabulated_loads_into,
)

#: Block return codes: capacity reached, ``t_bound`` reached, hand the next step to Python.
FULL, FINISHED, TO_PYTHON = 0, 1, 2
#: Growth and reduction limits of the step, safety factor (as :class:`OneStepMethod`).
MAX_FACTOR, MIN_FACTOR, SAFETY = 5.0, 0.2, 0.9
#: A trial step whose right-hand side fails is retried with the step divided by this.
STEP_REDUCTION = 4.0

# integer settings
I_ORDER, I_MAX_AGE, I_REFRESH, I_PROJECT, I_MULTIPLIERS, I_CAPACITY, I_PROJ_ITER, I_FILTER = range(
    8
)
# real settings
R_RTOL, R_MAX_STEP, R_MIN_STEP, R_T_BOUND, R_PROJ_TOL, R_THRESHOLD = range(6)
# real state: time, step size, first failed trial step of a recovery (< 0: none)
S_T, S_H, S_RECOVERING = range(3)
# integer state: age of W (< 0: none), error-test rejections in a row, next output, counters
K_AGE, K_REJECTIONS, K_NEXT_OUT, K_RHS, K_FAILED, K_ATTEMPTS, K_REJECTED, K_JAC, K_PROJ = range(9)


# --------------------------------------------------------------------------- kernels
@numba.njit(cache=True)
def _loads_at(t, engine, left):
    """The load values at ``t`` (the engine's ``load_values``) from the loads' table."""
    tabulated_loads_into(t, engine[15], engine[16], engine[5], left)


@numba.njit(cache=True)
def _next_break(t, times, min_step):
    """The first load node after ``t`` by more than ``min_step`` (``inf``: none)."""
    for k in range(times.size):
        if times[k] - t > min_step:
            return times[k]
    return np.inf


@numba.njit(cache=True)
def _is_jump(t, times):
    """Whether the loads step at ``t`` (two nodes at that time)."""
    for k in range(times.size - 1):
        if times[k] == t and times[k + 1] == t:
            return True
    return False


@numba.njit(cache=True)
def _rhs(t, y, engine, out):
    """``f(t, y)`` into ``out`` by the engine; ``True`` if it succeeded and is finite."""
    return _rhs_side(t, y, engine, out, False)


@numba.njit(cache=True)
def _rhs_side(t, y, engine, out, left):
    """As :func:`_rhs`, with the loads' limit from the left at ``t`` if ``left``."""
    _loads_at(t, engine, left)
    status, _ = rhs_system(
        t, y, engine[0], engine[1], engine[2], engine[3], engine[4], engine[5], engine[6],
        engine[7], engine[8], engine[9], engine[10], engine[11], engine[12], engine[13],
        engine[14], out,
    )  # fmt: skip
    if status != OK:
        return False
    for v in out:
        if not np.isfinite(v):
            return False
    return True


@numba.njit(cache=True)
def _frame_derivative(f, y_frame, blocks, rates, tau, n_z):
    """``y~' = T(tau)^-1 f - L y~`` (``f`` itself when nothing spins)."""
    if blocks.size == 0:
        return f.copy()
    return rotate_blocks(f, blocks, rates, -tau, n_z) - drift(y_frame, blocks, rates, n_z)


@numba.njit(cache=True)
def _from_frame(y_frame, blocks, rates, tau, n_z):
    if blocks.size == 0:
        return y_frame.copy()
    return rotate_blocks(y_frame, blocks, rates, tau, n_z)


@numba.njit(cache=True)
def dense_state(t0, y0, g0, t1, y1, g1, blocks, rates, n_z, tt):
    """The step's dense output at ``tt``: cubic Hermite in the step's frame, turned back.

    As :meth:`raildyn.integrate.rosenbrock.LinearlyImplicitMethod.dense_output`
    (Hairer, Norsett & Wanner, *Solving ODEs I*, sec. II.6); ``blocks``, ``rates`` the
    frame of the step (empty: none), times in s.
    """
    h = t1 - t0
    s = (tt - t0) / h
    dy = y1 - y0
    inner = y0 + s * dy + s * (s - 1.0) * ((1.0 - 2.0 * s) * dy + h * ((s - 1.0) * g0 + s * g1))
    return _from_frame(inner, blocks, rates, tt - t0, n_z)


@numba.njit(cache=True)
def set_low_rank(a_z, a_v, factors, rank):
    """``A_v = P^T Q`` (rows ``P[:r]``, ``Q[:r]``) when ``A_z = 0``; ``rank[0] = r`` or -1.

    The creep ``W`` has ``A_z = 0`` and ``A_v = X F' Xi`` of rank at most ``3 n`` for
    ``n`` contacts (:func:`raildyn.railway.engine.creep_jacobian`); a rank-revealing
    elimination with complete pivoting (a rank-one step per pivot, Golub & Van Loan,
    *Matrix Computations*, sec. 3.4.9), once per ``W``, turns every solve with
    ``I / g - A_v`` into an ``r x r`` one (``_solve_w``). It stops when the remainder
    is below ``1e-13`` of the largest entry (round-off of the product). Plain loops:
    no LAPACK call, whose threads would spin on the other cores.
    """
    for i in range(a_z.shape[0]):
        for j in range(a_z.shape[1]):
            if a_z[i, j] != 0.0:
                rank[0] = -1
                return
    rest = a_v.copy()
    n = rest.shape[0]
    p, q = factors
    largest = np.max(np.abs(rest)) if n else 0.0
    r = 0
    while r < n:
        flat = np.argmax(np.abs(rest))
        i, j = flat // n, flat % n
        pivot = rest[i, j]
        if not abs(pivot) > 1e-13 * largest:
            break
        for k in range(n):
            p[r, k] = rest[k, j]
            q[r, k] = rest[i, k] / pivot
        for k in range(n):
            if p[r, k] != 0.0:
                for m in range(n):
                    rest[k, m] -= p[r, k] * q[r, m]
        r += 1
    rank[0] = r


@numba.njit(cache=True)
def _dot(a, b):
    total = 0.0
    for k in range(a.size):
        total += a[k] * b[k]
    return total


@numba.njit(cache=True)
def _turned_rows(m, r, blocks, z_ref, y):
    """``m[:r] T^T``: the factor rows carried with the bodies' rotations (as ``T A T^T``)."""
    out = m[:r].copy()
    rotation = np.empty((4, 4))
    for k in blocks:
        if not spin_rotation(z_ref, y, k, rotation):
            continue
        for i in range(r):
            row = out[i, k : k + 4].copy()
            for a in range(4):
                out[i, k + a] = (rotation[a, 0] * row[0] + rotation[a, 1] * row[1]
                                 + rotation[a, 2] * row[2] + rotation[a, 3] * row[3])  # fmt: skip
    return out


@numba.njit(cache=True)
def _factor_w(g, w_z, w_v, p, q, r):
    """LU of ``I / g - A_v - g A_z`` (``r < 0``) or of ``I - g Q P^T`` (Woodbury, ``r x r``)."""
    if r < 0:
        return _lu_factor(np.eye(w_v.shape[0]) / g - w_v - g * w_z)
    small = np.eye(r)
    for i in range(r):
        for j in range(r):
            small[i, j] -= g * _dot(q[i], p[j])
    return _lu_factor(small)


@numba.njit(cache=True)
def _solve_w(lu, pivots, g, w_z, p, q, r, rhs):
    """``(I / g - W)^-1 rhs`` for ``W = [[0, I], [A_z, A_v]]`` (see ``_factor_w``).

    Low rank: ``(I / g - P^T Q)^-1 b = g b + g^2 P^T (I - g Q P^T)^-1 Q b`` (Woodbury).
    """
    if r < 0:
        return _solve_reduced(lu, pivots, g, w_z, rhs)
    n_z = w_z.shape[0]
    b = rhs[n_z:]
    u_v = g * b
    if r > 0:
        c = np.empty(r)
        for i in range(r):
            c[i] = _dot(q[i], b)
        d = _lu_solve(lu, pivots, c)
        for i in range(r):
            u_v += (g * g * d[i]) * p[i]
    out = np.empty(2 * n_z)
    out[:n_z] = g * (rhs[:n_z] + u_v)
    out[n_z:] = u_v
    return out


@numba.njit(cache=True)
def _new_w(t, y, f, engine, euler, a_z, a_v, z_ref, f_t, factors, rank):
    """``W`` at ``(t, y)`` from the creep slopes, and ``f_t`` by a forward difference.

    As :meth:`raildyn.integrate.jacobian.SecondOrderJacobian.evaluate` with the
    system's ``stiff_jacobian``. Returns ``True`` on success.
    """
    n = y.size
    n_z = n // 2
    full = np.empty((n, n))
    _loads_at(t, engine, False)
    status = creep_jacobian(
        t, y, engine[0], engine[1], engine[2], engine[3], engine[4], engine[5], engine[6],
        engine[7], engine[8], engine[9], engine[10], engine[11], engine[12], engine[13],
        engine[14], full,
    )  # fmt: skip
    if status != OK:
        return False
    a_z[:, :] = full[n_z:, :n_z]
    a_v[:, :] = full[n_z:, n_z:]
    dt = DIFFERENCE_STEP * max(1.0, abs(t))
    shifted = np.empty(n)
    if not _rhs(t + dt, y, engine, shifted):
        return False
    f_t[:] = 0.0
    for i in range(n_z, n):
        f_t[i] = (shifted[i] - f[i]) / dt
    z_ref[:] = y[:n_z]
    set_low_rank(a_z, a_v, factors, rank)
    return True


@numba.njit(cache=True)
def _error_norm(error, y_old, y_new, rtol, atol):
    total = 0.0
    for i in range(error.size):
        scale = atol[i] + rtol * max(abs(y_old[i]), abs(y_new[i]))
        total += (error[i] / scale) ** 2
    return np.sqrt(total / error.size)


@numba.njit(cache=True)
def _proposal(h, norm, order, rejected):
    if norm == 0.0:
        factor = MAX_FACTOR
    else:
        factor = SAFETY * norm ** (-1.0 / (order + 1.0))
    factor = min(MAX_FACTOR, max(MIN_FACTOR, factor))
    if rejected:
        factor = min(1.0, factor)
    return h * factor


@numba.njit(cache=True)
def _extrapolate(t, h, y, g0, f_t, a_z, a_v, p, q, r, blocks, rates, order, engine, counters,
                 filtered):  # fmt: skip
    """One LIEX step of ``K = order`` columns in the step's frame.

    Returns ``(ok, best, error)``: the extrapolated ``T_KK`` (in the frame) and the error
    estimate ``T_KK - T_K,K-1``, premultiplied by ``(I - h W)^-1`` if ``filtered``;
    ``ok`` is ``False`` if a right-hand side failed.
    """
    n = y.size
    n_z = n // 2
    table = np.empty((order, order, n))
    f = np.empty(n)
    lu_1, pivots_1 = _factor_w(h, a_z, a_v, p, q, r)
    for j in range(order):
        steps = j + 1
        sub = h / steps
        lu, pivots = (lu_1, pivots_1) if j == 0 else _factor_w(sub, a_z, a_v, p, q, r)
        y_m = y + _solve_w(lu, pivots, sub, a_z, p, q, r, g0 + sub * f_t)
        for m in range(1, steps):
            tau = m * sub
            counters[K_RHS] += 1
            if not _rhs(t + tau, _from_frame(y_m, blocks, rates, tau, n_z), engine, f):
                return False, y_m, y_m
            g_m = _frame_derivative(f, y_m, blocks, rates, tau, n_z)
            y_m = y_m + _solve_w(lu, pivots, sub, a_z, p, q, r, g_m + sub * f_t)
        table[j, 0] = y_m
        for k in range(j):
            ratio = steps / (j - k)
            table[j, k + 1] = table[j, k] + (table[j, k] - table[j - 1, k]) / (ratio - 1.0)
    best = table[order - 1, order - 1].copy()
    error = best - table[order - 1, order - 2]
    if filtered:
        error = _solve_w(lu_1, pivots_1, h, a_z, p, q, r, error) / h
    return True, best, error


@numba.njit(cache=True)
def _attempt(y, f, ints, reals, atol, euler, spin, engine, a_z, a_v, z_ref, f_t, low, state,
             counters, h):  # fmt: skip
    """One trial step of length ``h``: ``(status, norm, y_frame, g0, blocks, rates)``.

    ``status`` 0: the right-hand side failed; 1: done (accepted if ``norm <= 1``).
    """
    n = y.size
    n_z = n // 2
    t = state[S_T]
    empty_blocks, empty_rates = np.empty(0, dtype=np.int64), np.empty((0, 3))
    if counters[K_AGE] < 0 or counters[K_AGE] >= ints[I_MAX_AGE]:
        counters[K_RHS] += 1
        if not _new_w(t, y, f, engine, euler, a_z, a_v, z_ref, f_t, low[0], low[1]):
            return 0, 0.0, y, f, empty_blocks, empty_rates
        counters[K_AGE] = 0
        counters[K_JAC] += 1
    if spin.size:
        blocks, rates = half_rates(y, spin, n_z, reals[R_THRESHOLD])
    else:
        blocks, rates = empty_blocks, empty_rates
    g0 = _frame_derivative(f, y, blocks, rates, 0.0, n_z)
    r = low[1][0]
    (p, q) = low[0]
    if r >= 0:  # low rank: carry the factors' rows, not the matrices
        w_z, w_v = a_z, a_v
        p, q = _turned_rows(p, max(r, 0), euler, z_ref, y), _turned_rows(q, max(r, 0), euler,
                                                                          z_ref, y)  # fmt: skip
    elif euler.size:
        w_z, w_v = _transported(a_z, a_v, euler, z_ref, y)
    else:
        w_z, w_v = a_z, a_v
    ok, best, error = _extrapolate(t, h, y, g0, f_t, w_z, w_v, p, q, r, blocks, rates,
                                   ints[I_ORDER], engine, counters,
                                   ints[I_FILTER] != 0)  # fmt: skip
    if not ok:
        return 0, 0.0, y, g0, blocks, rates
    norm = _error_norm(error, y, best, reals[R_RTOL], atol)
    if not np.isfinite(norm):
        norm = np.inf
    return 1, norm, best, g0, blocks, rates


@numba.njit(cache=True)
def _stabilise(t, y, ints, reals, engine, out):
    """``(status, max|C|, max|C_dot|, projected)``; ``out`` the (projected) state."""
    _loads_at(t, engine, False)
    status, position, velocity, _ = stabilise_system(
        t, y, engine[0], engine[1], engine[4], engine[5], engine[6], engine[7], engine[9],
        engine[10], engine[11], engine[12], reals[R_PROJ_TOL], ints[I_PROJ_ITER], out,
    )  # fmt: skip
    tolerance = reals[R_PROJ_TOL]
    return status, position, velocity, position > tolerance or velocity > tolerance


@numba.njit(cache=True)
def _project_end(t, y, ints, reals, engine):
    """The accepted end state, projected if its violation exceeds the tolerance.

    Returns ``(status, y_end, max|C|, max|C_dot|, projected)``; ``y_end`` is ``y`` when
    no projection was needed (or stabilisation is off). A non-finite state is reported
    as ``SINGULAR`` (the Python step then reports it).
    """
    for v in y:
        if not np.isfinite(v):
            return SINGULAR, y, 0.0, 0.0, False
    if not ints[I_PROJECT]:
        return OK, y, 0.0, 0.0, False
    out = np.empty_like(y)
    status, position, velocity, projected = _stabilise(t, y, ints, reals, engine, out)
    if status != OK or not projected:
        return status, y, position, velocity, False
    return OK, out, position, velocity, True


@numba.njit(cache=True)
def _outputs(k, t0, y0, g0, t1, y1, g1, blocks, rates, ints, reals, engine, out_times, counters,
             buffers):  # fmt: skip
    """Interpolate, project and solve the outputs in ``(t0, t1]``; ``False`` on a failure."""
    out_t, out_y, out_lam = buffers[0], buffers[1], buffers[2]
    out_step, out_count = buffers[3], buffers[4]
    n = y0.size
    n_z = n // 2
    work = np.empty(n)
    while counters[K_NEXT_OUT] < out_times.size and out_times[counters[K_NEXT_OUT]] <= t1 + 1e-12:
        t_out = out_times[counters[K_NEXT_OUT]]
        y_out = dense_state(t0, y0, g0, t1, y1, g1, blocks, rates, n_z, t_out)
        if ints[I_PROJECT]:
            status, _, _, _ = _stabilise(t_out, y_out, ints, reals, engine, work)
            if status != OK:
                return False
            y_out = work.copy()
        i = out_count[0]
        if i >= out_t.size:
            return False
        if ints[I_MULTIPLIERS]:
            _loads_at(t_out, engine, False)
            status, _ = solve_system(
                t_out, y_out, engine[0], engine[1], engine[2], engine[3], engine[4], engine[5],
                engine[6], engine[7], engine[8], engine[9], engine[10], engine[11], engine[12],
                engine[13], engine[14],
            )  # fmt: skip
            if status != OK:
                return False
            out_lam[i] = engine[13][n_z:]
        out_t[i] = t_out
        out_y[i] = y_out
        out_step[i] = k
        out_count[0] = i + 1
        counters[K_NEXT_OUT] += 1
    return True


@numba.njit(cache=True)
def _record(k, t0, t1, y0, g0, y1, g1, blocks, rates, y_end, steps):
    """Store accepted step ``k`` (its dense output and its projected end state)."""
    step_t, step_y0, step_g0, step_y1, step_g1, step_m, step_blocks, step_rates, step_y = steps
    step_t[k, 0], step_t[k, 1] = t0, t1
    step_y0[k] = y0
    step_g0[k] = g0
    step_y1[k] = y1
    step_g1[k] = g1
    step_m[k] = blocks.size
    step_blocks[k, : blocks.size] = blocks
    step_rates[k, : blocks.size] = rates
    step_y[k] = y_end


@numba.njit(cache=True)
def advance(y, f, ints, reals, atol, euler, spin, engine, a_z, a_v, z_ref, f_t, low, state,
            counters, out_times, buffers, steps, violations):  # fmt: skip
    """Accepted steps until ``capacity``, ``t_bound`` or a case for the Python path.

    ``y``, ``f``, ``a_z``, ``a_v``, ``z_ref``, ``f_t``, ``state`` and ``counters`` are the
    method's state, updated in place; ``steps`` receives the accepted steps, ``buffers``
    the outputs, ``violations = [max|C|, max|C_dot|]`` the largest violations before
    projection. Returns ``(code, accepted steps)`` (:data:`FULL`, :data:`FINISHED`,
    :data:`TO_PYTHON`).
    """
    n = y.size
    order = ints[I_ORDER]
    t_bound, max_step, min_step = reals[R_T_BOUND], reals[R_MAX_STEP], reals[R_MIN_STEP]
    f_new = np.empty(n)
    accepted = 0
    t_new, y_new, y_end, position, velocity, projected = state[S_T], y, y, 0.0, 0.0, False
    f_left = np.empty(n)
    while accepted < ints[I_CAPACITY]:
        t = state[S_T]
        # a step ends at the next node of the loads' table: none straddles a step or a kink
        t_end = min(t_bound, _next_break(t, engine[15], min_step))
        h_trial = min(state[S_H], max_step, t_end - t)
        while True:  # the attempts of one step(); a failed right-hand side leaves the loop
            h = min(state[S_H], max_step, t_end - t)
            if h < min_step and t_end - t > min_step:
                return TO_PYTHON, accepted
            status, norm, y_frame, g0, blocks, rates = _attempt(
                y, f, ints, reals, atol, euler, spin, engine, a_z, a_v, z_ref, f_t, low, state,
                counters, h,
            )  # fmt: skip
            if status == 1 and norm <= 1.0:
                t_new = t_end if t_end < t_bound and h == t_end - t else t + h
                y_new = _from_frame(y_frame, blocks, rates, h, n // 2)
                code, y_end, position, velocity, projected = _project_end(
                    t_new, y_new, ints, reals, engine
                )
                if code != OK:
                    return TO_PYTHON, accepted
                counters[K_RHS] += 1
                if not _rhs(t_new, y_end, engine, f_new):
                    status = 0
            if status == 0:  # the driver's rejection: back to (t, y), a quarter of the step
                if state[S_RECOVERING] < 0.0:
                    state[S_RECOVERING] = h_trial
                h_retry = h_trial / STEP_REDUCTION
                if h_retry < min_step:
                    state[S_H] = h_trial  # Python retries from the same trial step
                    return TO_PYTHON, accepted
                counters[K_FAILED] += 1
                state[S_H] = h_retry
                break
            counters[K_ATTEMPTS] += 1
            if norm <= 1.0:
                state[S_H] = _proposal(h, norm, order - 1, False)
                counters[K_AGE] += 1
                counters[K_REJECTIONS] = 0
                break
            state[S_H] = _proposal(h, norm, order - 1, True)
            counters[K_REJECTED] += 1
            counters[K_REJECTIONS] += 1
            age = counters[K_AGE]
            if age >= ints[I_REFRESH] or (counters[K_REJECTIONS] >= 2 and age > 0):
                counters[K_RHS] += 1
                if not _new_w(t, y, f, engine, euler, a_z, a_v, z_ref, f_t, low[0], low[1]):
                    return TO_PYTHON, accepted
                counters[K_AGE] = 0
                counters[K_JAC] += 1
        if status == 0:
            continue
        # accepted: the driver's bookkeeping after step()
        if state[S_RECOVERING] >= 0.0:
            state[S_H] = min(state[S_H], t_new - t)
            state[S_RECOVERING] = -1.0
        if ints[I_PROJECT]:
            violations[0] = max(violations[0], position)
            violations[1] = max(violations[1], velocity)
        n_z = n // 2
        if projected:  # projected: the dense output ends at the projected state
            counters[K_PROJ] += 1
            y_frame = _from_frame(y_end, blocks, rates, -h, n_z) if blocks.size else y_end
        f_end = f_new
        if _is_jump(t_new, engine[15]):  # the step's end slope: the loads before their step
            counters[K_RHS] += 1
            if not _rhs_side(t_new, y_end, engine, f_left, True):
                return TO_PYTHON, accepted
            f_end = f_left
        g_new = _frame_derivative(f_end, y_frame, blocks, rates, h, n_z)
        if not _outputs(accepted, t, y, g0, t_new, y_frame, g_new, blocks, rates, ints, reals,
                        engine, out_times, counters, buffers):  # fmt: skip
            return TO_PYTHON, accepted
        _record(accepted, t, t_new, y, g0, y_frame, g_new, blocks, rates, y_end, steps)
        accepted += 1
        state[S_T] = t_new
        y[:] = y_end
        f[:] = f_new
        if t_bound - t_new <= 1e-12 * max(1.0, abs(t_bound)):
            return FINISHED, accepted
    return FULL, accepted


# --------------------------------------------------------------------------- driver side
@dataclass
class Block:
    """The accepted steps of one :func:`advance` call (SI units).

    ``t`` (k, 2) the steps' ``[t_old, t_new]``; ``y`` (k, n) their projected end
    states; ``dense(k, tt)`` step ``k``'s dense output; ``outputs`` ``(t, y, lam,
    step)`` of the output times covered; ``code`` as :func:`advance`.
    """

    code: int
    t: np.ndarray
    y: np.ndarray
    outputs: tuple
    _steps: tuple
    n_z: int

    @property
    def to_python(self) -> bool:
        """The block stopped for a step the Python loop must take."""
        return self.code == TO_PYTHON

    def dense(self, k: int, tt: float) -> np.ndarray:
        step_t, y0, g0, y1, g1, m, blocks, rates, _ = self._steps
        return dense_state(step_t[k, 0], y0[k], g0[k], step_t[k, 1], y1[k], g1[k],
                           blocks[k, : m[k]], rates[k, : m[k]], self.n_z, tt)  # fmt: skip


class CompiledStepper:
    """Block stepping of an :class:`~raildyn.integrate.extrapolation.ExtrapolatedEuler`.

    Takes over the state of ``solver`` (started in Python: its first step and first
    derivative) and writes it back after every block, so that the Python method can
    take any step in between (:meth:`write_back`).

    Parameters
    ----------
    solver
        The method (its ``jacobian`` must use the engine's creep ``W``).
    evaluator
        The system's :class:`~raildyn.railway.engine.CompiledSystem`.
    out_times
        All output times of the run (s), or ``None`` (every step is an output).
    next_out
        Index of the next output time.
    projection, projection_tolerance, store_multipliers
        As :func:`raildyn.integrate.solver.simulate`.
    capacity
        Accepted steps per block.
    """

    def __init__(self, solver, evaluator, out_times, next_out, *, projection,
                 projection_tolerance, store_multipliers, capacity=64):  # fmt: skip
        self.solver = solver
        self.evaluator = evaluator
        self.load_table = evaluator.load_table()
        if self.load_table is None:
            raise ValueError("the compiled step loop needs loads it can tabulate (load_table)")
        system = evaluator.system
        n = solver.y.size
        self.n, self.n_z, self.n_c = n, n // 2, system.n_c
        self.out_times = np.zeros(0) if out_times is None else np.asarray(out_times, float)
        jac = solver.jacobian
        self.euler = np.ascontiguousarray(jac.euler_blocks, dtype=np.int64)
        frame = solver.frame
        self.spin = (np.zeros(0, dtype=np.int64) if frame is None
                     else np.ascontiguousarray(frame.euler_blocks, dtype=np.int64))  # fmt: skip
        threshold = 0.0 if frame is None else frame.threshold
        self.ints = np.array([solver.order, solver.jacobian_max_age,
                              solver.refresh_after_rejection, int(projection),
                              int(store_multipliers), capacity, 20, int(solver.error_filter)],
                             dtype=np.int64)  # fmt: skip
        self.reals = np.array([solver.rtol, solver.max_step, solver.min_step, solver.t_bound,
                               projection_tolerance, threshold])  # fmt: skip
        self.atol = np.ascontiguousarray(np.broadcast_to(solver.atol, (n,)), dtype=float)
        self.state = np.array([solver.t, solver.h_abs, -1.0])
        self.counters = np.zeros(9, dtype=np.int64)
        self.counters[K_AGE] = -1 if solver.age is None else solver.age
        self.counters[K_REJECTIONS] = solver._rejections
        self.counters[K_NEXT_OUT] = next_out
        self.y, self.f = solver.y.copy(), solver.f.copy()
        if solver.age is None:
            self.a_z, self.a_v = np.zeros((self.n_z, self.n_z)), np.zeros((self.n_z, self.n_z))
            self.z_ref, self.f_t = solver.y[: self.n_z].copy(), np.zeros(n)
        else:
            self.a_z, self.a_v = jac.a_z.copy(), jac.a_v.copy()
            self.z_ref, self.f_t = jac._reference.copy(), jac.f_t.copy()
        factors = (np.zeros((self.n_z, self.n_z)), np.zeros((self.n_z, self.n_z)))
        self.low = (factors, np.array([-1], dtype=np.int64))
        if solver.age is not None:
            set_low_rank(self.a_z, self.a_v, factors, self.low[1])
        self._allocate(capacity)

    def _allocate(self, capacity):
        n, nb = self.n, max(1, self.spin.size)
        m = capacity + 2 + int(self.out_times.size)
        self._outputs = (np.empty(m), np.empty((m, n)), np.empty((m, self.n_c)),
                         np.empty(m, dtype=np.int64), np.zeros(1, dtype=np.int64))  # fmt: skip
        self._steps = (np.empty((capacity, 2)), np.empty((capacity, n)), np.empty((capacity, n)),
                       np.empty((capacity, n)), np.empty((capacity, n)),
                       np.zeros(capacity, dtype=np.int64), np.zeros((capacity, nb), np.int64),
                       np.zeros((capacity, nb, 3)), np.empty((capacity, n)))  # fmt: skip
        self.violations = np.zeros(2)

    def limit_block(self, steps: int):
        """At most ``steps`` (>= 1) accepted steps in the next block (the run's ``max_steps``)."""
        self.ints[I_CAPACITY] = max(1, min(self._steps[0].shape[0], int(steps)))

    @property
    def next_out(self) -> int:
        return int(self.counters[K_NEXT_OUT])

    def engine_arguments(self, t):
        """The packed arrays of the engine (its ``rhs_system`` arguments after ``t, y``),
        then the loads' table ``(times, table)`` (:meth:`CompiledSystem.load_table`)."""
        return (*self.evaluator._arguments(t), self.evaluator.x, self.evaluator.contact_values,
                *self.load_table)  # fmt: skip

    def run(self, recovering: float | None) -> Block:
        """One block from the solver's state; ``recovering`` the driver's recovery state."""
        self.state[S_RECOVERING] = -1.0 if recovering is None else recovering
        self._outputs[4][0] = 0
        self.violations[:] = 0.0
        before = self.counters.copy()
        try:
            code, k = advance(
                self.y, self.f, self.ints, self.reals, self.atol, self.euler, self.spin,
                self.engine_arguments(self.state[S_T]), self.a_z, self.a_v, self.z_ref,
                self.f_t, self.low, self.state, self.counters, self.out_times, self._outputs,
                self._steps, self.violations,
            )  # fmt: skip
        except (np.linalg.LinAlgError, ZeroDivisionError, FloatingPointError):
            # a kernel raised (a singular reduced system): nothing of the block is kept,
            # the state goes back to the solver's and the driver takes the step in Python
            self.counters[:] = before
            self.read_back(int(before[K_NEXT_OUT]))
            code, k = TO_PYTHON, 0
            self._outputs[4][0] = 0
        self.delta = self.counters - before
        n_out = int(self._outputs[4][0])
        outputs = tuple(a[:n_out].copy() for a in self._outputs[:4])
        steps = tuple(a[:k].copy() for a in self._steps)
        return Block(int(code), steps[0], steps[8], outputs, steps, self.n_z)

    def statistics(self) -> dict[str, int]:
        """Counts of the last block: right-hand sides, failed trial steps, projections."""
        return {"rhs": int(self.delta[K_RHS]), "failed": int(self.delta[K_FAILED]),
                "projections": int(self.delta[K_PROJ])}  # fmt: skip

    @property
    def recovering(self) -> float | None:
        return None if self.state[S_RECOVERING] < 0.0 else float(self.state[S_RECOVERING])

    def write_back(self, block: Block | None = None):
        """The solver's state after the block (the Python method can go on from it)."""
        s = self.solver
        s.t, s.y, s.f = float(self.state[S_T]), self.y.copy(), self.f.copy()
        s.h_abs = float(self.state[S_H])
        s.age = None if self.counters[K_AGE] < 0 else int(self.counters[K_AGE])
        s._rejections = int(self.counters[K_REJECTIONS])
        s.n_attempts += int(self.delta[K_ATTEMPTS])
        s.n_rejected += int(self.delta[K_REJECTED])
        jac = s.jacobian
        if s.age is not None:
            jac.a_z, jac.a_v = self.a_z.copy(), self.a_v.copy()
            jac._reference, jac.f_t = self.z_ref.copy(), self.f_t.copy()
        jac.evaluations += int(self.delta[K_JAC])
        if block is not None and block.t.shape[0]:
            k = block.t.shape[0] - 1
            step_t, y0, g0, y1, g1, m, blocks, rates, _ = block._steps
            frame = (blocks[k, : m[k]].copy(), rates[k, : m[k]].copy()) if m[k] else None
            s.t_old, s.y_old = float(step_t[k, 0]), y0[k].copy()
            s._interpolation = (s.t_old, y0[k].copy(), g0[k].copy(), float(step_t[k, 1]),
                                y1[k].copy(), g1[k].copy(), frame)  # fmt: skip
        if s.t_bound - s.t <= 1e-12 * max(1.0, abs(s.t_bound)):
            s.status = "finished"

    def read_back(self, next_out: int):
        """Take the solver's state again after steps taken in Python."""
        s = self.solver
        self.state[S_T], self.state[S_H] = s.t, s.h_abs
        self.y[:], self.f[:] = s.y, s.f
        self.counters[K_AGE] = -1 if s.age is None else s.age
        self.counters[K_REJECTIONS] = s._rejections
        self.counters[K_NEXT_OUT] = next_out
        if s.age is not None:
            jac = s.jacobian
            self.a_z[:], self.a_v[:] = jac.a_z, jac.a_v
            self.z_ref[:], self.f_t[:] = jac._reference, jac.f_t
            set_low_rank(self.a_z, self.a_v, self.low[0], self.low[1])


register_loop(CompiledSystem, CompiledStepper)
