"""Writing profiles: raildyn CSV and MiniProf (``Key=Value`` variant).

The points are written in millimetres with the shortest decimal text that,
read back by :mod:`raildyn.profiles.io` (which divides by 1000), gives the same
double: a profile read from a file, written and read again has bit-identical
points. (A profile whose points never came from a mm file may hold values no
mm text maps to exactly; those are written to the nearest, within 1 ulp.)
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from raildyn.errors import ProfileError
from raildyn.profiles.io.miniprof import WHEEL_FLANGE_BACK_TO_TAPE_CIRCLE_MM
from raildyn.profiles.profile import Profile, ProfileKind


def exact_text(value: float, to_file: Callable, from_file: Callable) -> str:
    """Decimal text ``t`` of the file number with ``from_file(float(t)) == value``.

    Starts from ``to_file(value)`` and tries its neighbouring doubles.
    """
    guess = float(to_file(value))
    candidate = guess
    for step in range(12):
        for sign in (1.0, -1.0):
            candidate = guess
            for _ in range(step):
                candidate = float(np.nextafter(candidate, sign * np.inf))
            if from_file(candidate) == value:
                return repr(candidate)
    return repr(guess)


def _column(values: np.ndarray, to_file: Callable, from_file: Callable) -> list[str]:
    return [exact_text(float(v), to_file, from_file) for v in values]


def _atomic_write(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        tmp.replace(path)
    except OSError as exc:
        raise ProfileError(f"cannot write the file: {exc.strerror}", str(path)) from None


def write_csv(profile: Profile, path: str | Path) -> Path:
    """Write ``profile`` as raildyn CSV: ``u_mm,f_mm`` in the internal convention.

    ``# key: value`` comment lines keep name, kind, provenance and the
    metadata :func:`raildyn.profiles.io.read_plain` reads back
    (``flange_back_to_tape_circle_mm``, ``inclination``).
    """
    path = Path(path)
    header = [
        f"# name: {profile.name}",
        f"# kind: {profile.kind.value}",
        "# provenance: " + " ".join(profile.provenance.split()),
        "# units: mm; u outwards (field side), f = wheel radius increase / rail height, up",
    ]
    meta = profile.metadata
    if "flange_back_to_tape_circle" in meta:
        header.append(
            f"# flange_back_to_tape_circle_mm: {meta['flange_back_to_tape_circle'] * 1e3!r}"
        )
    if "inclination" in meta:
        header.append(f"# inclination: {float(meta['inclination'])!r}")

    def to_mm(v):
        return v * 1000.0

    def from_mm(x):
        return x / 1000.0

    u = _column(profile.lateral, to_mm, from_mm)
    f = _column(profile.height, to_mm, from_mm)
    rows = [f"{a},{b}" for a, b in zip(u, f, strict=True)]
    _atomic_write(path, "\n".join([*header, "u_mm,f_mm", *rows]) + "\n")
    return path


def write_miniprof(profile: Profile, path: str | Path) -> Path:
    """Write ``profile`` as a MiniProf ``Key=Value`` file (``.ban`` rail, ``.whl`` wheel).

    Axes as :mod:`raildyn.profiles.io.miniprof` reads them: rail X towards the
    gauge side and Y down; wheel X from the flange back (the tape circle at
    70 mm) and Y the radius increase.
    """
    path = Path(path)
    if profile.kind == ProfileKind.RAIL:

        def x_to(v):
            return -v * 1000.0

        def x_from(x):
            return -x / 1000.0

        def y_to(v):
            return -v * 1000.0

        def y_from(y):
            return -y / 1000.0

    else:
        back = WHEEL_FLANGE_BACK_TO_TAPE_CIRCLE_MM

        def x_to(v):
            return v * 1000.0 + back

        def x_from(x):
            return (x - back) / 1000.0

        def y_to(v):
            return v * 1000.0

        def y_from(y):
            return y / 1000.0

    x = _column(profile.lateral, x_to, x_from)
    y = _column(profile.height, y_to, y_from)
    header = [
        f"Filename={path.name}",
        "ProgramName=raildyn",
        f"XYPoints={profile.lateral.size}",
        "XOffset=0.0000",
        "YOffset=0.0000",
        "ColumnDef=X,Y",
        "",
    ]
    rows = [f"{a},{b}" for a, b in zip(x, y, strict=True)]
    _atomic_write(path, "\n".join([*header, *rows]) + "\n")
    return path
