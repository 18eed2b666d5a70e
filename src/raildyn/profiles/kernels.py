"""Compiled evaluation of a profile's piecewise quintic (hot path of contact).

The contact search and the contact constraints evaluate ``f, f', f'', f'''`` of
four profiles at every right-hand-side evaluation. SciPy's ``BSpline.__call__``
costs about 10 us a call in Python overhead; these numba kernels evaluate the
same polynomial pieces (from :meth:`raildyn.profiles.Profile.piecewise`) in
well under a microsecond.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, inline="always")
def locate(breaks: np.ndarray, u: float) -> int:
    """Index i of the piece with ``breaks[i] <= u < breaks[i+1]`` (clipped to the ends)."""
    n = breaks.size - 1
    if u <= breaks[0]:
        return 0
    if u >= breaks[n]:
        return n - 1
    lo, hi = 0, n
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if breaks[mid] <= u:
            lo = mid
        else:
            hi = mid
    return lo


@numba.njit(cache=True)
def evaluate(breaks: np.ndarray, coefficients: np.ndarray, u: float) -> tuple:
    """Return ``(f, f', f'', f''')`` of the piecewise quintic at ``u`` (m).

    Outside the breakpoints the end pieces are extrapolated; callers check the
    domain themselves (see :func:`in_domain`).
    """
    i = locate(breaks, u)
    d = u - breaks[i]
    c0 = coefficients[0, i]
    c1 = coefficients[1, i]
    c2 = coefficients[2, i]
    c3 = coefficients[3, i]
    c4 = coefficients[4, i]
    c5 = coefficients[5, i]
    f = ((((c0 * d + c1) * d + c2) * d + c3) * d + c4) * d + c5
    f1 = (((5.0 * c0 * d + 4.0 * c1) * d + 3.0 * c2) * d + 2.0 * c3) * d + c4
    f2 = ((20.0 * c0 * d + 12.0 * c1) * d + 6.0 * c2) * d + 2.0 * c3
    f3 = (60.0 * c0 * d + 24.0 * c1) * d + 6.0 * c2
    return f, f1, f2, f3


@numba.njit(cache=True)
def in_domain(breaks: np.ndarray, u: float) -> bool:
    """Whether ``u`` lies on the profile's defined range."""
    return breaks[0] <= u <= breaks[breaks.size - 1]
