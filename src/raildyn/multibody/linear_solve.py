"""Small dense linear solves of the compiled engine.

At the sizes of railway models (tens to a few hundred unknowns) LAPACK's fixed cost per
call (layout copies, checks) dominates, so the engine uses plain compiled Gaussian
elimination, and eliminates each body's block (its coordinates and the constraints on
it alone) before the dense solve of what couples the bodies (:func:`block_solve`).
"""

from __future__ import annotations

import numba
import numpy as np

LAPACK_FROM = 40
"""Size of the reduced system above which :func:`block_solve` calls LAPACK instead of loops.

Measured (benchmarks/bench_dynamics.py machine, 13 right sides): loops 55 us against
LAPACK 49 us at 35 rows, 398 against 168 us at 76 rows, 1440 against 444 us at 120;
below ~40 rows LAPACK's fixed cost per call makes the two about even.
"""


@numba.njit(cache=True)
def gauss_solve(a, b):
    """Solve ``a x = b`` (``b`` (n, k)) by Gaussian elimination with partial pivoting.

    ``a`` and ``b`` are overwritten (``b`` holds ``x``); returns ``False`` if a pivot
    is zero. For the small blocks of :func:`block_solve` plain loops beat the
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
def min_norm_correction(aug, n_qs, n_c, residual, out):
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
def _schur_block(aug, right_sides, idx, coupled, interface, schur, reduced):
    """Eliminate one body block; return ``Z = A_bb^-1 [A_bc, b_b]`` (m, k + n_rhs) or ``None``."""
    m, k = idx.size, coupled.size
    n_rhs = right_sides.shape[1]
    a = np.empty((m, m))
    z = np.empty((m, k + n_rhs))
    for i in range(m):
        for j in range(m):
            a[i, j] = aug[idx[i], idx[j]]
        for j in range(k):
            z[i, j] = aug[idx[i], interface[coupled[j]]]
        for c in range(n_rhs):
            z[i, k + c] = right_sides[idx[i], c]
    if not gauss_solve(a, z):
        return z, False
    # S[c, c] -= A_cb Z_c and b_c -= A_cb Z_b, with A_cb = A_bc^T (the matrix is symmetric)
    for i in range(k):
        gi = interface[coupled[i]]
        for j in range(k + n_rhs):
            acc = 0.0
            for p in range(m):
                acc += aug[gi, idx[p]] * z[p, j]
            if j < k:
                schur[coupled[i], coupled[j]] -= acc
            else:
                reduced[coupled[i], j - k] -= acc
    return z, True


@numba.njit(cache=True)
def _constrained_block(aug, right_sides, idx, coupled, interface, reduced):
    """A body held by constraints on it alone (7 rows, e.g. fixed to ground): ``x_q``.

    Its block ``[[M, C^T], [C, 0]]`` has a square, regular ``C`` (7 x 7), so its
    accelerations follow from its own rows, ``C x_q = b_c``, and the top-left block of
    the inverse is zero: the body adds nothing to the Schur complement, only
    ``-A_iq x_q`` to the reduced right side. Returns ``(x_q (7, n_rhs), ok)``; its
    multipliers follow after the interface solve (:func:`_constrained_multipliers`).
    """
    n_rhs = right_sides.shape[1]
    c = np.empty((7, 7))
    x_q = np.empty((7, n_rhs))
    for i in range(7):
        for j in range(7):
            c[i, j] = aug[idx[7 + i], idx[j]]
        for col in range(n_rhs):
            x_q[i, col] = right_sides[idx[7 + i], col]
    if not gauss_solve(c, x_q):
        return x_q, False
    for i in range(coupled.size):
        gi = interface[coupled[i]]
        for col in range(n_rhs):
            acc = 0.0
            for p in range(7):
                acc += aug[gi, idx[p]] * x_q[p, col]
            reduced[coupled[i], col] -= acc
    return x_q, True


@numba.njit(cache=True)
def _constrained_multipliers(aug, right_sides, idx, coupled, interface, x_q, x_i, out):
    """``lambda_b = C^-T (b_q - M x_q - A_qi x_i)`` of a block of :func:`_constrained_block`."""
    n_rhs = right_sides.shape[1]
    ct = np.empty((7, 7))
    lam = np.empty((7, n_rhs))
    for i in range(7):
        for j in range(7):
            ct[i, j] = aug[idx[7 + j], idx[i]]
        gi = idx[i]
        for col in range(n_rhs):
            value = right_sides[gi, col]
            for p in range(7):
                value -= aug[gi, idx[p]] * x_q[p, col]
            for j in range(coupled.size):
                value -= aug[gi, interface[coupled[j]]] * x_i[coupled[j], col]
            lam[i, col] = value
            out[gi, col] = x_q[i, col]
    if not gauss_solve(ct, lam):
        return False
    for i in range(7):
        for col in range(n_rhs):
            out[idx[7 + i], col] = lam[i, col]
    return True


@numba.njit(cache=True)
def _dense_solve(a, b):
    """``(x, ok)`` of ``a x = b``: loops up to :data:`LAPACK_FROM` rows, LAPACK above."""
    if a.shape[0] > LAPACK_FROM:
        return np.linalg.solve(a, b), True  # raises on a singular matrix
    if gauss_solve(a, b):
        return b, True
    return b, False


@numba.njit(cache=True)
def _solve_groups(schur, reduced, group_ptr, group_idx):
    """``S x = reduced`` for ``S`` block diagonal in the groups; ``(x, ok)``.

    The coach's 72 interface unknowns are four wheelsets' groups of 18: four 18 x 18
    eliminations instead of one 72 x 72 LAPACK solve (the work falls with the cube of
    the size), each with only the right sides that are not zero on it. One group solves
    ``S`` in place, as before.
    """
    n_groups = group_ptr.size - 1
    if n_groups == 1:
        return _dense_solve(schur, reduced)
    r, n_rhs = reduced.shape
    x = np.zeros((r, n_rhs))
    columns = np.empty(n_rhs, dtype=np.int64)
    for g in range(n_groups):
        idx = group_idx[group_ptr[g] : group_ptr[g + 1]]
        m = idx.size
        # a right side that is zero on the group has the solution zero there (the unit
        # forces of the creep loop load one wheelset's group each): solve the others only
        used = 0
        for c in range(n_rhs):
            for i in range(m):
                if reduced[idx[i], c] != 0.0:
                    columns[used] = c
                    used += 1
                    break
        a = np.empty((m, m))
        b = np.empty((m, used))
        for i in range(m):
            for j in range(m):
                a[i, j] = schur[idx[i], idx[j]]
            for c in range(used):
                b[i, c] = reduced[idx[i], columns[c]]
        sub, ok = _dense_solve(a, b)
        if not ok:
            return x, False
        for i in range(m):
            for c in range(used):
                x[idx[i], columns[c]] = sub[i, c]
    return x, True


@numba.njit(cache=True)
def block_solve(aug, right_sides, block_ptr, block_idx, coupled_ptr, coupled_idx, interface,
                group_ptr, group_idx):  # fmt: skip
    """Solve the symmetric ``aug X = right_sides`` by eliminating the body blocks first.

    The unknowns of each body (its 7 coordinates and the multipliers of the constraints
    on it alone: its Euler-parameter norm, a ground fixing, a prescribed speed) form a
    regular diagonal block ``A_bb`` that couples with no other body's block (the mass
    matrix is block diagonal), only with the ``interface`` unknowns (surface parameters
    and the multipliers of constraints between bodies, e.g. the contacts). Block
    elimination (the Schur complement, e.g. Golub & Van Loan, *Matrix Computations*,
    sec. 3.2.11): ``S = A_ii - sum_b A_ib A_bb^-1 A_bi``, ``S x_i = b_i - sum_b A_ib
    A_bb^-1 b_b``, then ``x_b = A_bb^-1 (b_b - A_bi x_i)``. A body held by seven rows
    on it alone (a rail fixed to ground) adds nothing to ``S``: its accelerations come
    from its own rows and its multipliers after ``x_i`` (``_constrained_block``).

    ``block_idx[block_ptr[b]:block_ptr[b + 1]]`` are block ``b``'s augmented indices,
    ``coupled_idx[coupled_ptr[b]:coupled_ptr[b + 1]]`` the positions in ``interface``
    of the interface unknowns it couples with. ``S`` is block diagonal in the groups
    ``group_idx[group_ptr[g]:group_ptr[g + 1]]`` (positions in ``interface``;
    :func:`raildyn.railway.engine.interface_groups`), each solved alone
    (``_solve_groups``). Returns ``X``; all ``nan`` if a block or ``S`` is singular
    (reported as SINGULAR by the caller).
    """
    r = interface.size
    n_rhs = right_sides.shape[1]
    schur = np.empty((r, r))
    reduced = np.empty((r, n_rhs))
    for i in range(r):
        for j in range(r):
            schur[i, j] = aug[interface[i], interface[j]]
        for c in range(n_rhs):
            reduced[i, c] = right_sides[interface[i], c]
    out = np.empty_like(right_sides)
    n_blocks = block_ptr.size - 1
    eliminated = []
    for b in range(n_blocks):
        idx = block_idx[block_ptr[b] : block_ptr[b + 1]]
        coupled = coupled_idx[coupled_ptr[b] : coupled_ptr[b + 1]]
        if idx.size == 14:  # 7 coordinates, 7 rows of its own
            z, ok = _constrained_block(aug, right_sides, idx, coupled, interface, reduced)
        else:
            z, ok = _schur_block(aug, right_sides, idx, coupled, interface, schur, reduced)
        if not ok:
            out[:] = np.nan
            return out
        eliminated.append(z)
    x_i, ok = _solve_groups(schur, reduced, group_ptr, group_idx)
    if not ok:
        out[:] = np.nan
        return out
    for i in range(r):
        out[interface[i]] = x_i[i]
    for b in range(n_blocks):
        idx = block_idx[block_ptr[b] : block_ptr[b + 1]]
        coupled = coupled_idx[coupled_ptr[b] : coupled_ptr[b + 1]]
        z = eliminated[b]
        if idx.size == 14:
            if not _constrained_multipliers(aug, right_sides, idx, coupled, interface, z, x_i,
                                            out):  # fmt: skip
                out[:] = np.nan
                return out
            continue
        k = coupled.size
        for p in range(idx.size):
            for c in range(n_rhs):
                value = z[p, k + c]
                for j in range(k):
                    value -= z[p, j] * x_i[coupled[j], c]
                out[idx[p], c] = value
    return out
