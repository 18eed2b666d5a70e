"""SIMPACK profile files: wheels ``.prw`` and rails ``.prr``.

Structure (formulas.md §1.5): ``header.begin ... header.end`` with
``type = 1`` (wheel) or ``0`` (rail); ``spline.begin ... spline.end`` with the
processing settings (``shift.y``, ``shift.z``, ``rotate``, ``bound.*``,
``mirror.y``, ``mirror.z``, ``inversion``, ``units.len.f``) and a
``point.begin ... point.end`` block of rows ``y z [weight]``. ``!`` starts a
comment.

Conversion (the processing steps in the order SIMPACK numbers them)
    1. ``point.dist.min`` is ignored (kept in the metadata);
    2. ``shift.y``, ``shift.z`` are added;
    3. ``rotate`` must be 0 (a rotation is refused rather than guessed);
    4. ``bound.y.min/max``, ``bound.z.min/max`` keep the points inside when
       min < max (SIMPACK's "off" is min > max);
    5. ``mirror.y = 1``: y -> -y; ``mirror.z = 1``: z -> -z;
    6. ``inversion`` reverses the order (the order does not matter here:
       points are sorted along y by the reader);
    7. lengths are divided by ``units.len.f`` (user units per metre; 1000 = mm).

Axes assumed after these steps: SIMPACK's profile y points outwards (field
side) and z points down, for wheels and rails alike, so ``u = y`` and, for a
wheel, ``f = z`` (the flange hangs down: the radius grows with z), for a rail
``f = -z``. Checked on the Manchester benchmark files: the ``.prw`` gives
S1002 (F(-69.6126 mm) = 13.4856 mm) and the ``.prr`` a UIC60 head whose gauge
face is at negative y. The weight column is ignored.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from raildyn.errors import ProfileError
from raildyn.profiles.io.points import kind_of, parse_number, profile_from_points
from raildyn.profiles.profile import Profile, ProfileKind

_SPLIT = re.compile(r"[,\s]+")
_BLOCKS = ("header", "spline", "point")


def parse_simpack(path: Path, source: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict]:
    """y, z (file units), line numbers, and the ``header`` and ``spline`` settings."""
    try:
        raw_lines = path.read_text(encoding="latin-1").splitlines()
    except OSError as exc:
        raise ProfileError(f"cannot read the file: {exc.strerror}", source) from None
    if not any(line.split("!", 1)[0].strip() for line in raw_lines):
        raise ProfileError("the file is empty", source)
    settings: dict = {"header": {}, "spline": {}}
    block = None
    ys, zs, numbers = [], [], []
    found_points = False
    for number, raw in enumerate(raw_lines, start=1):
        line = raw.split("!", 1)[0].strip()
        if not line:
            continue
        lowered = line.lower()
        if lowered.endswith(".begin") and lowered[:-6] in _BLOCKS:
            block = lowered[:-6]
            found_points = found_points or block == "point"
            continue
        if lowered.endswith(".end") and lowered[:-4] in _BLOCKS:
            block = "spline" if lowered[:-4] == "point" else None
            continue
        if block == "point":
            fields = [f for f in _SPLIT.split(line) if f]
            if len(fields) < 2:
                raise ProfileError(f"expected 'y z [weight]', found {line!r}", source, number)
            ys.append(parse_number(fields[0], source, number, "y"))
            zs.append(parse_number(fields[1], source, number, "z"))
            numbers.append(number)
        elif block in settings:
            key, sep, value = line.partition("=")
            if not sep:
                raise ProfileError(f"expected 'key = value', found {line!r}", source, number)
            settings[block][key.strip()] = value.strip().strip("'")
        else:
            raise ProfileError(f"text outside any block: {line!r}", source, number)
    if not found_points:
        raise ProfileError("no point.begin ... point.end block", source)
    return np.array(ys), np.array(zs), np.array(numbers, dtype=int), settings


def _setting(settings: dict, key: str, default: float, source: str) -> float:
    if key not in settings:
        return default
    return parse_number(settings[key], source, None, key)


def read_simpack(
    path: str | Path,
    kind: ProfileKind | str | None = None,
    name: str | None = None,
    provenance: str = "",
    smoothing: float | None = None,
    **trim,
) -> Profile:
    """Read a SIMPACK ``.prw`` / ``.prr`` profile (see the module docstring).

    ``kind`` defaults to the file's ``type`` (1 wheel, 0 rail), then the
    extension. A rail's highest point is moved to f = 0; a wheel keeps the
    file's datum (S1002 files: the tape circle).
    """
    path = Path(path)
    source = str(path)
    y, z, lines, settings = parse_simpack(path, source)
    spline = settings["spline"]
    file_type = settings["header"].get("type")
    from_file = None
    if file_type is not None:
        code = parse_number(file_type, source, None, "header type")
        if code not in (0.0, 1.0):
            raise ProfileError(f"header type = {file_type!r} must be 0 (rail) or 1 (wheel)", source)
        from_file = ProfileKind.WHEEL if code == 1.0 else ProfileKind.RAIL
    kind = kind_of(path, kind, from_file)

    y = y + _setting(spline, "shift.y", 0.0, source)
    z = z + _setting(spline, "shift.z", 0.0, source)
    if _setting(spline, "rotate", 0.0, source) != 0.0:
        raise ProfileError(
            f"rotate = {spline['rotate']} is not supported; rotate the points beforehand",
            source,
        )
    inside = np.ones(y.size, dtype=bool)
    for axis, values in (("y", y), ("z", z)):
        lo = _setting(spline, f"bound.{axis}.min", 1.0, source)
        hi = _setting(spline, f"bound.{axis}.max", 0.0, source)
        if lo < hi:
            inside &= (values >= lo) & (values <= hi)
    y, z, lines = y[inside], z[inside], lines[inside]
    if _setting(spline, "mirror.y", 0.0, source) == 1.0:
        y = -y
    if _setting(spline, "mirror.z", 0.0, source) == 1.0:
        z = -z
    if _setting(spline, "inversion", 0.0, source) == 1.0:
        y, z, lines = y[::-1], z[::-1], lines[::-1]
    factor = _setting(spline, "units.len.f", 1.0, source)
    if factor <= 0.0:
        raise ProfileError(f"units.len.f = {factor!r} must be > 0", source)
    height = z if kind == ProfileKind.WHEEL else -z
    metadata = {"format": "simpack", "simpack": dict(spline), "units_len_f": factor}
    if kind == ProfileKind.WHEEL:
        metadata["flange_back_to_tape_circle"] = 0.070
    return profile_from_points(
        y,
        height,
        lines,
        kind,
        source,
        name=name or path.stem,
        provenance=provenance or f"SIMPACK file {path.name}",
        metadata=metadata,
        smoothing=smoothing,
        per_metre=factor,
        **trim,
    )
