"""The S1002 wheel from its analytic section definition (EN 13715 / UIC 510-2).

Section formulas and coefficients as collected in the project's
``formulas.md`` §1.1 (from public code crediting H. Netter, DLR
Oberpfaffenhofen, checked there against the Manchester benchmark points). The
definition is in millimetres: ``y`` from the tape circle, negative towards the
flange (the flange back is at y = -70), ``F(y)`` = increase of the rolling
radius. In raildyn's convention this is exactly ``u = y / 1000``,
``f = F(y) / 1000``.
"""

from __future__ import annotations

import numpy as np

from raildyn.profiles.fitting import fit_profile
from raildyn.profiles.profile import Profile
from raildyn.profiles.transforms import WHEEL_MAX_SLOPE

# Section boundaries (mm), from the field side (+60) to the flange back (-70).
_A_B = 32.15796
_B_C = -26.0
_C_D = -35.0
_D_E = -38.426669071
_E_F = -39.764473993
_F_G = -49.662510381
_G_H = -62.764705882
FLANGE_BACK_MM = -70.0
FIELD_END_MM = 60.0

_AA, _BA = 1.364323640, 0.066666667
_B = (
    0.0,
    -3.358537058e-02,
    1.565681624e-03,
    -2.810427944e-05,
    5.844240864e-08,
    -1.562379023e-08,
    5.309217349e-15,
    -5.957839843e-12,
    2.646656573e-13,
)
_C = (
    -4.320221063e03,
    -1.038384026e03,
    -1.065501873e02,
    -6.051367875,
    -2.054332446e-01,
    -4.169739389e-03,
    -4.687195829e-05,
    -2.252755540e-07,
)
_AD, _BD, _CD = 16.446, 13.0, 26.210665
_AE, _BE = 93.576667419, 2.747477419
_AF, _BF, _CF = 8.834924130, 20.0, 58.558326413
_AG, _BG, _CG = 16.0, 12.0, 55.0
_AH, _BH, _CH = 9.519259302, 20.5, 49.5


def _circle(y: np.ndarray, a: float, b: float, c: float, sign: float) -> np.ndarray:
    # F = a + sign * sqrt(b^2 - (y + c)^2); clip the root at the vertical tangent.
    return a + sign * np.sqrt(np.clip(b * b - (y + c) ** 2, 0.0, None))


def s1002_height(y_mm: np.ndarray | float) -> np.ndarray:
    """S1002 profile function F(y) (mm) at lateral positions ``y_mm`` (mm).

    Implements the eight sections A-H of EN 13715 (formulas.md §1.1):
    A tread bevel 1:15 (+60 to +32.158), B tread polynomial of degree 8,
    C flange-root polynomial of degree 7, D R13 flange root, E straight flank
    (about 70 deg), F R20, G R12 flange tip (centre y = -55, F = 28), H R20.5
    flange back, vertical at y = -70.

    Raises
    ------
    ValueError
        ``y_mm`` outside [-70, 60] mm.
    """
    y = np.asarray(y_mm, dtype=float)
    if np.any((y < FLANGE_BACK_MM) | (y > FIELD_END_MM)):
        raise ValueError(f"S1002 is defined for -70 <= y <= 60 mm, got {y_mm!r}")
    conditions = [
        y >= _A_B,
        (y >= _B_C) & (y < _A_B),
        (y >= _C_D) & (y < _B_C),
        (y >= _D_E) & (y < _C_D),
        (y >= _E_F) & (y < _D_E),
        (y >= _F_G) & (y < _E_F),
        (y >= _G_H) & (y < _F_G),
        y < _G_H,
    ]
    values = [
        _AA - _BA * y,
        np.polynomial.polynomial.polyval(y, _B),
        np.polynomial.polynomial.polyval(y, _C),
        _circle(y, _AD, _BD, _CD, -1.0),
        -_AE - _BE * y,
        _circle(y, _AF, _BF, _CF, +1.0),
        _circle(y, _AG, _BG, _CG, +1.0),
        _circle(y, _AH, _BH, _CH, +1.0),
    ]
    return np.select(conditions, values)


def _flange_back_cut_mm(max_slope: float) -> float:
    """y (mm) on the R20.5 flange back (section H) where the slope reaches ``max_slope``."""
    # dF/dy = -(y + CH) / sqrt(BH^2 - (y + CH)^2) = max_slope  ->  y + CH = -BH s / sqrt(1 + s^2)
    return -_CH - _BH * max_slope / np.sqrt(1.0 + max_slope**2)


def sample_by_arc_length(
    func, start: float, end: float, step: float, oversample: int = 50
) -> np.ndarray:
    """Abscissae in [start, end] evenly spaced along the arc length of ``func``.

    Steep parts (the flange flank) get as many points per unit length of
    profile as the tread, which a quintic interpolating spline needs there.
    """
    fine = np.linspace(start, end, int(oversample * (end - start) / step) + 2)
    length = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(fine), np.diff(func(fine))))])
    count = int(np.ceil(length[-1] / step)) + 1
    return np.interp(np.linspace(0.0, length[-1], count), length, fine)


def s1002(step: float = 0.1e-3, max_slope: float = WHEEL_MAX_SLOPE) -> Profile:
    """The S1002 wheel as a quintic spline interpolating its analytic definition.

    Sampled every ``step`` (m) of arc length from the flange back, where the
    slope reaches ``max_slope`` (y = -69.60 mm for 5), to the field-side end
    (y = +60 mm); interpolated (s = 0). Section B and C of the definition are
    only C1 at their joints (formulas.md §1.1), so the spline's curvature
    changes quickly there.
    """
    start = _flange_back_cut_mm(max_slope)
    y_mm = sample_by_arc_length(s1002_height, start, FIELD_END_MM, step * 1e3)
    return fit_profile(
        y_mm * 1e-3,
        s1002_height(y_mm) * 1e-3,
        kind="wheel",
        name="S1002",
        provenance=(
            "S1002 wheel (EN 13715 / UIC 510-2) from its analytic section definition "
            "(coefficients from public code credited to H. Netter, DLR; formulas.md §1.1); "
            f"sampled every {step * 1e3:g} mm of arc length and interpolated by a quintic "
            f"spline; the flange back is cut where the slope exceeds {max_slope:g}. "
            "The standard's numbers are facts, not a licensed work."
        ),
        metadata={
            "flange_back_to_tape_circle": 0.070,
            "domain_mm": (round(start, 4), FIELD_END_MM),
            "source": "analytic",
        },
        smoothing=0.0,
    )
