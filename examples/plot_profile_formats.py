"""
Profiles from each file format
==============================

:func:`raildyn.profiles.io.read_profile` chooses the reader by the file's extension
and converts every format to the internal convention (SI units, ``u`` positive towards
the field side, ``f`` the height of a rail or the radius increase of a wheel):

* MiniProf ``.whl`` (wheel) and ``.ban`` (rail),
* SIMPACK ``.prw`` (wheel) and ``.prr`` (rail),
* plain two-column text (``.dat``, here an EN 15302 wheel in millimetres),
* raildyn's own CSV (what :func:`raildyn.profiles.io.write_profile` writes).

The files are the ones shipped with raildyn (``raildyn.profiles.library``, with their
provenance and licences).
"""

from importlib.resources import as_file, files

import matplotlib.pyplot as plt

from raildyn.profiles.io import read_profile

DATA = files("raildyn.profiles.library").joinpath("data")
FILES = [
    ("contact_mbench/avg_wheel_miniprof_example.whl", {}),
    ("contact_mbench/MBench_UIC60_v3.ban", {}),
    ("contact_mbench/MBench_S1002_v3.prw", {}),
    ("contact_mbench/MBench_UIC60_v3.prr", {}),
    ("en15302_uic519/SUIC519A.dat", {"kind": "wheel"}),
    ("derived/s1002_analytic_sampled.csv", {"kind": "wheel"}),
]

fig, axes = plt.subplots(3, 2, figsize=(8, 8), layout="constrained")
for ax, (relative, options) in zip(axes.flat, FILES, strict=True):
    with as_file(DATA.joinpath(*relative.split("/"))) as path:
        profile = read_profile(path, **options)
    lo, hi = profile.domain
    ax.plot(profile.lateral * 1e3, profile.height * 1e3, lw=1.0)
    ax.set_title(f"{path.name} ({profile.kind.value})", fontsize=9)
    ax.set_xlabel("u (mm, + field side)")
    ax.set_ylabel("f (mm)")
    ax.set_aspect("equal", adjustable="datalim")
    print(f"{path.name:32s} {profile.kind.value:5s} {profile.lateral.size:4d} points, "
          f"u from {lo * 1e3:.1f} to {hi * 1e3:.1f} mm")  # fmt: skip
