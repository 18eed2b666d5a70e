"""Speed of the TFR model: simulated time per wall-clock time (target: 50 x real time).

Runs the reference case (conical table, lambda = 0.054, Polach and Kalker linear)
at 15, 25 and 30 m/s for 10 s simulated after a 5 mm lateral kink, after one warm-up
run (numba compilation), and writes ``benchmarks/results/bench_tfr.json``.

Usage: ``python benchmarks/bench_tfr.py``
"""

from __future__ import annotations

import json
import platform
import time
from pathlib import Path

from raildyn.railway.irregularities import LateralRamp
from raildyn.tfr.creep_laws import creep_law
from raildyn.tfr.model import TFRModel
from raildyn.tfr.simulate import simulate_tfr
from raildyn.tfr.tables import conical_table

T_END = 10.0
REPEAT = 3


def run(model: TFRModel, speed: float) -> tuple[float, float, bool]:
    """Best wall time (s) of REPEAT runs, the simulated time (s) and whether it stopped
    early (an unstable run grows until the wheelset leaves the contact table)."""
    kink = LateralRamp(0.005, 20.0, 2.0)
    best = float("inf")
    for _ in range(REPEAT):
        start = time.perf_counter()
        results = simulate_tfr(model, speed, T_END, disturbance=kink, output_step=0.005)
        best = min(best, time.perf_counter() - start)
    return best, float(results.time[-1]), results.partial


def main() -> None:
    table = conical_table(0.054)
    figures = []
    for law in ("polach", "kalker_linear"):
        model = TFRModel(table, creep=creep_law(law))
        run(model, 15.0)  # warm-up: numba compilation and caches
        for speed in (15.0, 25.0, 30.0):
            wall, simulated, partial = run(model, speed)
            factor = simulated / wall
            figures.append(
                {
                    "creep_law": law,
                    "speed_m_s": speed,
                    "simulated_s": simulated,
                    "stopped_early": partial,
                    "wall_s": wall,
                    "real_time_factor": factor,
                }
            )
            early = " (unstable: left the table)" if partial else ""
            print(f"{law:14s} V = {speed:4.1f} m/s: {simulated:5.2f} s simulated in {wall:.3f} s "
                  f"-> {factor:6.1f} x real time{early}")  # fmt: skip
    out = Path(__file__).parent / "results" / "bench_tfr.json"
    payload = {
        "benchmark": "TFR wheelset-in-bogie model, solve_ivp LSODA rtol 1e-6, "
        "output every 5 ms (results re-evaluated at each output sample)",
        "target_real_time_factor": 50.0,
        "machine": platform.platform(),
        "python": platform.python_version(),
        "figures": figures,
    }
    out.write_text(json.dumps(payload, indent=2) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
