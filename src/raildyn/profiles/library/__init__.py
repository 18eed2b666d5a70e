"""Built-in wheel and rail profiles, each with its provenance.

>>> from raildyn.profiles import library
>>> wheel = library.get("S1002")
>>> library.names()[:3]
['60E1', 'MBench_S1002_v3', 'MBench_UIC60_v3']

Entries (see ``docs/profiles.md``):

* ``S1002``: the analytic EN 13715 section definition (formulas.md §1.1);
* ``60E1``: the UIC60 head from its arcs R300 / R80 / R13 and 1:20 flanks (§1.2);
* ``MBench_S1002_v3``, ``MBench_UIC60_v3``: the Manchester contact benchmark
  files of CONTACT (Apache-2.0); the rail is inclined 1:40 in the file and is
  kept so (``metadata["inclination"] = 1/40``: use a track inclination of 0);
* ``RUIC519A/B/H/I``, ``SUIC519A``: the EN 15302 reference profiles as
  distributed with A_WRCC (MIT); S-UIC519-A is inclined 1:20 in the file;
* ``reference_wheel``, ``reference_rail``: stand-ins for the reference case's
  Queensland Rail LW2 wheel and AS 60 kg/m rail, whose data are not public.

Profiles are built on first use and cached; treat them as read-only.
"""

from __future__ import annotations

from functools import lru_cache
from importlib.resources import as_file, files
from pathlib import Path

from raildyn.errors import ProfileError
from raildyn.profiles.io import read_plain, read_profile, read_simpack
from raildyn.profiles.library.generators import conical_wheel, rail_head_from_arcs
from raildyn.profiles.library.s1002 import s1002, s1002_height
from raildyn.profiles.profile import Profile

_CONTACT = (
    "from the CONTACT package of E. Vollebregt (github eve70a/CONTACT, examples/{file}), "
    "Apache-2.0; licence text in raildyn/profiles/library/data/contact_mbench/"
)
_WRCC = (
    "EN 15302 reference profile {label} as tabulated in github "
    "criogenox/A_WRCC-Wheel-Rail-Contact-Characterization (src/main/resources/wrchar/mvnver/"
    "data/{file}), MIT (the numbers come from EN 15302); licence text in "
    "raildyn/profiles/library/data/en15302_uic519/"
)

REFERENCE_WHEEL_PARAMETERS = {
    "taper": 1.0 / 20.0,
    "flange_angle_deg": 70.0,
    "flange_height": 0.028,
    "flange_thickness": 0.030,
    "thickness_height": 0.010,
    "root_radius": 0.014,
    "tip_radius": 0.012,
    "nominal_radius": 0.425,
    "flange_back_to_tape_circle": 0.070,
    "tread_end": 0.060,
}
"""Parameters of :func:`conical_wheel` for the LW2 stand-in (assumptions, see docs/profiles.md)."""


def _data(*parts: str):
    return files("raildyn.profiles.library").joinpath("data", *parts)


def _read(reader, relative: str, **options) -> Profile:
    with as_file(_data(*relative.split("/"))) as path:
        return reader(Path(path), **options)


def _mbench_wheel() -> Profile:
    return _read(
        read_simpack,
        "contact_mbench/MBench_S1002_v3.prw",
        name="MBench_S1002_v3",
        provenance="S1002 wheel of the Manchester contact benchmark v3, SIMPACK .prw (mm, "
        "mirror.y = 1), " + _CONTACT.format(file="MBench_S1002_v3.prw"),
    )


def _mbench_rail() -> Profile:
    profile = _read(
        read_simpack,
        "contact_mbench/MBench_UIC60_v3.prr",
        name="MBench_UIC60_v3",
        provenance="UIC60 rail of the Manchester contact benchmark v3, SIMPACK .prr, ALREADY "
        "INCLINED 1:40 towards the track centre (gauge face at negative u); origin at the "
        "highest point of the inclined head, so the head centre line is 7.5 mm towards the "
        "gauge side of u = 0; points deeper than 20 mm below the top cut off. "
        + _CONTACT.format(file="MBench_UIC60_v3.prr"),
    )
    profile.metadata["inclination"] = 1.0 / 40.0
    return profile


def _en15302_wheel(label: str) -> Profile:
    file = f"RUIC519{label}.dat"
    profile = _read(
        read_plain,
        f"en15302_uic519/{file}",
        kind="wheel",
        height_down=True,
        name=f"RUIC519{label}",
        provenance=f"wheel R-UIC519-{label}: "
        + _WRCC.format(label=f"R-UIC519-{label}", file=file)
        + "; file y from the tape circle (flange back at -70 mm), z down (z = -F)",
    )
    profile.metadata["flange_back_to_tape_circle"] = 0.070
    return profile


def _en15302_rail() -> Profile:
    profile = _read(
        read_plain,
        "en15302_uic519/SUIC519A.dat",
        kind="rail",
        name="SUIC519A",
        provenance="rail S-UIC519-A: "
        + _WRCC.format(label="S-UIC519-A", file="SUIC519A.dat")
        + "; file y towards the field side (gauge face at negative y), z up. The file's "
        "head is INCLINED 1:20 (rotated back by 1/20 it is symmetric about u = +2.6 mm); "
        "kept so: use a track inclination of 0",
    )
    profile.metadata["inclination"] = 1.0 / 20.0
    return profile


def _sixty_e1() -> Profile:
    return rail_head_from_arcs(
        name="60E1",
        provenance="60E1 (UIC60) rail head, not inclined: crown R300 to |u| = 10.228 mm, R80 "
        "to 26.0265 mm, R13 to the 1:20 flank (EN 13674-1 radii and extents as encoded in "
        "github rohrbecka/EN13674 P60E1.swift, centres from tangency; formulas.md §1.2), "
        "flanks to 20 mm below the top. Geometric facts only.",
    )


def _reference_wheel() -> Profile:
    return conical_wheel(
        **REFERENCE_WHEEL_PARAMETERS,
        name="reference_wheel",
        provenance="STAND-IN for the Queensland Rail LW2 wheel (new) of the reference case, "
        "whose data are not public: a 1:20 cone (exact from u = -27.8 mm to +60 mm) with a "
        "R14 flange root, a 70 deg flank, a R12 tip, flange height 28 mm above the tape "
        "circle and 30 mm thick 10 mm up from the tape circle, flange back 70 mm from it; "
        "r0 = 0.425 m. Dimensions assumed (narrow-gauge practice), not LW2 data: wheelset "
        "placement (back-to-back) and conicity are matched to the published 9.5 mm flange "
        "clearance and 1140 mm contact distance by the contact geometry, not here.",
    )


def _reference_rail() -> Profile:
    return rail_head_from_arcs(
        name="reference_rail",
        provenance="STAND-IN for the AS 60 kg/m rail of the reference case (AS 1085.1, data "
        "not public): the 60E1 head of tangent arcs R300/R80/R13 with 1:20 flanks (head "
        "72.0 mm wide at the end of R13; AS 60 is quoted 70 mm wide), not inclined: lay it "
        "at 1:20. The crown radii of AS 60 were not found; 60E1's are assumed.",
    )


_BUILDERS = {
    "S1002": s1002,
    "60E1": _sixty_e1,
    "MBench_S1002_v3": _mbench_wheel,
    "MBench_UIC60_v3": _mbench_rail,
    "RUIC519A": lambda: _en15302_wheel("A"),
    "RUIC519B": lambda: _en15302_wheel("B"),
    "RUIC519H": lambda: _en15302_wheel("H"),
    "RUIC519I": lambda: _en15302_wheel("I"),
    "SUIC519A": _en15302_rail,
    "reference_wheel": _reference_wheel,
    "reference_rail": _reference_rail,
}


def names() -> list[str]:
    """Names of the built-in profiles, sorted."""
    return sorted(_BUILDERS)


@lru_cache(maxsize=32)
def get(name: str) -> Profile:
    """The built-in profile ``name`` (built once, then cached).

    Raises
    ------
    ProfileError
        ``name`` is not a built-in profile (the message lists them).
    """
    builder = _BUILDERS.get(name)
    if builder is None:
        raise ProfileError(f"unknown built-in profile {name!r}; known: {', '.join(names())}")
    return builder()


def get_or_read(name_or_path: str | Path, **options) -> Profile:
    """A built-in profile by name, otherwise the profile file at that path."""
    if isinstance(name_or_path, str) and name_or_path in _BUILDERS:
        return get(name_or_path)
    path = Path(name_or_path)
    if not path.is_file():
        raise ProfileError(
            f"neither a built-in profile ({', '.join(names())}) nor an existing file",
            str(name_or_path),
        )
    return read_profile(path, **options)


__all__ = [
    "REFERENCE_WHEEL_PARAMETERS",
    "conical_wheel",
    "get",
    "get_or_read",
    "names",
    "rail_head_from_arcs",
    "read_profile",
    "s1002",
    "s1002_height",
]
