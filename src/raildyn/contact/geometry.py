"""Rigid wheel/rail contact geometry: where a wheelset touches the two rails.

Method
------
The rails of a straight track are cylinders along ``x``: a rail point depends on
``x`` only through ``x`` itself, so the contact between a wheel (a surface of
revolution) and a rail reduces to a plane problem in the track's ``y``-``z``
plane once the wheel is replaced by its *contact locus*, the line on the wheel
surface where the wheel normal has no ``x`` component (a rail normal never has
one, and at a contact the two normals are parallel).

* For the wheel point of surface parameters ``(phi, u)`` of
  :mod:`raildyn.contact.layout` and a wheelset orientation ``A = R_z(yaw) R_x(roll)``
  the locus condition ``n_x = 0`` reads (outward body normal
  ``N = [sigma sin(phi), -f'(u), -sigma cos(phi)]``)::

      cos(yaw) sin(phi) - sin(yaw) sin(roll) cos(phi) + sigma sin(yaw) cos(roll) f'(u) = 0

  solved in closed form for the ``phi`` nearest the bottom of the wheel. At zero
  yaw ``phi = 0`` and the locus is the wheel's lowest generator, the profile
  curve itself; with yaw the contact point moves along ``x`` by
  ``X = r sin(phi) cos(yaw) - ...`` (largest at the flange, where ``|f'|`` is
  large). This is the exact treatment of yaw for a straight, cylindrical rail
  (the "contact locus" approach, as in Wang's method); no small-angle
  approximation is made in the final solve.
* On each side the locus is projected onto the ``y``-``z`` plane and the
  *vertical* gap ``g = Z_wheel - Z_rail`` at equal ``y`` is examined. A sampled
  scan (every ``sample_step`` of the wheel profile, rail heights interpolated in
  a table of the fixed rail) finds every local minimum; each candidate is
  refined by a bracketed root search (Illinois regula falsi) of the equal-slope
  condition ``dZ_wheel/dy = dZ_rail/dy`` with the exact spline kernels. The
  lowest refined minimum is the contact point; the next one, if its gap exceeds
  the lowest by less than ``second_point_gap``, is the second point of a
  two-point contact (typically the flange).
* Rigid contact of both wheels (:meth:`ContactGeometry.solve`): at given lateral
  shift and yaw, the lowest gaps ``m_left(roll)`` and ``m_right(roll)`` at
  ``z = 0`` depend on roll only; ``m_left - m_right`` (increasing with roll
  except on flanges steeper than ``atan(2 l0 / r0)``, see docs/geometry.md)
  is driven to zero by a safeguarded Newton iteration whose derivative comes
  from the envelope theorem (``dm/droll`` at the fixed contact point); then
  ``z = -m``.

Sign conventions
----------------
* ``lateral_shift`` ``y`` (m): wheelset centre towards the left (+y of the track).
* ``roll`` (rad): about the track ``x`` axis, positive lifts the left wheel.
* ``yaw`` (rad): about ``z``, positive turns the wheelset's nose to the left.
* ``contact_angle`` (rad): angle of the common tangent plane to the track's
  ``y`` axis, positive when the rail normal (pointing into the wheel) leans
  towards the track centre, on both sides: a coned tread gives ``+gamma`` on
  both wheels, flange contact about +70 degrees.
* curvatures (1/m): positive where the body is convex at the point (Hertz
  convention): wheel rolling direction ``cos(alpha)/r`` (Meusnier, ``alpha`` the
  profile slope to the axle), wheel lateral ``-f''/(1 + f'^2)^(3/2)`` (negative
  in the flange root), rail longitudinal 0, rail lateral ``-f''/(1 + f'^2)^(3/2)``.
  The wheel's principal directions are its circumferential and meridian
  directions (they turn with the yaw angle).
* ``wheel_angle`` ``phi`` (rad) is measured in the non-spinning wheelset frame
  ``R_z(yaw) R_x(roll)``; a spinning body frame subtracts its pitch angle.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from raildyn.contact.layout import Track, WheelsetProfiles, check_wheelset_fits
from raildyn.conventions import SIDES, Side, lateral_sign
from raildyn.errors import ContactError, ParameterError
from raildyn.profiles.kernels import evaluate

DEFAULT_SAMPLE_STEP = 2.5e-4
"""Spacing (m) of the wheel samples of the scan for local gap minima."""

DEFAULT_SECOND_POINT_GAP = 1.0e-4
"""Gap (m) under which a second local minimum counts as a second contact point:
0.1 mm, the order of the elastic approach of a loaded wheel, so that such a point
would carry load in an elastic contact."""

ROLL_LIMIT = 0.1
"""Largest roll (rad) the rigid-contact solve searches."""

# Layout of the result row of one contact point (kernel <-> Python).
_U_W, _PHI, _U_R, _X, _Y, _Z, _RADIUS, _ANGLE, _KWX, _KWY, _KRY, _GAP, _DMDROLL = range(13)
_NFIELD = 13
# Status codes of the kernels.
_OK = 0
_WHEEL_EDGE = 1
_RAIL_EDGE = 2
_NO_CONVERGENCE = 3
_NO_LOCUS = 4
_NO_OVERLAP = 5
_ROLL_NOT_FOUND = 6
_STATUS_TEXT = {
    _WHEEL_EDGE: "the lowest gap lies at the end of the wheel profile: the wheel profile does "
    "not cover the contact region (gauge too wide or too narrow for the wheels?)",
    _RAIL_EDGE: "the lowest gap lies at the end of the rail profile: the rail profile does not "
    "cover the contact region (gauge too wide or too narrow for the wheels?)",
    _NO_CONVERGENCE: "the search for the equal-slope point did not converge",
    _NO_LOCUS: "no wheel point has a normal square to the track axis (yaw too large for the "
    "profile slope)",
    _NO_OVERLAP: "no part of the wheel lies above the rail: the wheelset cannot touch this rail",
    _ROLL_NOT_FOUND: f"no roll within +-{ROLL_LIMIT} rad lets both wheels touch their rails",
}


# --------------------------------------------------------------------------------------
# numba kernels
# --------------------------------------------------------------------------------------
@numba.njit(cache=True)
def _rail_point(eta, rb, rc, lat_off, vert_off, cc, sc, u_guess):
    """Rail surface point at outward track coordinate ``eta`` (m).

    Solves ``lat_off + cc u - sc f(u) = eta`` (inclined rail, layout module) by
    Newton from ``u_guess``. Returns ``(u, Z, slope dZ/deta, f', f'', ok)``.
    """
    u = u_guess
    ok = False
    for _ in range(40):
        f, f1, _f2, _f3 = evaluate(rb, rc, u)
        step = (lat_off + cc * u - sc * f - eta) / (cc - sc * f1)
        u -= step
        if abs(step) < 1e-14:
            ok = True
            break
    f, f1, f2, _f3 = evaluate(rb, rc, u)
    z = vert_off + sc * u + cc * f
    slope = (sc + cc * f1) / (cc - sc * f1)
    if u < rb[0] or u > rb[rb.size - 1]:
        ok = False
    return u, z, slope, f1, f2, ok


@numba.njit(cache=True)
def _wheel_locus(u, sigma, y, z, cr, sr, cy, sy, tape, r0, wb, wc):
    """Contact-locus point of the wheel at profile coordinate ``u`` (m), exact.

    Returns ``(X, Y, Z, dY/du, dZ/du, phi, r, f', f'', ok)`` in the track frame.
    """
    f, f1, f2, _f3 = evaluate(wb, wc, u)
    r = r0 + f
    # n_x = 0 (module docstring): a sin(phi) + b cos(phi) = -c
    a = cy
    b = -sy * sr
    c = sigma * sy * cr * f1
    norm = np.sqrt(a * a + b * b)
    q = -c / norm
    if abs(q) >= 1.0:
        return 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, r, f1, f2, False
    beta = np.arctan2(b, a)
    phi = np.arcsin(q) - beta
    sf = np.sin(phi)
    cf = np.cos(phi)
    dphi = -sigma * sy * cr * f2 / (norm * np.cos(phi + beta))
    lat = sigma * (tape + u)
    inner = cr * lat + sr * r * cf
    x_pos = cy * r * sf - sy * inner
    y_pos = y + sy * r * sf + cy * inner
    z_pos = z + sr * lat - cr * r * cf
    dy_du = (
        sy * f1 * sf + cy * (cr * sigma + sr * f1 * cf) + (sy * r * cf - cy * sr * r * sf) * dphi
    )
    dz_du = sr * sigma - cr * f1 * cf + cr * r * sf * dphi
    return x_pos, y_pos, z_pos, dy_du, dz_du, phi, r, f1, f2, True


@numba.njit(cache=True)
def _slope_mismatch(u, sigma, y, z, cr, sr, cy, sy, tape, r0, wb, wc, rb, rc, lo, vo, cc, sc, ur):
    """Wheel minus rail slope ``dZ/deta`` at wheel coordinate ``u``; zero at a gap extremum."""
    _x_pos, y_pos, _z_pos, dy, dz, _phi, _r, _f1, _f2, ok = _wheel_locus(
        u, sigma, y, z, cr, sr, cy, sy, tape, r0, wb, wc
    )
    if not ok:
        return 0.0, ur, False
    ur, _zr, slope_r, _g1, _g2, okr = _rail_point(sigma * y_pos, rb, rc, lo, vo, cc, sc, ur)
    return dz / (sigma * dy) - slope_r, ur, ok and okr


@numba.njit(cache=True)
def _fill_point(out, u, sigma, y, z, cr, sr, cy, sy, tape, r0, wb, wc, rb, rc, lo, vo, cc, sc, ur):
    """Evaluate everything reported about the contact point at wheel coordinate ``u``."""
    x_pos, y_pos, z_pos, dy, dz, phi, r, f1, f2, ok = _wheel_locus(
        u, sigma, y, z, cr, sr, cy, sy, tape, r0, wb, wc
    )
    ur, zr, _slope_r, g1, g2, okr = _rail_point(sigma * y_pos, rb, rc, lo, vo, cc, sc, ur)
    out[_U_W] = u
    out[_PHI] = phi
    out[_U_R] = ur
    out[_X] = x_pos
    out[_Y] = y_pos
    out[_Z] = z_pos
    out[_RADIUS] = r
    slope = dz / (sigma * dy)
    out[_ANGLE] = np.arctan(slope)
    alpha = np.arctan(f1)
    out[_KWX] = np.cos(alpha) / r
    out[_KWY] = -f2 / (1.0 + f1 * f1) ** 1.5
    out[_KRY] = -g2 / (1.0 + g1 * g1) ** 1.5
    out[_GAP] = z_pos - zr
    # Envelope theorem: d(gap)/d(roll) at the fixed surface point, with
    # dZ/droll - (dZ/dY) dY/droll; the slope in track y is sigma * slope.
    lat = sigma * (tape + u)
    cf = np.cos(phi)
    dz_droll = cr * lat + sr * r * cf
    dy_droll = cy * (-sr * lat + cr * r * cf)
    out[_DMDROLL] = dz_droll - sigma * slope * dy_droll
    return ok and okr


@numba.njit(cache=True)
def _refine(i, ug, sigma, y, z, cr, sr, cy, sy, tape, r0, wb, wc, rb, rc, lo, vo, cc, sc, ur):
    """Equal-slope point near wheel sample ``i``: Illinois regula falsi on the bracket."""
    n = ug.size
    ia = max(i - 1, 0)
    ib = min(i + 1, n - 1)
    fa, ura, oka = _slope_mismatch(
        ug[ia], sigma, y, z, cr, sr, cy, sy, tape, r0, wb, wc, rb, rc, lo, vo, cc, sc, ur
    )
    fb, urb, okb = _slope_mismatch(
        ug[ib], sigma, y, z, cr, sr, cy, sy, tape, r0, wb, wc, rb, rc, lo, vo, cc, sc, ur
    )
    # Widen the bracket by a few samples if the sampled minimum is off by one.
    for _ in range(4):
        if fa <= 0.0 or ia == 0:
            break
        ia -= 1
        fa, ura, oka = _slope_mismatch(
            ug[ia], sigma, y, z, cr, sr, cy, sy, tape, r0, wb, wc, rb, rc, lo, vo, cc, sc, ura
        )
    for _ in range(4):
        if fb >= 0.0 or ib == n - 1:
            break
        ib += 1
        fb, urb, okb = _slope_mismatch(
            ug[ib], sigma, y, z, cr, sr, cy, sy, tape, r0, wb, wc, rb, rc, lo, vo, cc, sc, urb
        )
    if not (oka and okb) or fa > 0.0 or fb < 0.0:
        return ug[i], ur, False
    a = ug[ia]
    b = ug[ib]
    if fa == 0.0:
        return a, ura, True
    if fb == 0.0:
        return b, urb, True
    side_kept = 0
    urc = 0.5 * (ura + urb)
    for _ in range(200):
        c = (a * fb - b * fa) / (fb - fa)
        fc, urc, okc = _slope_mismatch(
            c, sigma, y, z, cr, sr, cy, sy, tape, r0, wb, wc, rb, rc, lo, vo, cc, sc, urc
        )
        if not okc:
            return c, urc, False
        if fc == 0.0 or b - a < 1e-13:
            return c, urc, True
        if fc < 0.0:
            a, fa = c, fc
            if side_kept == -1:
                fb *= 0.5
            side_kept = -1
        else:
            b, fb = c, fc
            if side_kept == 1:
                fa *= 0.5
            side_kept = 1
        if abs(fc) < 1e-13:
            return c, urc, True
    return 0.5 * (a + b), urc, False


@numba.njit(cache=True)
def sampled_gaps(
    gaps, guesses, sigma, y, z, cr, sr, cy, sy, tape, r0, ug, fg, f1g, eta_t, z_t, u_t
):
    """Vertical gaps (m) between every wheel sample and the rail under it, at one pose.

    Fills ``gaps[i]`` with ``Z_wheel - Z_rail`` at the wheel sample ``ug[i]`` (``inf``
    where the sample is not above the rail table) and ``guesses[i]`` with the rail
    coordinate under it. The wheel point is on the contact locus in its small-angle
    form (``phi ~ -c/a - b/a``, module docstring), exact enough to find the minima;
    a walking pointer interpolates the rail table ``(eta_t, z_t, u_t)`` linearly.
    """
    n = ug.size
    m = eta_t.size
    j = 0
    for i in range(n):
        r = r0 + fg[i]
        phi = -(sigma * sy * cr * f1g[i]) / cy + sy * sr / cy
        sf = phi
        cf = 1.0 - 0.5 * phi * phi
        lat = sigma * (tape + ug[i])
        inner = cr * lat + sr * r * cf
        eta = sigma * (y + sy * r * sf + cy * inner)
        zw = z + sr * lat - cr * r * cf
        if eta < eta_t[0] or eta > eta_t[m - 1]:
            gaps[i] = np.inf
            guesses[i] = 0.0
            continue
        while j > 0 and eta_t[j] > eta:
            j -= 1
        while j < m - 2 and eta_t[j + 1] < eta:
            j += 1
        w = (eta - eta_t[j]) / (eta_t[j + 1] - eta_t[j])
        gaps[i] = zw - (z_t[j] + w * (z_t[j + 1] - z_t[j]))
        guesses[i] = u_t[j] + w * (u_t[j + 1] - u_t[j])


@numba.njit(cache=True)
def deepest_overlap(
    gaps, guesses, sigma, y, z, roll, yaw, tape, r0, ug, fg, f1g, eta_t, z_t, u_t
):  # fmt: skip
    """Deepest overlap of a wheel with its rail over the whole profile pair, at one pose.

    The pose is that of :meth:`ContactGeometry.evaluate` (wheelset centre at
    lateral ``y`` and height ``z`` in m, ``A = R_z(yaw) R_x(roll)``); the side data
    are those of :func:`side_arrays` (rail table included). The vertical gap
    ``g_i`` of each wheel sample (:func:`sampled_gaps`) is turned into a depth
    normal to the rail surface, ``d_i = -g_i cos(delta_i)`` with ``delta_i`` the
    slope angle of the rail table there (first order in the depth: the distance of
    a point below a plane inclined by ``delta`` is its height below it times
    ``cos(delta)``).

    Returns
    -------
    tuple
        ``(depth, u_w, u_r)``: the largest depth (m; negative: the smallest
        clearance when nothing overlaps, ``-inf`` when no sample is above the rail)
        and the wheel and rail profile coordinates (m) where it is.
    """
    cr = np.cos(roll)
    sr = np.sin(roll)
    cy = np.cos(yaw)
    sy = np.sin(yaw)
    sampled_gaps(gaps, guesses, sigma, y, z, cr, sr, cy, sy, tape, r0, ug, fg, f1g, eta_t, z_t, u_t)
    m = eta_t.size
    best = -np.inf
    u_w = 0.0
    u_r = 0.0
    for i in range(ug.size):
        if gaps[i] == np.inf:
            continue
        # rail slope at the sample: the table segment whose u brackets the guess
        j = np.searchsorted(u_t, guesses[i])
        j = min(max(j, 1), m - 1)
        slope = (z_t[j] - z_t[j - 1]) / (eta_t[j] - eta_t[j - 1])
        depth = -gaps[i] / np.sqrt(1.0 + slope * slope)
        if depth > best:
            best = depth
            u_w = ug[i]
            u_r = guesses[i]
    return best, u_w, u_r


@numba.njit(cache=True)
def _side_contact(
    out, work, sigma, y, z, cr, sr, cy, sy, second_gap,
    tape, r0, wb, wc, ug, fg, f1g,
    rb, rc, lo, vo, cc, sc, eta_t, z_t, u_t,
):  # fmt: skip
    """Lowest-gap contact point (and second point) of one side at a wheelset pose.

    ``out`` has two rows of the point fields; ``out[1, _GAP]`` is ``inf`` when
    there is no second point. ``work`` (2 x samples) holds the sampled gaps and
    the rail coordinates under the samples. Returns a status code.
    """
    n = ug.size
    gaps = work[0]
    guesses = work[1]
    sampled_gaps(gaps, guesses, sigma, y, z, cr, sr, cy, sy, tape, r0, ug, fg, f1g, eta_t, z_t, u_t)
    best = -1
    for i in range(n):
        if gaps[i] < np.inf and (best < 0 or gaps[i] < gaps[best]):
            best = i
    if best < 0:
        return _NO_OVERLAP
    if best == 0 or best == n - 1:
        return _WHEEL_EDGE
    if gaps[best - 1] == np.inf or gaps[best + 1] == np.inf:
        return _RAIL_EDGE
    args = (sigma, y, z, cr, sr, cy, sy, tape, r0, wb, wc, rb, rc, lo, vo, cc, sc)
    # The rail inversion starts from the table value under the sample.
    ub, urb, ok = _refine(best, ug, *args, guesses[best])
    if not ok:
        return _NO_CONVERGENCE
    if not _fill_point(out[0], ub, *args, urb):
        return _NO_CONVERGENCE
    # Other local minima: refined, the lowest of all becomes the contact point
    # (the sampled gaps can misorder minima by the interpolation error) and the
    # next lowest within second_gap the second point.
    out[1, _GAP] = np.inf
    lowest = gaps[best]
    row = np.empty(_NFIELD)
    for i in range(1, n - 1):
        if i == best or gaps[i] == np.inf:
            continue
        if not (gaps[i] <= gaps[i - 1] and gaps[i] < gaps[i + 1]):
            continue
        if gaps[i] - lowest > 2.0 * second_gap + 1e-5:
            continue
        u2, ur2, ok2 = _refine(i, ug, *args, guesses[i])
        if not ok2 or abs(u2 - ub) < 1e-4 or abs(u2 - out[0, _U_W]) < 1e-4:
            continue
        if not _fill_point(row, u2, *args, ur2):
            continue
        if row[_GAP] < out[0, _GAP]:
            if out[0, _GAP] < out[1, _GAP]:
                out[1, :] = out[0, :]
            out[0, :] = row
        elif row[_GAP] < out[1, _GAP]:
            out[1, :] = row
    if out[1, _GAP] - out[0, _GAP] >= second_gap:
        out[1, _GAP] = np.inf
    return _OK


@numba.njit(cache=True)
def _pose_contact(out, gaps, y, z, roll, yaw, second_gap, sides):
    """Both sides at a given pose. ``out`` shape (2, 2, nfield), index 0 right, 1 left."""
    cr = np.cos(roll)
    sr = np.sin(roll)
    cy = np.cos(yaw)
    sy = np.sin(yaw)
    for k in range(2):
        s = sides[k]
        status = _side_contact(out[k], gaps[k], s[0], y, z, cr, sr, cy, sy, second_gap, *s[1:])
        if status != _OK:
            return k, status
    return -1, _OK


@numba.njit(cache=True)
def _solve_rigid(out, gaps, y, yaw, roll_guess, second_gap, sides):
    """Roll and height with both wheels touching. Returns ``(roll, z, side, status)``."""
    lo = -ROLL_LIMIT
    hi = ROLL_LIMIT
    roll = roll_guess
    for _ in range(60):
        side, status = _pose_contact(out, gaps, y, 0.0, roll, yaw, second_gap, sides)
        if status != _OK:
            return roll, 0.0, side, status
        h = out[1, 0, _GAP] - out[0, 0, _GAP]
        dh = out[1, 0, _DMDROLL] - out[0, 0, _DMDROLL]
        if abs(h) < 1e-13:
            z = -out[0, 0, _GAP]
            for k in range(2):
                for p in range(2):
                    out[k, p, _Z] += z
                    out[k, p, _GAP] += z
            return roll, z, -1, _OK
        if h > 0.0:
            hi = roll
        else:
            lo = roll
        step = roll - h / dh if dh > 0.0 else 0.5 * (lo + hi)
        if not (lo < step < hi):
            step = 0.5 * (lo + hi)
        if hi - lo < 1e-15:
            break
        roll = step
    return roll, 0.0, -1, _ROLL_NOT_FOUND


@numba.njit(cache=True)
def _sweep(results, rolls, heights, statuses, shifts, yaw, second_gap, sides, n_wheel):
    """Rigid contact at many shifts, each roll starting from the previous one."""
    gaps = np.empty((2, 2, n_wheel))
    out = np.empty((2, 2, _NFIELD))
    roll = 0.0
    for i in range(shifts.size):
        roll, z, side, status = _solve_rigid(out, gaps, shifts[i], yaw, roll, second_gap, sides)
        statuses[i, 0] = side
        statuses[i, 1] = status
        if status != _OK:
            return i
        results[i] = out
        rolls[i] = roll
        heights[i] = z
    return shifts.size


# --------------------------------------------------------------------------------------
# Python interface
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ContactPoint:
    """One wheel/rail contact point (rigid geometry).

    Attributes
    ----------
    side
        Which wheel/rail.
    wheel_lateral, wheel_angle
        Wheel surface parameters: profile coordinate ``u_w`` (m) and angle
        ``phi`` (rad, from the bottom, in the non-spinning wheelset frame).
    rail_lateral, rail_longitudinal
        Rail surface parameters ``u_r`` (m) and ``x`` (m).
    position
        Contact point on the wheel in the track frame ``(x, y, z)`` (m).
    rolling_radius
        Wheel radius at the point, ``r0 + f(u_w)`` (m).
    contact_angle
        Angle of the contact plane to the track's y axis (rad), positive leaning
        towards the track centre on both sides.
    wheel_curvature_rolling, wheel_curvature_lateral
        Principal curvatures of the wheel (1/m), convex positive.
    rail_curvature_rolling, rail_curvature_lateral
        Principal curvatures of the rail (1/m), convex positive.
    gap
        Vertical gap between wheel and rail at the point (m), zero when touching.
    """

    side: Side
    wheel_lateral: float
    wheel_angle: float
    rail_lateral: float
    rail_longitudinal: float
    position: tuple[float, float, float]
    rolling_radius: float
    contact_angle: float
    wheel_curvature_rolling: float
    wheel_curvature_lateral: float
    rail_curvature_rolling: float
    rail_curvature_lateral: float
    gap: float

    @property
    def rail_position(self) -> tuple[float, float, float]:
        """The rail point under the wheel point, track frame (m): ``gap`` below it."""
        x, y, z = self.position
        return (x, y, z - self.gap)

    @classmethod
    def _from_row(cls, side: Side, row: np.ndarray) -> ContactPoint:
        return cls(
            side=side,
            wheel_lateral=float(row[_U_W]),
            wheel_angle=float(row[_PHI]),
            rail_lateral=float(row[_U_R]),
            rail_longitudinal=float(row[_X]),
            position=(float(row[_X]), float(row[_Y]), float(row[_Z])),
            rolling_radius=float(row[_RADIUS]),
            contact_angle=float(row[_ANGLE]),
            wheel_curvature_rolling=float(row[_KWX]),
            wheel_curvature_lateral=float(row[_KWY]),
            rail_curvature_rolling=0.0,
            rail_curvature_lateral=float(row[_KRY]),
            gap=float(row[_GAP]),
        )


@dataclass(frozen=True)
class WheelRailContact:
    """The contact of one wheel: its lowest-gap point and, if any, a second one."""

    side: Side
    point: ContactPoint
    second: ContactPoint | None

    @property
    def two_point(self) -> bool:
        """Whether a second point lies within the second-point gap."""
        return self.second is not None


@dataclass(frozen=True)
class WheelsetContact:
    """Both contacts of a wheelset at one pose.

    Attributes
    ----------
    lateral_shift, vertical_position, roll, yaw
        Wheelset pose: track-frame ``y`` and ``z`` (m) of the wheelset centre
        (``z`` is close to the nominal radius at rest, the rail tops being at
        ``z = 0``), roll and yaw (rad).
    right, left
        The contacts of contact 1 (right) and 2 (left).
    """

    lateral_shift: float
    vertical_position: float
    roll: float
    yaw: float
    right: WheelRailContact
    left: WheelRailContact

    def contact(self, side: Side) -> WheelRailContact:
        """The contact on ``side``."""
        return self.left if side == Side.LEFT else self.right

    @property
    def rolling_radius_difference(self) -> float:
        """Δr = r_left - r_right (m), positive for a shift to the left."""
        return self.left.point.rolling_radius - self.right.point.rolling_radius

    @property
    def contact_angle_difference(self) -> float:
        """δ_left - δ_right (rad)."""
        return self.left.point.contact_angle - self.right.point.contact_angle

    @property
    def contact_distance(self) -> float:
        """Lateral distance between the two contact points (m)."""
        return self.left.point.position[1] - self.right.point.position[1]


@dataclass(frozen=True)
class ContactTable:
    """Rigid contact at a series of lateral shifts (arrays indexed by shift).

    Per-side arrays have shape ``(n, 2)``: column 0 right, column 1 left.
    Second-point arrays are NaN where there is no second point (documented
    absence, never a failed computation).
    """

    lateral_shift: np.ndarray
    yaw: float
    roll: np.ndarray
    vertical_position: np.ndarray
    wheel_lateral: np.ndarray
    rail_lateral: np.ndarray
    contact_y: np.ndarray
    contact_z: np.ndarray
    contact_x: np.ndarray
    rolling_radius: np.ndarray
    contact_angle: np.ndarray
    wheel_curvature_rolling: np.ndarray
    wheel_curvature_lateral: np.ndarray
    rail_curvature_lateral: np.ndarray
    second_gap: np.ndarray
    second_wheel_lateral: np.ndarray
    second_rail_lateral: np.ndarray
    second_contact_angle: np.ndarray

    @property
    def rolling_radius_difference(self) -> np.ndarray:
        """Δr = r_left - r_right (m) at each shift."""
        return self.rolling_radius[:, 1] - self.rolling_radius[:, 0]

    @property
    def contact_angle_difference(self) -> np.ndarray:
        """δ_left - δ_right (rad) at each shift."""
        return self.contact_angle[:, 1] - self.contact_angle[:, 0]

    @property
    def contact_distance(self) -> np.ndarray:
        """Lateral distance (m) between the contact points at each shift."""
        return self.contact_y[:, 1] - self.contact_y[:, 0]


def _side_arrays(track: Track, wheelset: WheelsetProfiles, side: Side, step: float) -> tuple:
    """Numba-ready data of one side: wheel samples, spline pieces and the rail table."""
    return side_arrays(
        wheelset.wheel_profile(side), track.rail_profile(side), track.placement(side),
        lateral_sign(side), wheelset.tape_circle_offset, wheelset.radius(side), step,
    )  # fmt: skip


def side_arrays(
    wheel, rail, placement, sigma: float, tape_circle_offset: float, radius: float, step: float
) -> tuple:
    """Numba-ready data of one wheel over its rail, for the kernels of this module.

    Parameters
    ----------
    wheel, rail
        Wheel and rail :class:`~raildyn.profiles.profile.Profile` (internal convention).
    placement
        The rail's :class:`~raildyn.contact.layout.RailPlacement`.
    sigma
        +1 left, -1 right.
    tape_circle_offset, radius
        Tape-circle offset from the wheelset centre plane and nominal radius (m).
    step
        Spacing (m) of the wheel samples (the rail table has half of it).

    Returns
    -------
    tuple
        ``(sigma, tape, r0, wb, wc, ug, fg, f1g, rb, rc, lateral_offset,
        vertical_offset, cos(cant), sin(cant), eta_t, z_t, u_t)``.
    """
    wb, wc = wheel.piecewise()
    rb, rc = rail.piecewise()
    lo, hi = wheel.domain
    n = max(int(np.ceil((hi - lo) / step)) + 1, 5)
    ug = np.linspace(lo, hi, n)
    fg = wheel(ug)
    f1g = wheel(ug, 1)
    # Rail table in the outward coordinate eta, over the longest stretch on which
    # eta increases with u (an overhanging flank is out of the wheels' reach).
    cc = float(np.cos(placement.cant_angle))
    sc = float(np.sin(placement.cant_angle))
    rlo, rhi = rail.domain
    ur = np.linspace(rlo, rhi, max(int(np.ceil((rhi - rlo) / (0.5 * step))) + 1, 5))
    fr = rail(ur)
    eta = placement.lateral_offset + cc * ur - sc * fr
    zr = placement.vertical_offset + sc * ur + cc * fr
    rising = np.diff(eta) > 0
    top = int(np.argmax(zr))
    start = top
    while start > 0 and rising[start - 1]:
        start -= 1
    stop = top
    while stop < rising.size and rising[stop]:
        stop += 1
    keep = slice(start, stop + 1)
    return (
        float(sigma),
        float(tape_circle_offset),
        float(radius),
        wb,
        wc,
        np.ascontiguousarray(ug),
        np.ascontiguousarray(fg),
        np.ascontiguousarray(f1g),
        rb,
        rc,
        float(placement.lateral_offset),
        float(placement.vertical_offset),
        cc,
        sc,
        np.ascontiguousarray(eta[keep]),
        np.ascontiguousarray(zr[keep]),
        np.ascontiguousarray(ur[keep]),
    )


class ContactGeometry:
    """Rigid contact geometry of one wheelset on one track.

    Parameters
    ----------
    track
        Rails, gauge and inclination.
    wheelset
        Wheel profiles, nominal radii and tape-circle positions.
    sample_step
        Spacing (m) of the wheel samples of the scan for gap minima.
    second_point_gap
        Gap (m) under which another local gap minimum is reported as a second
        contact point.
    """

    def __init__(
        self,
        track: Track,
        wheelset: WheelsetProfiles,
        sample_step: float = DEFAULT_SAMPLE_STEP,
        second_point_gap: float = DEFAULT_SECOND_POINT_GAP,
    ):
        if not (1e-6 <= sample_step <= 2e-3):
            raise ParameterError("sample_step", sample_step, "must lie in [1e-6, 2e-3] m")
        if not (0.0 <= second_point_gap < 0.01):
            raise ParameterError("second_point_gap", second_point_gap, "must lie in [0, 0.01) m")
        check_wheelset_fits(track, wheelset)
        self.track = track
        self.wheelset = wheelset
        self.sample_step = float(sample_step)
        self.second_point_gap = float(second_point_gap)
        self._sides = tuple(_side_arrays(track, wheelset, s, sample_step) for s in SIDES)
        self._n_wheel = max(s[5].size for s in self._sides)
        self._gaps = np.empty((2, 2, self._n_wheel))
        self._out = np.empty((2, 2, _NFIELD))

    # -- checks -----------------------------------------------------------------------
    @staticmethod
    def _finite(name: str, value: float) -> float:
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise ParameterError(name, value, "must be a number") from None
        if not np.isfinite(v):
            raise ParameterError(name, value, "must be finite")
        return v

    def _raise(self, y: float, side: int, status: int) -> None:
        where = SIDES[side].label if side >= 0 else "both sides"
        raise ContactError(
            f"contact at lateral shift {y * 1e3:.4g} mm, {where} wheel: {_STATUS_TEXT[status]}"
        )

    def _build(self, y, z, roll, yaw, out) -> WheelsetContact:
        sides = []
        for k, side in enumerate(SIDES):
            second = None
            if np.isfinite(out[k, 1, _GAP]):
                second = ContactPoint._from_row(side, out[k, 1])
            sides.append(WheelRailContact(side, ContactPoint._from_row(side, out[k, 0]), second))
        return WheelsetContact(float(y), float(z), float(roll), float(yaw), sides[0], sides[1])

    # -- evaluations ------------------------------------------------------------------
    def evaluate(
        self, lateral_shift: float, vertical_position: float, roll: float, yaw: float = 0.0
    ) -> WheelsetContact:
        """Lowest-gap points of both wheels at a given wheelset pose (gaps not zero).

        The pose is the wheelset centre ``(0, lateral_shift, vertical_position)``
        (m) and ``A = R_z(yaw) R_x(roll)`` (rad); ``vertical_position`` is measured
        like the track's z (0 at the top of rail), so a centred wheelset resting
        on the rails has ``vertical_position`` close to ``nominal_radius``.
        """
        y = self._finite("lateral_shift", lateral_shift)
        z = self._finite("vertical_position", vertical_position)
        r = self._finite("roll", roll)
        w = self._finite("yaw", yaw)
        side, status = _pose_contact(
            self._out, self._gaps, y, z, r, w, self.second_point_gap, self._sides
        )
        if status != _OK:
            self._raise(y, side, status)
        return self._build(y, z, r, w, self._out)

    def evaluate_raw(
        self, lateral_shift: float, vertical_position: float, roll: float, yaw: float = 0.0
    ) -> np.ndarray:
        """As :meth:`evaluate` but returns the raw array (2 sides x 2 points x fields).

        The hot path of the dynamics: no dataclasses, no argument checks. Raises
        :class:`ContactError` when the contact cannot be found.
        """
        side, status = _pose_contact(
            self._out, self._gaps, lateral_shift, vertical_position, roll, yaw,
            self.second_point_gap, self._sides,
        )  # fmt: skip
        if status != _OK:
            self._raise(lateral_shift, side, status)
        return self._out

    def solve(self, lateral_shift: float, yaw: float = 0.0, roll_guess: float = 0.0):
        """Rigid contact of both wheels at a lateral shift (m) and yaw (rad).

        Finds the roll and the vertical position of the wheelset centre at which
        both wheels touch their rails with zero gap; returns a
        :class:`WheelsetContact`. Raises :class:`ContactError` naming the shift
        and the side when the wheels cannot touch both rails.

        The roll is found by a safeguarded Newton iteration from ``roll_guess``
        (rad). On a flange steeper than ``atan(2 l0 / r0)`` (about 70 degrees on
        narrow gauge) the gap difference is not monotone in the roll and a
        second, partly climbed configuration can exist; the iteration finds the
        one nearest ``roll_guess`` (pass the roll of a neighbouring shift, as
        :meth:`sweep` does).
        """
        y = self._finite("lateral_shift", lateral_shift)
        w = self._finite("yaw", yaw)
        g = self._finite("roll_guess", roll_guess)
        roll, z, side, status = _solve_rigid(
            self._out, self._gaps, y, w, g, self.second_point_gap, self._sides
        )
        if status != _OK:
            self._raise(y, side, status)
        return self._build(y, z, roll, w, self._out)

    def sweep(self, lateral_shifts: np.ndarray, yaw: float = 0.0) -> ContactTable:
        """Rigid contact at each of ``lateral_shifts`` (m), returned as a :class:`ContactTable`.

        Where a steep flange allows several rigid configurations at one shift
        (a wheelset partly climbed onto its flange is also a geometric
        solution), the one reached continuously from the centred wheelset is
        the stable, lowest one: the shifts are therefore solved outwards from
        zero, each starting from the roll of its inner neighbour, and returned
        in the order given.
        """
        shifts = np.ascontiguousarray(np.asarray(lateral_shifts, dtype=float).ravel())
        if shifts.size == 0:
            raise ParameterError("lateral_shifts", lateral_shifts, "must not be empty")
        if not np.all(np.isfinite(shifts)):
            raise ParameterError("lateral_shifts", lateral_shifts, "must be finite")
        w = self._finite("yaw", yaw)
        n = shifts.size
        results = np.empty((n, 2, 2, _NFIELD))
        rolls = np.empty(n)
        heights = np.empty(n)
        order = np.argsort(shifts, kind="stable")
        ascending = shifts[order]
        split = int(np.searchsorted(ascending, 0.0))
        # Outwards from the centre: the non-negative shifts ascending, the
        # negative ones descending.
        for part in (order[split:], order[:split][::-1]):
            if part.size == 0:
                continue
            part_shifts = np.ascontiguousarray(shifts[part])
            part_results = np.empty((part.size, 2, 2, _NFIELD))
            part_rolls = np.empty(part.size)
            part_heights = np.empty(part.size)
            statuses = np.zeros((part.size, 2), dtype=np.int64)
            done = _sweep(
                part_results, part_rolls, part_heights, statuses, part_shifts, w,
                self.second_point_gap, self._sides, self._n_wheel,
            )  # fmt: skip
            if done < part.size:
                self._raise(part_shifts[done], int(statuses[done, 0]), int(statuses[done, 1]))
            results[part] = part_results
            rolls[part] = part_rolls
            heights[part] = part_heights
        second = results[:, :, 1, :]
        has_second = np.isfinite(second[:, :, _GAP])

        def second_field(k: int) -> np.ndarray:
            return np.where(has_second, second[:, :, k], np.nan)

        first = results[:, :, 0, :]
        return ContactTable(
            lateral_shift=shifts,
            yaw=w,
            roll=rolls,
            vertical_position=heights,
            wheel_lateral=first[:, :, _U_W].copy(),
            rail_lateral=first[:, :, _U_R].copy(),
            contact_y=first[:, :, _Y].copy(),
            contact_z=first[:, :, _Z].copy(),
            contact_x=first[:, :, _X].copy(),
            rolling_radius=first[:, :, _RADIUS].copy(),
            contact_angle=first[:, :, _ANGLE].copy(),
            wheel_curvature_rolling=first[:, :, _KWX].copy(),
            wheel_curvature_lateral=first[:, :, _KWY].copy(),
            rail_curvature_lateral=first[:, :, _KRY].copy(),
            second_gap=second_field(_GAP),
            second_wheel_lateral=second_field(_U_W),
            second_rail_lateral=second_field(_U_R),
            second_contact_angle=second_field(_ANGLE),
        )
