"""Time of ``raildyn validate``: every case's wall and CPU time and real-time factor, the
load of the machine, and the linearisation of the inertial-frame model (one 16 x 16 state
matrix).

Writes ``benchmarks/results/validation.json`` (with ``calibration_solve63_us``).

Usage: ``python benchmarks/bench_validation.py [--quick] [--workers N]`` (full by default;
``--workers 1`` runs the cases one after the other in this process, the default one
process per core, :mod:`raildyn.validation.parallel`; the issue's target is 60 s for the
whole full validation on this machine).
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

from _timing import calibration_solve63_us, write_results

from raildyn.railway.vehicles import wheelset_in_bogie
from raildyn.studies import linear
from raildyn.validation.cases import FULL, QUICK
from raildyn.validation.parallel import run_cases


def linearisation_time(repeat: int = 5) -> float:
    """Best wall time (s) of one state matrix at 15 m/s (model built once)."""
    model = wheelset_in_bogie(constant_speed=15.0)
    linear.linearise(model)  # warm-up (compilation)
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        linear.linearise(model)
        best = min(best, time.perf_counter() - start)
    return best


def _workers() -> int | None:
    if "--workers" not in sys.argv:
        return None
    return int(sys.argv[sys.argv.index("--workers") + 1])


def _row(case) -> dict:
    return {
        "name": case.name,
        "wall_time_s": case.wall_time,
        "cpu_time_s": case.cpu_time,
        "simulated_time_s": case.simulated_time,
        "real_time_factor": case.real_time_factor,
        "kernels_compiled": case.kernels_compiled,
        "error": case.error or None,
    }


def main() -> None:
    settings = QUICK if "--quick" in sys.argv else FULL
    workers = _workers()
    calibration = calibration_solve63_us()
    print(f"calibration: dense 63 x 63 numpy solve {calibration:.1f} us")
    lin = linearisation_time()
    print(f"state matrix (16 x 16, 64 rhs evaluations): {lin * 1e3:.1f} ms")
    load_before = os.getloadavg()[0]
    cpu, start = time.process_time(), time.perf_counter()
    with tempfile.TemporaryDirectory() as folder:
        cases = run_cases(Path(folder), settings, progress=print, workers=workers)
    total = time.perf_counter() - start
    print(f"validate ({settings.name}): {total:.1f} s in total")
    write_results(
        "validation",
        {
            "calibration_solve63_us": calibration,
            "setting": settings.name,
            "workers": workers or os.cpu_count(),
            "load_average_1min_before_after": [load_before, os.getloadavg()[0]],
            "main_process_cpu_s": time.process_time() - cpu,
            "linearisation_s": lin,
            "total_wall_time_s": total,
            "cases": [_row(c) for c in cases],
        },
    )


if __name__ == "__main__":
    main()
