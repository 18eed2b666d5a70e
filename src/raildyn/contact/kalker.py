"""Kalker's creepage coefficients C11, C22, C23 of the linear theory of rolling contact.

Source: Kalker, *Three-dimensional elastic bodies in rolling contact*
(Kluwer, 1990), Table E.3, as transcribed in the CONTACT code
(github eve70a/CONTACT, ``src/m_hertz.f90``, subroutine ``linrol``; see
formulas.md sec. 2.1, including the typo warning: C23(a/b = 0.8, nu = 0.25) = 1.25).

Interpolation (the same as CONTACT's, so that CONTACT's flexibilities are reproduced)
    * ``g = min(a/b, b/a)``; one table for ``a <= b`` (``g = a/b``), one for
      ``a >= b`` (``g = b/a``), rows at ``g = 0.1, 0.2, ..., 1.0``;
    * linear in ``g`` between rows;
    * in Poisson's ratio by the quadratic in ``1/C`` through ``nu = 0, 0.25, 0.5``:
      ``1/C(nu) = 8 (nu - .25)(nu - .5)/C(0) - 16 nu (nu - .5)/C(.25) + 8 nu (nu - .25)/C(.5)``,
      exact at the three tabulated ratios;
    * outside the table (``g < 0.1``) Kalker's asymptotes for slender ellipses
      (formulas.md sec. 2.1). They do not join the table continuously: at
      ``g = 0.1`` the jump is a few per cent (as in CONTACT).

C33 (spin moment) is not provided: no public, citable copy of its table was
found (formulas.md flags the remembered values as unverified). Polach's
method and FASTSIM with three flexibilities do not need it.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from raildyn.errors import ParameterError

# Table E.3: [case, row, coefficient, nu] with case 0: a <= b (g = a/b), case 1: a >= b
# (g = b/a); rows g = 0.1 .. 1.0; coefficients C11, C22, C23; nu = 0, 0.25, 0.5.
_ROWS_A_LE_B = (
    (2.51, 3.31, 4.85, 2.51, 2.52, 2.53, 0.334, 0.473, 0.731),
    (2.59, 3.37, 4.81, 2.59, 2.63, 2.66, 0.483, 0.603, 0.809),
    (2.68, 3.44, 4.80, 2.68, 2.75, 2.81, 0.607, 0.715, 0.889),
    (2.78, 3.53, 4.82, 2.78, 2.88, 2.98, 0.720, 0.823, 0.977),
    (2.88, 3.62, 4.83, 2.88, 3.01, 3.14, 0.827, 0.929, 1.07),
    (2.98, 3.72, 4.91, 2.98, 3.14, 3.31, 0.930, 1.03, 1.18),
    (3.09, 3.81, 4.97, 3.09, 3.28, 3.48, 1.03, 1.14, 1.29),
    (3.19, 3.91, 5.05, 3.19, 3.41, 3.65, 1.13, 1.25, 1.40),
    (3.29, 4.01, 5.12, 3.29, 3.54, 3.82, 1.23, 1.36, 1.51),
    (3.40, 4.12, 5.20, 3.40, 3.67, 3.98, 1.33, 1.47, 1.63),
)
_ROWS_A_GE_B = (
    (10.7, 11.7, 12.9, 10.7, 12.8, 16.0, 12.2, 14.6, 18.0),
    (6.96, 7.78, 8.82, 6.96, 8.14, 9.79, 5.72, 6.63, 7.89),
    (5.57, 6.34, 7.34, 5.57, 6.40, 7.51, 3.79, 4.32, 5.01),
    (4.84, 5.57, 6.57, 4.84, 5.48, 6.31, 2.88, 3.24, 3.70),
    (4.37, 5.10, 6.11, 4.37, 4.90, 5.56, 2.35, 2.62, 2.96),
    (4.06, 4.78, 5.80, 4.06, 4.50, 5.04, 2.01, 2.23, 2.50),
    (3.82, 4.54, 5.58, 3.82, 4.21, 4.67, 1.76, 1.95, 2.18),
    (3.65, 4.36, 5.42, 3.65, 3.99, 4.39, 1.58, 1.75, 1.94),
    (3.51, 4.22, 5.30, 3.51, 3.81, 4.16, 1.44, 1.59, 1.77),
    (3.40, 4.12, 5.20, 3.40, 3.67, 3.98, 1.33, 1.47, 1.63),
)
KALKER_TABLE = np.array([_ROWS_A_LE_B, _ROWS_A_GE_B], dtype=np.float64).reshape(2, 10, 3, 3)
"""Kalker's Table E.3 as ``[case, row, coefficient, nu]`` (see module docstring)."""

TABLE_RATIOS = np.linspace(0.1, 1.0, 10)
"""``g`` of the table rows."""

TABLE_POISSON = (0.0, 0.25, 0.5)
"""Poisson's ratios of the table columns."""


@numba.njit(cache=True)
def _poisson_interpolation(c0: float, c25: float, c50: float, nu: float) -> float:
    """Quadratic interpolation of ``1/C`` through ``nu = 0, 0.25, 0.5`` (CONTACT ``linrol``)."""
    inverse = (
        8.0 * (nu - 0.25) * (nu - 0.5) / c0
        - 16.0 * nu * (nu - 0.5) / c25
        + 8.0 * nu * (nu - 0.25) / c50
    )
    return 1.0 / inverse


@numba.njit(cache=True)
def kalker_kernel(a_over_b: float, poisson_ratio: float) -> tuple:
    """``(C11, C22, C23)`` for ``a/b > 0`` and ``0 <= nu <= 0.5`` (plain floats, no checks)."""
    nu = poisson_ratio
    if a_over_b <= 1.0:
        case = 0
        g = a_over_b
    else:
        case = 1
        g = 1.0 / a_over_b
    if g < 0.1:
        if case == 0:
            c11 = math.pi**2 / (4.0 * (1.0 - nu))
            c22 = math.pi**2 / 4.0
            c23 = (
                math.pi
                * math.sqrt(g)
                / (3.0 * (1.0 - nu))
                * (1.0 + nu * (math.log(16.0 / g) - 5.0))
            )
        else:
            lam = math.log(16.0 / (g * g))
            lam_x = lam - 2.0 * nu
            c11 = 2.0 * math.pi / (lam_x * g) * (1.0 + (3.0 - math.log(4.0)) / lam_x)
            d = (1.0 - nu) * lam + 2.0 * nu
            c22 = 2.0 * math.pi / g * (1.0 + (1.0 - nu) * (3.0 - math.log(4.0)) / d) / d
            c23 = 2.0 * math.pi / (3.0 * g**1.5 * ((1.0 - nu) * lam - 2.0 + 4.0 * nu))
        return c11, c22, c23
    # Row below g and the linear weight; g = 1.0 falls on the last interval's end.
    position = 10.0 * g - 1.0
    row = min(int(position), 8)
    weight = position - row
    return (
        _table_value(case, row, weight, 0, nu),
        _table_value(case, row, weight, 1, nu),
        _table_value(case, row, weight, 2, nu),
    )


@numba.njit(cache=True)
def _table_value(case: int, row: int, weight: float, coefficient: int, nu: float) -> float:
    """One coefficient: linear in ``g`` between rows, then quadratic in ``1/C`` in ``nu``."""
    c0 = (1.0 - weight) * KALKER_TABLE[case, row, coefficient, 0] + weight * KALKER_TABLE[
        case, row + 1, coefficient, 0
    ]
    c25 = (1.0 - weight) * KALKER_TABLE[case, row, coefficient, 1] + weight * KALKER_TABLE[
        case, row + 1, coefficient, 1
    ]
    c50 = (1.0 - weight) * KALKER_TABLE[case, row, coefficient, 2] + weight * KALKER_TABLE[
        case, row + 1, coefficient, 2
    ]
    return _poisson_interpolation(c0, c25, c50, nu)


def kalker_coefficients(a_over_b: float, poisson_ratio: float = 0.3) -> tuple[float, float, float]:
    """Kalker's linear creepage coefficients ``(C11, C22, C23)`` (-).

    Parameters
    ----------
    a_over_b
        Ratio of the rolling-direction semi-axis to the lateral one (-), > 0.
    poisson_ratio
        Poisson's ratio (-), in [0, 0.5].

    Returns
    -------
    (C11, C22, C23)
        Dimensionless coefficients of Kalker's linear theory,
        ``Fx = G c^2 C11 xi_x``, ``Fy = G c^2 C22 xi_y + G c^3 C23 phi``,
        ``c = sqrt(a b)`` (signs in raildyn's convention, see docs/creep.md).

    Examples
    --------
    >>> [round(c, 3) for c in kalker_coefficients(1.0, 0.25)]
    [4.12, 3.67, 1.47]
    """
    ratio = _number("a_over_b", a_over_b)
    nu = _number("poisson_ratio", poisson_ratio)
    if ratio <= 0.0:
        raise ParameterError("a_over_b", a_over_b, "must be > 0")
    if not 0.0 <= nu <= 0.5:
        raise ParameterError("poisson_ratio", poisson_ratio, "must be in [0, 0.5]")
    c11, c22, c23 = kalker_kernel(ratio, nu)
    return float(c11), float(c22), float(c23)


def _number(name: str, value: float) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(name, value, "must be a number") from None
    if not math.isfinite(v):
        raise ParameterError(name, value, "must be finite")
    return v
