"""MiniProf profile files: rails ``.ban`` and wheels ``.whl``.

Two variants are read (formulas.md §1.5, after CONTACT's ``read_miniprof.m``):

* the *regular* one: ``Key=Value`` header lines (``XYPoints=``, ``ColumnDef=X,Y``,
  ...), an empty line, then one point per row;
* the *old* one: a first line containing ``MINIPROF``, a few free header lines,
  an empty line, then rows ``x z 0``.

In both, ``"``, ``!`` and ``%`` start a comment that runs to the end of the
line (a data row switched off by a leading ``"`` is skipped), and commas,
tabs or blanks separate columns. ``ColumnDef`` names the columns: ``X`` is the
lateral and ``Y`` the vertical coordinate (default ``X,Y``, other letters are
ignored).

Orientation assumed (mm in the file)
    rail ``.ban``: X grows towards the gauge side, Y grows downwards from the
    top of the rail: ``u = -X / 1000``, ``f = -Y / 1000`` (checked: the 476
    active points of ``MBench_UIC60_v3.ban`` are the SIMPACK ``.prr`` points
    with the lateral coordinate mirrored);
    wheel ``.whl``: X is measured from the flange back towards the field side,
    Y is the increase of the radius (flange tip positive) above the tape-circle
    line: ``u = (X - 70) / 1000``, ``f = Y / 1000`` (70 mm from the flange back to
    the tape circle; checked on CONTACT's ``avg_wheel.whl``, whose tread falls
    1:20 through Y = 0 at X = 70 mm).

``XOffset``, ``YOffset`` and ``Tilt`` are kept in the metadata, not applied.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from raildyn.errors import ProfileError
from raildyn.profiles.io.points import kind_of, parse_number, profile_from_points
from raildyn.profiles.profile import Profile, ProfileKind

COMMENT_CHARACTERS = '"!%'
"""Characters that start a comment in MiniProf files."""

WHEEL_FLANGE_BACK_TO_TAPE_CIRCLE_MM = 70.0
"""Lateral distance (mm) from the flange back (X = 0) to the tape circle assumed for wheels."""

_COMMENT = re.compile("[" + re.escape(COMMENT_CHARACTERS) + "].*$")
_SPLIT = re.compile(r"[,\s]+")


def _strip(line: str) -> str:
    return _COMMENT.sub("", line).strip()


def parse_miniprof(path: Path, source: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict]:
    """X, Y (file units), line numbers and header of a MiniProf file."""
    try:
        text = path.read_text(encoding="latin-1")
    except OSError as exc:
        raise ProfileError(f"cannot read the file: {exc.strerror}", source) from None
    raw_lines = text.splitlines()
    if not any(line.strip() for line in raw_lines):
        raise ProfileError("the file is empty", source)
    old = "MINIPROF" in raw_lines[0].upper()
    header: dict = {"variant": "old" if old else "key=value", "header_lines": []}
    # The header ends at the first empty line; without one, at the first numeric row.
    start = next((i for i, line in enumerate(raw_lines) if not line.strip()), None)
    if start is None:
        start = next(
            (
                i
                for i, line in enumerate(raw_lines)
                if "=" not in line and _strip(line) and _is_row(_strip(line))
            ),
            len(raw_lines),
        )
    for line in raw_lines[:start]:
        key, sep, value = line.partition("=")
        if sep and not old:
            header[key.strip()] = _strip(value)
        elif line.strip():
            header["header_lines"].append(line.strip())
    columns = [c.strip().upper() for c in header.get("ColumnDef", "X,Y").split(",")]
    if "X" not in columns or "Y" not in columns:
        raise ProfileError(f"ColumnDef={header.get('ColumnDef')!r} lacks X or Y", source)
    ix, iy = columns.index("X"), columns.index("Y")
    xs, ys, numbers = [], [], []
    inactive = 0
    for number, raw in enumerate(raw_lines[start:], start=start + 1):
        line = _strip(raw)
        if not line:
            if raw.strip():
                inactive += 1  # a row switched off by a comment character
            continue
        fields = [f for f in _SPLIT.split(line) if f]
        if len(fields) <= max(ix, iy):
            raise ProfileError(
                f"expected at least {max(ix, iy) + 1} columns ({','.join(columns)}), "
                f"found {line!r}",
                source,
                number,
            )
        xs.append(parse_number(fields[ix], source, number, "X"))
        ys.append(parse_number(fields[iy], source, number, "Y"))
        numbers.append(number)
    header["inactive_rows"] = inactive
    return np.array(xs), np.array(ys), np.array(numbers, dtype=int), header


def _is_row(line: str) -> bool:
    try:
        [float(f) for f in _SPLIT.split(line) if f]
    except ValueError:
        return False
    return True


def read_miniprof(
    path: str | Path,
    kind: ProfileKind | str | None = None,
    name: str | None = None,
    provenance: str = "",
    smoothing: float | None = None,
    flange_back_to_tape_circle_mm: float = WHEEL_FLANGE_BACK_TO_TAPE_CIRCLE_MM,
    **trim,
) -> Profile:
    """Read a MiniProf ``.ban`` (rail) or ``.whl`` (wheel) file.

    ``kind`` overrides the extension. See the module docstring for the axes
    assumed; a rail's highest point is moved to f = 0; a wheel keeps the
    file's vertical datum (the tape-circle line).
    """
    path = Path(path)
    source = str(path)
    kind = kind_of(path, kind)
    x, y, lines, header = parse_miniprof(path, source)
    metadata = {
        "format": "miniprof",
        "miniprof": {k: v for k, v in header.items() if k != "header_lines"},
        "miniprof_header_lines": header["header_lines"],
        "active_points": int(x.size),
    }
    if kind == ProfileKind.RAIL:
        lateral, height = -x, -y
    else:
        lateral, height = x - flange_back_to_tape_circle_mm, y
        metadata["flange_back_to_tape_circle"] = flange_back_to_tape_circle_mm / 1000.0
    return profile_from_points(
        lateral,
        height,
        lines,
        kind,
        source,
        name=name or path.stem,
        provenance=provenance or f"MiniProf file {path.name}",
        metadata=metadata,
        smoothing=smoothing,
        per_metre=1000.0,
        **trim,
    )
