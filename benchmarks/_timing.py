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


def write_results(name: str, figures: dict) -> Path:
    """Write ``figures`` (with the machine's description) atomically to ``results/<name>.json``."""
    RESULTS_DIR.mkdir(parents=True, exist_ok=True)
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
