"""Shared helpers of the benchmark scripts: timing and writing the figures.

Benchmarks print their figures and write them to ``benchmarks/results/<name>.json``;
they are never part of the pass/fail tests.
"""

from __future__ import annotations

import json
import os
import platform
import tempfile
import time
from pathlib import Path

RESULTS_DIR = Path(__file__).resolve().parent / "results"


def per_call(function, repeats: int, batches: int = 5) -> float:
    """Best of ``batches`` runs of ``repeats`` calls: seconds per call."""
    best = float("inf")
    for _ in range(batches):
        start = time.perf_counter()
        for _ in range(repeats):
            function()
        best = min(best, (time.perf_counter() - start) / repeats)
    return best


def kernel_cpu_us(kernel, states, repeats: int = 20, batches: int = 5) -> float:
    """CPU microseconds per call of ``kernel(t, y)`` over the ``(t, y)`` pairs of
    ``states``: best of ``batches`` batches of ``repeats`` sweeps, after one warm-up
    sweep (CPU time: the shared machine's other jobs do not count)."""
    for t, y in states:
        kernel(t, y)
    best = float("inf")
    for _ in range(batches):
        start = time.process_time()
        for _ in range(repeats):
            for t, y in states:
                kernel(t, y)
        best = min(best, (time.process_time() - start) / (repeats * len(states)))
    return best * 1e6


def write_results(name: str, figures: dict) -> Path:
    """Write ``figures`` (with the machine's description) atomically to ``results/<name>.json``.

    A benchmark that did not time :func:`calibration_solve63_us` itself gets it timed
    here, in the same run, so that every result file can be compared across machines.
    """
    RESULTS_DIR.mkdir(parents=True, exist_ok=True)
    if "calibration_solve63_us" not in figures:  # every result file carries the calibration
        figures = {"calibration_solve63_us": calibration_solve63_us(), **figures}
        print(f"calibration: dense 63 x 63 numpy solve {figures['calibration_solve63_us']:.1f} us")
    payload = {
        "machine": {"python": platform.python_version(), "processor": platform.processor()},
        **figures,
    }
    path = RESULTS_DIR / f"{name}.json"
    fd, tmp = tempfile.mkstemp(dir=RESULTS_DIR, prefix=f".{name}.", suffix=".json")
    with os.fdopen(fd, "w") as handle:
        handle.write(json.dumps(payload, indent=2, default=float) + "\n")
    os.replace(tmp, path)
    print(f"written {path}")
    return path


def calibration_solve63_us(repeats: int = 2000) -> float:
    """Microseconds of one dense 63 x 63 ``numpy.linalg.solve`` (one right side).

    The machine calibration printed and written by every benchmark: the shared machines
    vary several fold in speed from day to day, and figures divided by this one compare
    across machines (63 is the size of the reference case's augmented system).
    """
    import numpy as np

    rng = np.random.default_rng(63)
    matrix = rng.standard_normal((63, 63)) + 63.0 * np.eye(63)
    right = rng.standard_normal(63)
    return 1e6 * per_call(lambda: np.linalg.solve(matrix, right), repeats)
