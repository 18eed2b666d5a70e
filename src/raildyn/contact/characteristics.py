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
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq

from raildyn.errors import ParameterError, require_positive

#: Points of the cos-substituted quadrature of Annex B (midpoint rule in theta).
ANNEX_B_POINTS = 4000

#: Contact angle (rad) from which a contact counts as a flange contact: 45 degrees,
#: half way between a tread (a few degrees) and the 70-degree flank of the usual
#: flanges, beyond the flange-root contacts of S1002 (under 30 degrees).
FLANGE_CONTACT_ANGLE = np.radians(45.0)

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
            # Bisect from the shift nearer the centre (the branch the table follows).
            inner, outer = (i, i + 1) if abs(y[i]) <= abs(y[i + 1]) else (i + 1, i)
            where = _bisect_jump(geometry, table.yaw, y[inner], y[outer], k, u[inner, k], tolerance)
            if where is not None:
                jumps.append(where)
    return sorted(set(np.round(jumps, 10)))


def _bisect_jump(geometry, yaw, a, b, k, u_a, tolerance):
    """Narrow a jump of side ``k`` between shifts ``a`` and ``b`` (``a`` the inner one)."""
    from raildyn.conventions import SIDES

    side = SIDES[k]
    inner = geometry.solve(a, yaw)
    roll = inner.roll
    u_b = geometry.solve(b, yaw, roll_guess=roll).contact(side).point.wheel_lateral
    while abs(b - a) > tolerance:
        mid = 0.5 * (a + b)
        contact = geometry.solve(mid, yaw, roll_guess=roll)
        u_mid = contact.contact(side).point.wheel_lateral
        # Follow the half with the larger change of u.
        if abs(u_mid - u_a) >= abs(u_b - u_mid):
            b, u_b = mid, u_mid
        else:
            a, u_a, roll = mid, u_mid, contact.roll
    if abs(u_b - u_a) > JUMP_MIN:
        return 0.5 * (a + b)
    return None


def flange_contact_shift(
    table, geometry=None, angle: float = FLANGE_CONTACT_ANGLE, tolerance: float = 1e-7
) -> float | None:
    """Smallest positive shift (m) at which the left wheel's contact angle reaches ``angle``.

    A shift to the left brings the left flange to its rail. Without
    ``geometry`` the shift is interpolated linearly between the table's
    shifts; with it, bisected to ``tolerance`` (m), which locates a jump onto
    the flange exactly. ``None`` when the table never reaches flange contact.
    """
    y = table.lateral_shift
    delta = table.contact_angle[:, 1]
    positive = y >= 0.0
    y, delta = y[positive], delta[positive]
    order = np.argsort(y)
    y, delta, roll = y[order], delta[order], table.roll[positive][order]
    above = np.nonzero(delta >= angle)[0]
    if above.size == 0:
        return None
    i = int(above[0])
    if i == 0:
        return float(y[0])
    if geometry is None:
        w = (angle - delta[i - 1]) / (delta[i] - delta[i - 1])
        return float(y[i - 1] + w * (y[i] - y[i - 1]))
    a, b, guess = y[i - 1], y[i], roll[i - 1]
    while b - a > tolerance:
        mid = 0.5 * (a + b)
        contact = geometry.solve(mid, table.yaw, roll_guess=guess)
        if contact.left.point.contact_angle >= angle:
            b = mid
        else:
            a, guess = mid, contact.roll
    return float(0.5 * (a + b))


DEFAULT_AMPLITUDES = tuple(0.5e-3 * k for k in range(1, 21))
"""Amplitudes (m) of the conicity table: 0.5 to 10 mm by 0.5 mm."""


@dataclass(frozen=True)
class Characteristics:
    """Contact characteristics of one wheelset on one track (all SI).

    Attributes
    ----------
    table
        Rigid contact at every shift (:class:`~raildyn.contact.geometry.ContactTable`).
    contact_distance
        Lateral distance (m) between the contact points of the centred wheelset.
    nominal_radius
        Mean rolling radius (m) of the centred wheelset.
    flange_contact_shift
        Smallest positive shift (m) with left contact angle >= 45 degrees, or ``None``.
    contact_jumps
        Shifts (m) at which a contact point jumps.
    amplitudes, conicity, conicity_regression
        Amplitudes (m) reachable in the table and tan γe by EN 15302 Annex B and
        by linear regression at each.
    """

    table: object
    contact_distance: float
    nominal_radius: float
    flange_contact_shift: float | None
    contact_jumps: list[float]
    amplitudes: np.ndarray
    conicity: np.ndarray
    conicity_regression: np.ndarray

    def conicity_at(self, amplitude: float) -> float:
        """tan γe (Annex B) at one of :attr:`amplitudes` (m)."""
        i = int(np.argmin(np.abs(self.amplitudes - amplitude)))
        if abs(self.amplitudes[i] - amplitude) > 1e-9:
            raise ParameterError("amplitude", amplitude, "not one of the computed amplitudes")
        return float(self.conicity[i])

    def klingel_wavelength(self, amplitude: float = 3e-3) -> float:
        """Klingel wavelength (m) with the conicity at ``amplitude`` (m)."""
        return klingel_wavelength(
            self.nominal_radius, 0.5 * self.contact_distance, self.conicity_at(amplitude)
        )


def characterise(
    geometry,
    max_shift: float = 12e-3,
    step: float = 1e-5,
    amplitudes: Sequence[float] = DEFAULT_AMPLITUDES,
) -> Characteristics:
    """Δr table, contact jumps, flange contact and conicity of a wheelset.

    Parameters
    ----------
    geometry
        A :class:`~raildyn.contact.geometry.ContactGeometry`.
    max_shift
        The table runs over ``[-max_shift, max_shift]`` (m).
    step
        Spacing of the shifts (m).
    amplitudes
        Conicity amplitudes (m); those whose oscillation leaves the table are
        left out of the result.
    """
    limit = require_positive("max_shift", max_shift)
    h = require_positive("step", step)
    count = round(limit / h)
    if count < 4:
        raise ParameterError("step", step, f"must be well below max_shift = {max_shift!r} m")
    shifts = np.linspace(-count * h, count * h, 2 * count + 1)
    table = geometry.sweep(shifts)
    centre = count
    delta_r = table.rolling_radius_difference
    kept, annex_b, regression = [], [], []
    for amplitude in amplitudes:
        try:
            value = equivalent_conicity_en15302(shifts, delta_r, amplitude)[0]
            linear = equivalent_conicity_regression(shifts, delta_r, amplitude)[0]
        except ParameterError:
            continue  # the oscillation leaves the table
        kept.append(amplitude)
        annex_b.append(value)
        regression.append(linear)
    return Characteristics(
        table=table,
        contact_distance=float(table.contact_distance[centre]),
        nominal_radius=float(np.mean(table.rolling_radius[centre])),
        flange_contact_shift=flange_contact_shift(table, geometry),
        contact_jumps=[float(j) for j in contact_jumps(table, geometry)],
        amplitudes=np.asarray(kept),
        conicity=np.asarray(annex_b),
        conicity_regression=np.asarray(regression),
    )
