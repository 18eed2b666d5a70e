"""Geometric transforms of profiles: mirror, shift to a datum, incline, trim the steep ends.

Every transform works on the points of a profile and fits a new quintic spline
(:func:`raildyn.profiles.fitting.refit`, same smoothing as the original),
so the result is again a :class:`~raildyn.profiles.Profile` in the internal
convention of :mod:`raildyn.conventions`. The point-level helpers
(:func:`trim_to_function`, :func:`rail_top`, :func:`gauge_point`) are used by
the readers before a spline exists.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from raildyn.errors import ParameterError, ProfileError
from raildyn.profiles.fitting import refit
from raildyn.profiles.profile import Profile, ProfileKind

WHEEL_MAX_SLOPE = 5.0
"""Steepest slope ``|df/du|`` kept on a wheel (78.7 deg).

The flange back of a wheel is vertical and so cannot be a function ``f(u)``;
the profile ends where the slope first exceeds this value on the back of the
flange. Flange contact happens on the flank at 60-75 deg (slope 1.7-3.7), so
the flange tip and the whole flank are kept, and the contact never reaches the
part that is cut off.
"""

RAIL_MAX_SLOPE = 60.0
"""Steepest slope ``|df/du|`` kept on a rail (89 deg); beyond it the gauge face is cut."""

RAIL_MAX_DEPTH = 0.020
"""Depth (m) below the top of the head to which rail points are kept.

The gauge point lies 14 mm below the top (EN 13848-1) and must stay on the
profile after inclining it by 1:20; below 20 mm the head flank is never in
contact with a wheel.
"""

DEFAULT_GAUGE_DEPTH = 0.014
"""Depth (m) of the gauge point below the top of rail (EN 13848-1)."""


def _refit(profile: Profile, lateral: np.ndarray, height: np.ndarray, **changes) -> Profile:
    smoothing = profile.metadata.get("smoothing")
    return refit(profile, lateral, height, smoothing=smoothing, **changes)


def mirror(profile: Profile) -> Profile:
    """Mirror the profile about ``u = 0`` (``u -> -u``), e.g. to swap field and gauge side."""
    return _refit(profile, -profile.lateral[::-1], profile.height[::-1].copy())


def shift(profile: Profile, lateral: float = 0.0, height: float = 0.0) -> Profile:
    """Move the profile by ``lateral`` (m, along u) and ``height`` (m, along f)."""
    return _refit(profile, profile.lateral + float(lateral), profile.height + float(height))


def incline(profile: Profile, inclination: float) -> Profile:
    """Rotate a profile by ``atan(inclination)`` in the (u, f) plane about its origin.

    The rotation is the one of :func:`raildyn.contact.layout.place_rail`:
    counter-clockwise in the (outward, up) plane, which for a rail tilts the
    crown towards the track centre (``inclination = 1/20`` gives a rail laid
    at 1 in 20); a negative value turns an inclined rail back. For a rail the
    result is shifted vertically so that its new highest point is at ``f = 0``.
    ``metadata["inclination"]`` is updated (slopes add to first order; the
    angles add exactly and the stored slope is ``tan`` of their sum).

    Parts that the rotation makes steeper than the kind's slope limit
    (:data:`WHEEL_MAX_SLOPE`, :data:`RAIL_MAX_SLOPE`; e.g. a 1:20 rail flank
    inclined 1:20 is vertical) are cut off (:func:`trim_to_function`).
    """
    angle = float(np.arctan(inclination))
    c, s = np.cos(angle), np.sin(angle)
    u = c * profile.lateral - s * profile.height
    f = s * profile.lateral + c * profile.height
    keep, _ = trim_to_function(u, f, profile.kind, profile.name, max_depth=None)
    u, f = u[keep], f[keep]
    if profile.kind == ProfileKind.RAIL:
        f = f - f.max()
    before = float(np.arctan(profile.metadata.get("inclination", 0.0)))
    result = _refit(profile, u, f)
    result.metadata["inclination"] = float(np.tan(before + angle))
    return result


def rail_top(lateral: np.ndarray, height: np.ndarray) -> tuple[float, float]:
    """Lateral position (m) and height (m) of the highest point of rail points.

    Refined by a parabola through the highest point and its neighbours.
    """
    i = int(np.argmax(height))
    if 0 < i < height.size - 1:
        x = lateral[i - 1 : i + 2]
        y = height[i - 1 : i + 2]
        a, b, c = np.polyfit(x - x[1], y, 2)
        if a < 0.0:
            dx = -b / (2.0 * a)
            if abs(dx) <= max(x[2] - x[1], x[1] - x[0]):
                return float(x[1] + dx), float(c - b * b / (4.0 * a))
    return float(lateral[i]), float(height[i])


def gauge_point(profile: Profile, gauge_depth: float = DEFAULT_GAUGE_DEPTH) -> float:
    """Lateral coordinate u (m) of the gauge point of an (un-inclined) rail.

    The gauge point is the point of the gauge face (negative u) ``gauge_depth``
    below the top of the head (EN 13848-1, 14 mm). For an inclined track use
    :func:`raildyn.contact.layout.place_rail`, which measures it on the
    inclined head.

    Raises
    ------
    ProfileError
        The profile is not a rail, or does not reach that depth on the gauge side.
    """
    if profile.kind != ProfileKind.RAIL:
        raise ProfileError("the gauge point is defined for rails only", profile.name)
    lo, hi = profile.domain
    u = np.linspace(lo, hi, 4001)
    f = profile(u)
    top = int(np.argmax(f))
    level = f[top] - gauge_depth
    below = np.nonzero(f[:top] <= level)[0]
    if below.size == 0:
        raise ProfileError(
            f"the rail does not reach {gauge_depth * 1e3:.1f} mm below its top on the gauge "
            f"side (it ends {(f[top] - f[0]) * 1e3:.2f} mm below)",
            profile.name,
        )
    i = int(below[-1])
    return float(brentq(lambda x: float(profile(x)) - level, u[i], u[i + 1], xtol=1e-14))


def to_rail_datum(
    profile: Profile, lateral: str = "top", gauge_depth: float = DEFAULT_GAUGE_DEPTH
) -> Profile:
    """Shift a rail so that its top is at ``f = 0`` and u = 0 sits at a chosen datum.

    Parameters
    ----------
    lateral
        ``"top"``: u = 0 at the highest point (the crown centre of a symmetric
        head); ``"gauge_point"``: u = 0 at the gauge point ``gauge_depth`` below
        the top; ``"keep"``: only the vertical shift.
    """
    if profile.kind != ProfileKind.RAIL:
        raise ProfileError("to_rail_datum needs a rail profile", profile.name)
    u_top, f_top = rail_top(profile.lateral, profile.height)
    if lateral == "top":
        du = -u_top
    elif lateral == "gauge_point":
        du = -gauge_point(profile, gauge_depth)
    elif lateral == "keep":
        du = 0.0
    else:
        raise ParameterError("lateral", lateral, "must be 'top', 'gauge_point' or 'keep'")
    return shift(profile, du, -f_top)


def to_tape_circle(profile: Profile, flange_back_to_tape_circle: float = 0.070) -> Profile:
    """Shift a wheel so that u = 0 is the tape circle and ``f(0) = 0``.

    The flange back is taken as the smallest lateral coordinate of the points
    (the innermost point of the flange back face), which holds for points that
    include the back face; the tape circle lies ``flange_back_to_tape_circle``
    (m) towards the field side of it (70 mm for S1002 and EN 13715 profiles).
    """
    if profile.kind != ProfileKind.WHEEL:
        raise ProfileError("to_tape_circle needs a wheel profile", profile.name)
    u0 = float(profile.lateral[0]) + float(flange_back_to_tape_circle)
    f0 = float(np.interp(u0, profile.lateral, profile.height))
    result = shift(profile, -u0, -f0)
    result.metadata["flange_back_to_tape_circle"] = float(flange_back_to_tape_circle)
    return result


def trim_to_function(
    lateral: np.ndarray,
    height: np.ndarray,
    kind: ProfileKind | str,
    source: str,
    lines: np.ndarray | None = None,
    max_slope: float | None = None,
    max_depth: float | None = RAIL_MAX_DEPTH,
    per_metre: float = 1.0,
) -> tuple[np.ndarray, dict]:
    """Select the points that make the profile a function f(u): drop the steep ends.

    Starting from the tape circle (wheel: the point nearest u = 0) or the top
    (rail: the highest point), points are kept outwards on both sides while the
    chord to the next point rises by less than ``max_slope`` per unit of u (and,
    for a rail, while the point is less than ``max_depth`` below the top). The
    steep end found first (the flange back, a vertical field-side chamfer, the
    foot of the rail's gauge face) and everything beyond it is dropped. Exact
    repeats of a point are dropped.

    Parameters
    ----------
    lateral, height
        Points (m), internal convention, ordered along the profile.
    lines
        1-based file line of each point, for error messages.
    per_metre
        Units of ``lateral``, ``height`` and ``max_depth`` per metre (1000 for points
        still in mm): the messages and ``info`` give millimetres whatever the units.

    Returns
    -------
    keep, info
        Indices of the points kept (increasing), and a dict saying what was cut.

    Raises
    ------
    ProfileError
        A point goes backwards in u where the profile is not steep (a row out
        of order), naming ``source`` and the line.
    """
    kind = ProfileKind(kind)
    if max_slope is None:
        max_slope = WHEEL_MAX_SLOPE if kind == ProfileKind.WHEEL else RAIL_MAX_SLOPE
    n = lateral.size
    if kind == ProfileKind.WHEEL:
        anchor = int(np.argmin(np.abs(lateral)))
        depth_ok = np.ones(n, dtype=bool)
    else:
        anchor = int(np.argmax(height))
        if max_depth is None:
            depth_ok = np.ones(n, dtype=bool)
        else:
            depth_ok = height >= height[anchor] - max_depth
    keep = [anchor]
    duplicates = 0
    ends = {}
    for direction in (+1, -1):
        j = anchor
        last = anchor
        while 0 <= j + direction < n:
            k = j + direction
            du = (lateral[k] - lateral[last]) * direction
            df = height[k] - height[last]
            if du == 0.0 and df == 0.0:
                duplicates += 1
                j = k
                continue
            steep = abs(df) > max_slope * abs(du)
            if du <= 0.0 and not steep:
                line = int(lines[k]) if lines is not None else None
                where = "" if lines is not None else f"point {k}: "
                after = f" (line {int(lines[last])})" if lines is not None else ""
                to_mm = 1e3 / per_metre
                raise ProfileError(
                    f"{where}lateral coordinate {lateral[k] * to_mm:.6g} mm goes backwards "
                    f"after {lateral[last] * to_mm:.6g} mm{after} (points out of order)",
                    source,
                    line,
                )
            if steep or not depth_ok[k]:
                ends["field" if direction > 0 else "gauge_or_flange"] = float(lateral[last])
                break
            keep.append(k)
            last = k
            j = k
    keep_idx = np.array(sorted(keep))
    info = {
        "trimmed_points": int(n - keep_idx.size - duplicates),
        "dropped_duplicates": int(duplicates),
        "trimmed_at_mm": {side: round(u * 1e3 / per_metre, 6) for side, u in ends.items()},
    }
    return keep_idx, info
