"""The example scripts run (shortened) and write what they say."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def test_five_lines_example_runs(tmp_path):
    script = EXAMPLES / "five_lines.py"
    done = subprocess.run(
        [sys.executable, str(script), "0.3"], cwd=tmp_path, capture_output=True, text=True,
        timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "t = 0 .. 0.3 s" in done.stdout
    assert (tmp_path / "five_lines.png").stat().st_size > 1000


def test_heavy_braking_example_locks_the_wheel(tmp_path):
    from raildyn.scenarios.config import load_scenario_file
    from raildyn.scenarios.summaries import wheel_lock_summary
    from raildyn.simulation import run_scenario

    config = load_scenario_file(EXAMPLES / "scenarios" / "heavy_braking_mu01.toml")
    results = run_scenario(config, out=tmp_path, plots=False)
    lock = wheel_lock_summary(results, 2.0)
    assert lock is not None
    assert 0.25 < lock.time_to_lock < 0.5  # thesis: under 0.5 s with mu = 0.1
    assert lock.speed_at_lock > 20.0
    assert (tmp_path / "results.nc").is_file()
