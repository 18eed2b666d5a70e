"""Reading and writing profile files.

:func:`read_profile` dispatches on the extension:

=====================  ============================================  =============
extension              format                                        kind
=====================  ============================================  =============
``.ban`` / ``.whl``    MiniProf (``Key=Value`` or old ``MINIPROF``)  rail / wheel
``.prr`` / ``.prw``    SIMPACK (header, spline, point blocks)        from ``type``
anything else          plain two columns (text, CSV, ``.dat``)       argument
=====================  ============================================  =============

Every reader converts to the internal convention (SI, u outwards, f up or
radius increase; :mod:`raildyn.conventions`) and says in its docstring what it
assumed about the file's axes.
"""

from __future__ import annotations

from pathlib import Path

from raildyn.errors import ProfileError
from raildyn.profiles.io.miniprof import read_miniprof
from raildyn.profiles.io.plain import read_plain
from raildyn.profiles.io.simpack import read_simpack
from raildyn.profiles.io.writers import write_csv, write_miniprof
from raildyn.profiles.profile import Profile, ProfileKind

READERS = {
    ".ban": read_miniprof,
    ".whl": read_miniprof,
    ".prr": read_simpack,
    ".prw": read_simpack,
}


def read_profile(path: str | Path, kind: ProfileKind | str | None = None, **options) -> Profile:
    """Read a profile file, choosing the reader by the extension.

    ``kind`` overrides what the file or extension says; ``options`` go to the
    reader (e.g. ``units``, ``mirror_lateral``, ``height_down`` for plain
    files, ``smoothing`` for all).

    Raises
    ------
    ProfileError
        The file does not exist or cannot be read as a profile (names the
        file and, where it can, the line).
    """
    path = Path(path)
    if not path.is_file():
        raise ProfileError("no such file", str(path))
    reader = READERS.get(path.suffix.lower(), read_plain)
    return reader(path, kind=kind, **options)


def write_profile(profile: Profile, path: str | Path) -> Path:
    """Write a profile by the extension: ``.ban``/``.whl`` MiniProf, otherwise raildyn CSV."""
    path = Path(path)
    if path.suffix.lower() in (".ban", ".whl"):
        expected = ".ban" if profile.kind == ProfileKind.RAIL else ".whl"
        if path.suffix.lower() != expected:
            raise ProfileError(
                f"a {profile.kind.value} profile goes into a {expected} file", str(path)
            )
        return write_miniprof(profile, path)
    return write_csv(profile, path)


__all__ = [
    "read_miniprof",
    "read_plain",
    "read_profile",
    "read_simpack",
    "write_csv",
    "write_miniprof",
    "write_profile",
]
