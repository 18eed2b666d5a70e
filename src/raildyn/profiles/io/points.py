"""From numbers read in a file to a :class:`~raildyn.profiles.Profile`.

Readers parse their format into file coordinates (lateral, vertical, file
units) with the line number of every point, convert them to the internal
convention (SI, u outwards, f up for rails / radius increase for wheels) and
hand them to :func:`profile_from_points`, which orders them, cuts the steep
ends that are not a function f(u) (:func:`raildyn.profiles.transforms.trim_to_function`),
puts a rail's top at f = 0 and fits the quintic spline.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from raildyn.errors import ProfileError
from raildyn.profiles.fitting import fit_profile
from raildyn.profiles.profile import Profile, ProfileKind
from raildyn.profiles.transforms import RAIL_MAX_DEPTH, trim_to_function

MIN_POINTS = 10
"""Fewest points a profile file must hold."""

PLAUSIBLE_WIDTH = {ProfileKind.WHEEL: (0.050, 0.250), ProfileKind.RAIL: (0.020, 0.150)}
"""Lateral extent (m) a profile read from a file may have, per kind, after the steep
ends are cut. Wheels: rims are 100 to 150 mm wide (EN 13262 and the narrow-gauge
wheel of the reference case, 125 mm), the running profile somewhat less; rails:
heads are 50 to 80 mm wide (60E1: 72 mm), down to 20 mm below the top. A profile
outside these bounds is almost always a unit slip (metres read as millimetres or
the other way round)."""

EXTENSION_KIND = {
    ".whl": ProfileKind.WHEEL,
    ".prw": ProfileKind.WHEEL,
    ".ban": ProfileKind.RAIL,
    ".prr": ProfileKind.RAIL,
}
"""Kind implied by a file extension (MiniProf and SIMPACK practice)."""


def parse_number(text: str, source: str, line: int | None, what: str) -> float:
    """``float(text)`` or a :class:`ProfileError` naming the file, line and text."""
    try:
        value = float(text)
    except ValueError:
        raise ProfileError(f"{what} {text!r} is not a number", source, line) from None
    if not np.isfinite(value):
        raise ProfileError(f"{what} is {text!r}; profile points must be finite", source, line)
    return value


def kind_of(path: Path, kind: ProfileKind | str | None, from_file=None) -> ProfileKind:
    """The profile kind: given, else from the file's own field, else from the extension."""
    if kind is not None:
        try:
            return ProfileKind(kind)
        except ValueError:
            raise ProfileError(f"kind {kind!r} must be 'wheel' or 'rail'", str(path)) from None
    if from_file is not None:
        return ProfileKind(from_file)
    found = EXTENSION_KIND.get(path.suffix.lower())
    if found is None:
        raise ProfileError(
            f"cannot tell a wheel from a rail by the extension {path.suffix!r}; "
            "pass kind='wheel' or kind='rail'",
            str(path),
        )
    return found


def profile_from_points(
    lateral: np.ndarray,
    height: np.ndarray,
    lines: np.ndarray,
    kind: ProfileKind,
    source: str,
    name: str,
    provenance: str,
    metadata: dict,
    smoothing: float | None = None,
    max_slope: float | None = None,
    max_depth: float | None = RAIL_MAX_DEPTH,
    per_metre: float = 1.0,
) -> Profile:
    """Order, trim and fit points read from ``source``.

    ``lateral`` and ``height`` are oriented as the internal convention but may
    still be in file units (``per_metre`` of them to the metre, 1000 for mm):
    the shift of a rail's top is done in file units and the division comes
    last, so that a value written as ``1000 * v`` reads back as ``v`` exactly.

    * points listed from the field side to the gauge side are reversed;
    * the steep ends are cut (:func:`~raildyn.profiles.transforms.trim_to_function`;
      wheel: flange back and any vertical field-side face; rail: below
      ``max_depth`` or steeper than ``max_slope``), and ``metadata["trim"]`` says
      what was cut;
    * a rail is shifted vertically so that its highest point is at f = 0
      (nothing is shifted when it already is, so a write-read round trip is exact);
      a wheel keeps the file's datum.

    Raises
    ------
    ProfileError
        Fewer than :data:`MIN_POINTS` points (before or after trimming) or
        points out of order, naming ``source`` (and the line).
    """
    lateral = np.asarray(lateral, dtype=float)
    height = np.asarray(height, dtype=float)
    lines = np.asarray(lines, dtype=int)
    if lateral.size == 0:
        raise ProfileError("no profile points found (empty file?)", source)
    if lateral.size < MIN_POINTS:
        raise ProfileError(
            f"a profile needs at least {MIN_POINTS} points, the file has {lateral.size}", source
        )
    if lateral[-1] < lateral[0]:
        lateral, height, lines = lateral[::-1], height[::-1], lines[::-1]
        metadata = {**metadata, "reversed": True}
    depth = None if max_depth is None else max_depth * per_metre
    keep, trim = trim_to_function(
        lateral, height, kind, source, lines=lines, max_slope=max_slope, max_depth=depth,
        per_metre=per_metre,
    )  # fmt: skip
    if keep.size < MIN_POINTS:
        raise ProfileError(
            f"only {keep.size} points are left after cutting the steep ends "
            f"(at least {MIN_POINTS} needed)",
            source,
        )
    lateral, height = lateral[keep], height[keep]
    if kind == ProfileKind.RAIL:
        top = height.max()
        if top != 0.0:
            height = height - top
            metadata = {**metadata, "top_shift": float(-top / per_metre)}
    if per_metre != 1.0:
        lateral, height = lateral / per_metre, height / per_metre
    check_extent(lateral, kind, source, per_metre)
    meta = {**metadata, "trim": trim, "file": source}
    return fit_profile(
        lateral,
        height,
        kind=kind,
        name=name,
        provenance=provenance,
        metadata=meta,
        smoothing=smoothing,
        source=source,
    )


def check_extent(lateral: np.ndarray, kind: ProfileKind, source: str, per_metre: float) -> None:
    """Raise :class:`ProfileError` if the profile's width is implausible for its kind.

    ``lateral`` in metres; ``per_metre`` says which unit the file was read in, so
    that the message can suggest the other one (:data:`PLAUSIBLE_WIDTH`).
    """
    low, high = PLAUSIBLE_WIDTH[ProfileKind(kind)]
    width = float(lateral.max() - lateral.min())
    if low <= width <= high:
        return
    read_as = {1000.0: "mm", 1.0: "m"}.get(per_metre, f"units of 1/{per_metre:g} m")
    other = "m" if read_as == "mm" else "mm"
    factor = per_metre if read_as == "mm" else 1.0 / 1000.0
    hint = ""
    if read_as == ("mm" if width < low else "m"):
        would = ""
        if low <= width * factor <= high:
            would = f"read in {other} it would be {width * factor * 1e3:.4g} mm wide; "
        hint = (
            f": {would}are the file's lengths in {other}? (units='{other}', on the "
            f"command line --units {other})"
        )
    raise ProfileError(
        f"the {ProfileKind(kind).value} profile is {width * 1e3:.4g} mm wide with its "
        f"lengths read in {read_as}, outside the {low * 1e3:g}-{high * 1e3:g} mm of a real "
        f"{ProfileKind(kind).value}{hint}",
        source,
    )
