"""Contact characteristics of a wheelset: Δr(y), equivalent conicity, Klingel wavelength.

* :func:`equivalent_conicity_en15302` — EN 15302 Annex B, integration of the
  kinematic (Klingel) motion of the wheelset over the Δr function.
* :func:`equivalent_conicity_regression` — slope of the least-squares line of
  Δr over ``[-amplitude, amplitude]``, halved.
* :func:`klingel_wavelength` — Klingel's wavelength of a coned wheelset.
* :func:`contact_jumps`, :func:`flange_contact_shift` — events of a
  :class:`~raildyn.contact.geometry.ContactTable`.

The Δr convention is that of :mod:`raildyn.contact.geometry`: ``Δr = r_left -
r_right`` as a function of the lateral shift ``y`` to the left, so that a coned
wheelset of taper ``tan(gamma)`` has ``Δr ≈ 2 tan(gamma) y``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq

from raildyn.errors import ParameterError, require_positive

#: Points of the cos-substituted quadrature of Annex B (midpoint rule in theta).
ANNEX_B_POINTS = 4000

#: Contact angle (rad) from which a contact counts as a flange contact (60 degrees:
#: beyond the flange root of the usual profiles, short of their 70-degree flank).
FLANGE_CONTACT_ANGLE = np.radians(60.0)

#: Smallest jump (m) of the wheel contact coordinate counted as a contact jump.
JUMP_MIN = 1.0e-3


def _checked_table(lateral_shift, rolling_radius_difference) -> tuple[np.ndarray, np.ndarray]:
    y = np.asarray(lateral_shift, dtype=float).ravel()
    dr = np.asarray(rolling_radius_difference, dtype=float).ravel()
    if y.size != dr.size or y.size < 4:
        raise ParameterError(
            "rolling_radius_difference",
            f"{dr.size} values at {y.size} shifts",
            "needs one value per shift and at least 4 shifts",
        )
    if not (np.all(np.isfinite(y)) and np.all(np.isfinite(dr))):
        raise ParameterError("rolling_radius_difference", "non-finite values", "must be finite")
    if np.any(np.diff(y) <= 0):
        raise ParameterError("lateral_shift", "not increasing", "must increase strictly")
    return y, dr


def _amplitudes(amplitudes) -> np.ndarray:
    a = np.atleast_1d(np.asarray(amplitudes, dtype=float))
    for value in a:
        require_positive("amplitude", value)
    return a


def equivalent_conicity_en15302(
    lateral_shift: np.ndarray,
    rolling_radius_difference: np.ndarray,
    amplitudes: float | Sequence[float],
) -> np.ndarray:
    """Equivalent conicity tan γe by EN 15302:2008 Annex B (Klingel integration).

    Parameters
    ----------
    lateral_shift
        Wheelset lateral shifts ``y`` (m), strictly increasing, spanning zero.
    rolling_radius_difference
        Δr(y) (m) at those shifts.
    amplitudes
        Amplitudes ``ŷ`` (m) of the kinematic oscillation.

    Returns
    -------
    numpy.ndarray
        tan γe (dimensionless), one per amplitude.

    Notes
    -----
    formulas.md §4.1: with ``S(y) = ∫ Δr dy`` the kinematic oscillation between
    ``y1 < y2``, ``y2 - y1 = 2 ŷ``, ``S(y1) = S(y2) = C`` has the wavelength of a
    cone of ``tan γe = π² / (∫_{y1}^{y2} dy / √(C - S(y)))²`` (r0 and the
    contact distance cancel). Δr is interpolated by a cubic spline with the exact
    antiderivative; ``y = y1 + (y2 - y1)(1 - cos θ)/2`` removes the
    end singularities, and the θ integral is a midpoint rule. An amplitude
    whose turning points are not inside the table raises
    :class:`~raildyn.errors.ParameterError`; where Δr vanishes on the whole
    swing the conicity is 0 (no restoring rolling-radius difference).
    """
    y, dr = _checked_table(lateral_shift, rolling_radius_difference)
    spline = CubicSpline(y, dr)
    antiderivative = spline.antiderivative()
    theta = (np.arange(ANNEX_B_POINTS) + 0.5) * (np.pi / ANNEX_B_POINTS)
    result = np.empty(0)
    for amplitude in _amplitudes(amplitudes):
        result = np.append(result, _annex_b_one(y, dr, antiderivative, amplitude, theta))
    return result


def _annex_b_one(y, dr, antiderivative, amplitude, theta) -> float:
    swing = 2.0 * amplitude
    lo, hi = y[0], y[-1]
    if swing > hi - lo:
        raise ParameterError(
            "amplitude", amplitude, f"the Δr table spans only {1e3 * (hi - lo):.3g} mm"
        )

    def imbalance(y1: float) -> float:
        return float(antiderivative(y1 + swing) - antiderivative(y1))

    # S is smallest where Δr changes sign; the turning points straddle it.
    first, last = lo, hi - swing
    a, b = imbalance(first), imbalance(last)
    if a > 0.0 or b < 0.0:
        raise ParameterError(
            "amplitude",
            amplitude,
            f"the turning points of a {1e3 * amplitude:.3g} mm oscillation lie outside the "
            f"Δr table ({1e3 * lo:.4g} to {1e3 * hi:.4g} mm)",
        )
    y1 = brentq(imbalance, first, last, xtol=1e-15)
    y2 = y1 + swing
    swing_points = (y >= y1) & (y <= y2)
    if np.all(np.abs(dr[swing_points]) < 1e-12):
        # Δr vanishes over the whole swing: no restoring rolling-radius
        # difference, an infinite wavelength, zero conicity.
        return 0.0
    level = float(antiderivative(y1))
    points = y1 + swing * (1.0 - np.cos(theta)) / 2.0
    # Where Δr vanishes on part of the swing (a dead band) C - S is zero to
    # rounding there; keep the quadrature finite (that part adds nothing real).
    depth = np.maximum(level - antiderivative(points), np.finfo(float).tiny)
    integral = np.sum(np.sin(theta) / np.sqrt(depth)) * (np.pi / theta.size) * swing / 2.0
    return float(np.pi**2 / integral**2)


def equivalent_conicity_regression(
    lateral_shift: np.ndarray,
    rolling_radius_difference: np.ndarray,
    amplitudes: float | Sequence[float],
) -> np.ndarray:
    """Equivalent conicity as half the least-squares slope of Δr over ``[-ŷ, ŷ]``.

    The linear-regression method (EN 15302 Annex C): fit ``Δr ≈ a + 2 tan γe y``
    to the table points with ``|y| <= ŷ`` (m). Needs at least 3 points per
    amplitude.
    """
    y, dr = _checked_table(lateral_shift, rolling_radius_difference)
    result = []
    for amplitude in _amplitudes(amplitudes):
        inside = np.abs(y) <= amplitude * (1.0 + 1e-12)
        if inside.sum() < 3 or y[0] > -amplitude * (1 - 1e-9) or y[-1] < amplitude * (1 - 1e-9):
            raise ParameterError(
                "amplitude", amplitude, "the Δr table does not cover [-amplitude, amplitude]"
            )
        slope = np.polyfit(y[inside], dr[inside], 1)[0]
        result.append(slope / 2.0)
    return np.asarray(result)


def klingel_wavelength(nominal_radius: float, half_contact_distance: float, conicity: float):
    """Klingel's kinematic wavelength λ = 2π √(r0 l0 / tan γ) (m).

    Parameters
    ----------
    nominal_radius
        Rolling radius of the centred wheelset r0 (m).
    half_contact_distance
        Half the lateral distance between the contact points l0 (m).
    conicity
        (Equivalent) conicity tan γ (dimensionless).
    """
    r0 = require_positive("nominal_radius", nominal_radius)
    l0 = require_positive("half_contact_distance", half_contact_distance)
    cone = require_positive("conicity", conicity)
    return 2.0 * np.pi * np.sqrt(r0 * l0 / cone)


def conicity_from_wavelength(nominal_radius: float, half_contact_distance: float, wavelength):
    """Conicity tan γ = 4π² r0 l0 / λ² of a Klingel wavelength λ (m)."""
    r0 = require_positive("nominal_radius", nominal_radius)
    l0 = require_positive("half_contact_distance", half_contact_distance)
    lam = require_positive("wavelength", wavelength)
    return 4.0 * np.pi**2 * r0 * l0 / lam**2


def contact_jumps(table, geometry=None, tolerance: float = 1e-7) -> list[float]:
    """Shifts (m) at which a contact point jumps along the wheel profile.

    A jump is a change of the wheel contact coordinate ``u_w`` by more than
    :data:`JUMP_MIN` between neighbouring shifts of ``table`` (a
    :class:`~raildyn.contact.geometry.ContactTable`) on either side. With
    ``geometry`` (the :class:`~raildyn.contact.geometry.ContactGeometry` that
    made the table), each candidate is bisected down to ``tolerance`` (m):
    a true jump keeps its size however close the shifts, a fast continuous
    motion does not and is dropped. Sorted, positive and negative shifts.
    """
    y = table.lateral_shift
    u = table.wheel_lateral
    jumps = []
    for i in range(y.size - 1):
        for k in range(2):
            if abs(u[i + 1, k] - u[i, k]) <= JUMP_MIN:
                continue
            if geometry is None:
                jumps.append(0.5 * (y[i] + y[i + 1]))
                continue
            where = _bisect_jump(geometry, table.yaw, y[i], y[i + 1], k, u[i, k], tolerance)
            if where is not None:
                jumps.append(where)
    return sorted(set(np.round(jumps, 10)))


def _bisect_jump(geometry, yaw, a, b, k, u_a, tolerance):
    from raildyn.conventions import SIDES

    side = SIDES[k]
    u_b = geometry.solve(b, yaw).contact(side).point.wheel_lateral
    while b - a > tolerance:
        mid = 0.5 * (a + b)
        u_mid = geometry.solve(mid, yaw).contact(side).point.wheel_lateral
        # Follow the half with the larger change of u.
        if abs(u_mid - u_a) >= abs(u_b - u_mid):
            b, u_b = mid, u_mid
        else:
            a, u_a = mid, u_mid
    if abs(u_b - u_a) > JUMP_MIN:
        return 0.5 * (a + b)
    return None


def flange_contact_shift(table, angle: float = FLANGE_CONTACT_ANGLE) -> float | None:
    """Smallest positive shift (m) at which the left wheel's contact angle reaches ``angle``.

    A shift to the left brings the left flange to its rail. The shift is
    interpolated linearly between the table's shifts; ``None`` when the table
    never reaches flange contact.
    """
    y = table.lateral_shift
    delta = table.contact_angle[:, 1]
    positive = y >= 0.0
    y, delta = y[positive], delta[positive]
    above = np.nonzero(delta >= angle)[0]
    if above.size == 0:
        return None
    i = int(above[0])
    if i == 0:
        return float(y[0])
    # A jump onto the flange happens between samples: take the later sample
    # unless the angle rises continuously through the threshold.
    w = (angle - delta[i - 1]) / (delta[i] - delta[i - 1])
    return float(y[i - 1] + w * (y[i] - y[i - 1]))
