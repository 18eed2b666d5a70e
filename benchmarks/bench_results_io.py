"""Time the results writers and metrics on a run-sized dataset; print and save the figures.

A 60 s run written every 1 ms (60 001 output times, every catalogue variable) is built from
synthetic signals, then written to netCDF and CSV (atomically) and read back; the oscillation
metrics are timed on the wheelset lateral displacement. Figures go to
``benchmarks/results/results_io.json``.

Run: ``python benchmarks/bench_results_io.py``
"""

from __future__ import annotations

import json
import platform
import tempfile
import time
from pathlib import Path

import numpy as np

from raildyn.results import VARIABLES, Results, metrics


def synthetic_results(n: int) -> Results:
    t = np.linspace(0.0, 60.0, n)
    arrays = {}
    for k, var in enumerate(VARIABLES):
        if var.name == "distance":
            continue
        base = 0.005 * np.exp(-0.3 * t) * np.sin(2 * np.pi * 1.13 * t + k)
        arrays[var.name] = np.column_stack((base, -base)) if var.per_contact else base
    arrays["forward_speed"] = np.full(n, 15.0)
    return Results.from_arrays(t, arrays, model="synthetic", scenario="benchmark")


def best_of(function, repeats: int = 3) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    n = 60_001
    figures: dict[str, float | int | str] = {"output_times": n, "python": platform.python_version()}
    figures["build_s"] = best_of(lambda: synthetic_results(n))
    results = synthetic_results(n)
    with tempfile.TemporaryDirectory() as folder:
        nc, csv = Path(folder) / "run.nc", Path(folder) / "run.csv"
        figures["write_netcdf_s"] = best_of(lambda: results.to_netcdf(nc))
        figures["read_netcdf_s"] = best_of(lambda: Results.from_netcdf(nc))
        figures["write_csv_s"] = best_of(lambda: results.to_csv(csv))
        figures["netcdf_MB"] = nc.stat().st_size / 1e6
        figures["csv_MB"] = csv.stat().st_size / 1e6
    y = results.series("wheelset lateral displacement")
    figures["oscillation_metrics_s"] = best_of(
        lambda: metrics.oscillation_metrics(results.time, y, results.distance)
    )
    figures["phase_lag_s"] = best_of(
        lambda: metrics.phase_lag(
            results.time, y, results.series("bogie frame lateral displacement")
        )
    )
    for key, value in figures.items():
        print(f"{key:>24}: {value:.4g}" if isinstance(value, float) else f"{key:>24}: {value}")
    out = Path(__file__).resolve().parent / "results" / "results_io.json"
    out.write_text(json.dumps(figures, indent=2) + "\n")
    print(f"written {out}")


if __name__ == "__main__":
    main()
