"""Plain two-column profile files: text or CSV, lateral and vertical coordinate per row.

Columns are separated by commas, semicolons, tabs or spaces; lines starting
with ``#`` (after blanks) are comments, and a first line that is not numeric
is taken as a column header. Extra columns are ignored. The file carries no
orientation, so the caller says it (``units``, ``mirror_lateral``,
``height_down``); the defaults are raildyn's own CSV convention (mm, u
outwards, f up), which :func:`raildyn.profiles.io.write_csv` writes.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from raildyn.errors import ProfileError
from raildyn.profiles.io.points import kind_of, parse_number, profile_from_points
from raildyn.profiles.profile import Profile, ProfileKind

UNITS = {"mm": 1000.0, "m": 1.0}
"""Length units a plain file may use: file units per metre (values are divided by it)."""

_SPLIT = re.compile(r"[,;\s]+")


def read_columns(path: Path, source: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict]:
    """Numbers of the first two columns, their line numbers, and ``# key: value`` comments."""
    try:
        text = Path(path).read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise ProfileError(f"cannot read the file: {exc.strerror}", source) from None
    first, second, lines, header = [], [], [], {}
    seen_data = False
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            key, sep, value = line[1:].partition(":")
            if sep and key.strip().isidentifier():
                header[key.strip()] = value.strip()
            continue
        fields = [f for f in _SPLIT.split(line) if f]
        if len(fields) < 2:
            raise ProfileError(f"expected two columns, found {line!r}", source, number)
        if not seen_data and not _is_number(fields[0]):
            seen_data = True  # a column header such as "y_mm,z_mm"
            continue
        seen_data = True
        first.append(parse_number(fields[0], source, number, "lateral coordinate"))
        second.append(parse_number(fields[1], source, number, "vertical coordinate"))
        lines.append(number)
    return np.array(first), np.array(second), np.array(lines, dtype=int), header


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def read_plain(
    path: str | Path,
    kind: ProfileKind | str | None = None,
    units: str = "mm",
    mirror_lateral: bool = False,
    height_down: bool = False,
    name: str | None = None,
    provenance: str = "",
    smoothing: float | None = None,
    **trim,
) -> Profile:
    """Read a two-column text/CSV profile.

    Parameters
    ----------
    path
        The file.
    kind
        ``"wheel"`` or ``"rail"``; needed unless the file has a
        ``# kind: wheel`` comment (as raildyn's own CSV files do).
    units
        ``"mm"`` (default) or ``"m"`` for both columns.
    mirror_lateral
        The first column grows towards the gauge side / flange (internal
        ``u = -column``); default: it grows outwards (towards the field side).
    height_down
        The second column points down (internal ``f = -column``), as in the
        EN 15302 ``.dat`` wheel files (z = -F); default: it is raildyn's ``f``
        (wheel: increase of the radius, rail: height, up).

    Assumed: u = 0 and, for a wheel, f = 0 are the file's datum (the tape
    circle for a wheel, the head centre line for a rail); a rail is shifted
    vertically to put its highest point at f = 0.
    """
    path = Path(path)
    source = str(path)
    if units not in UNITS:
        raise ProfileError(f"units {units!r} must be one of {sorted(UNITS)}", source)
    first, second, lines, header = read_columns(path, source)
    kind = kind_of(path, kind or header.get("kind"))
    per_metre = UNITS[units]
    lateral = -first if mirror_lateral else first
    height = -second if height_down else second
    metadata = {"format": "plain", "units": units}
    if "flange_back_to_tape_circle_mm" in header:
        metadata["flange_back_to_tape_circle"] = (
            parse_number(header["flange_back_to_tape_circle_mm"], source, None, "header value")
            * 1e-3
        )
    if "inclination" in header:
        metadata["inclination"] = parse_number(header["inclination"], source, None, "inclination")
    return profile_from_points(
        lateral,
        height,
        lines,
        kind,
        source,
        name=name or header.get("name", path.stem),
        provenance=provenance or header.get("provenance", f"read from {path.name}"),
        metadata=metadata,
        smoothing=smoothing,
        per_metre=per_metre,
        **trim,
    )
