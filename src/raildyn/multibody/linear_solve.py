"""Small dense linear solves of the compiled engine.

At the sizes of railway models (tens to a few hundred unknowns) LAPACK's fixed cost per
call (layout copies, checks) dominates, so the engine uses plain compiled Gaussian
elimination, and eliminates the bodies held only by their own constraints (rails fixed
to ground) before the solve (:func:`condensed_solve`).
"""

from __future__ import annotations

import numba
import numpy as np

LAPACK_FROM = 40
"""Kept-block size above which :func:`condensed_solve` calls LAPACK instead of loops.

Measured (benchmarks/bench_dynamics.py machine, 13 right sides): loops 55 us against
LAPACK 49 us at 35 rows, 398 against 168 us at 76 rows, 1440 against 444 us at 120;
below ~40 rows LAPACK's fixed cost per call makes the two about even.
"""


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
    if nk > LAPACK_FROM:
        x_k = np.linalg.solve(a_kk, b_k)  # raises on a singular block
    else:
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
