"""Time of ``raildyn validate``: every case's wall time and real-time factor, and the
linearisation of the inertial-frame model (one 16 x 16 state matrix).

Writes ``benchmarks/results/validation.json``.

Usage: ``python benchmarks/bench_validation.py [--quick]`` (full by default; the issue's
budget is 10 minutes for the whole validation on this machine).
"""

from __future__ import annotations

import json
import platform
import sys
import tempfile
import time
from pathlib import Path

from raildyn.railway.vehicles import wheelset_in_bogie
from raildyn.studies import linear
from raildyn.validation.cases import FULL, QUICK
from raildyn.validation.report import write_report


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


def main() -> None:
    settings = QUICK if "--quick" in sys.argv else FULL
    lin = linearisation_time()
    print(f"state matrix (16 x 16, 64 rhs evaluations): {lin * 1e3:.1f} ms")
    with tempfile.TemporaryDirectory() as folder:
        payload = write_report(Path(folder), settings, progress=print)
    summary = payload["_cases"]
    print(f"validate ({settings.name}): {summary['total_wall_time_s']:.1f} s in total")
    out = Path(__file__).parent / "results" / "validation.json"
    record = {
        "machine": platform.node(),
        "python": platform.python_version(),
        "setting": settings.name,
        "linearisation_s": lin,
        "total_wall_time_s": summary["total_wall_time_s"],
        "cases": summary["cases"],
    }
    out.write_text(json.dumps(record, indent=2) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
