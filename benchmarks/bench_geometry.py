"""Timing of the rigid contact geometry (printed and written to benchmarks/results/geometry.json).

* the Δr table of 2001 shifts (-10 to 10 mm) of the Manchester pair (S1002 v3 on
  UIC60 v3, gauge 1435 mm, back-to-back 1360 mm, r0 = 460 mm): target < 2 s;
* one evaluation of both contacts at a given wheelset pose (``evaluate_raw``,
  the dynamics' hot path: scan, refinement and second points of both sides,
  called from Python): target < 50 us; the same with the result dataclasses
  (``evaluate``); the rigid solve for roll and height at a shift
  (``solve``), with and without yaw.
The reference pair is timed too. Compilation is excluded (numba cache warmed
first).

Run: ``python benchmarks/bench_geometry.py``. Not a test: the figures depend on the machine.
"""

from __future__ import annotations

import json
import platform
from pathlib import Path

import numpy as np
from _timing import per_call

from raildyn.contact.geometry import ContactGeometry
from raildyn.contact.layout import Track, WheelsetProfiles
from raildyn.profiles import library
from raildyn.railway.reference_case import reference_track, reference_wheelset_profiles

RESULTS = Path(__file__).resolve().parent / "results" / "geometry.json"


def manchester() -> ContactGeometry:
    track = Track(library.get("MBench_UIC60_v3"), gauge=1.435, inclination=0.0)
    wheelset = WheelsetProfiles.from_back_to_back(
        library.get("MBench_S1002_v3"), back_to_back=1.360, nominal_radius=0.460
    )
    return ContactGeometry(track, wheelset)


def time_pair(name: str, geometry: ContactGeometry) -> dict:
    shifts = np.linspace(-0.010, 0.010, 2001)
    geometry.sweep(shifts[:5])  # compile / load the cache
    sweep = per_call(lambda: geometry.sweep(shifts), 1)
    rest = geometry.solve(0.003)
    pose = (rest.lateral_shift, rest.vertical_position + 2e-5, rest.roll, 0.0)
    yawed = (rest.lateral_shift, rest.vertical_position, rest.roll, 0.005)
    figures = {
        "pair": name,
        "sweep_2001_shifts_s": sweep,
        "evaluate_raw_both_contacts_us": 1e6 * per_call(lambda: geometry.evaluate_raw(*pose), 2000),
        "evaluate_raw_yawed_us": 1e6 * per_call(lambda: geometry.evaluate_raw(*yawed), 2000),
        "evaluate_dataclasses_us": 1e6 * per_call(lambda: geometry.evaluate(*pose), 2000),
        "solve_rigid_us": 1e6 * per_call(lambda: geometry.solve(0.003), 2000),
        "solve_rigid_warm_us": 1e6
        * per_call(lambda: geometry.solve(0.003, roll_guess=rest.roll), 2000),
        "solve_rigid_yaw_us": 1e6 * per_call(lambda: geometry.solve(0.003, yaw=0.005), 2000),
        "wheel_samples_per_side": int(geometry._sides[0][5].size),
    }
    return figures


def main() -> None:
    results = {
        "machine": f"{platform.machine()} python {platform.python_version()}",
        "targets": {"sweep_2001_shifts_s": 2.0, "evaluate_raw_both_contacts_us": 50.0},
        "pairs": [
            time_pair("Manchester S1002/UIC60 1:40", manchester()),
            time_pair(
                "reference", ContactGeometry(reference_track(), reference_wheelset_profiles())
            ),
        ],
    }
    for figures in results["pairs"]:
        print(figures["pair"])
        for key, value in figures.items():
            if key != "pair":
                print(
                    f"  {key:34s} {value:10.3f}"
                    if isinstance(value, float)
                    else f"  {key:34s} {value}"
                )
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(results, indent=2) + "\n")
    print(f"written {RESULTS}")


if __name__ == "__main__":
    main()
