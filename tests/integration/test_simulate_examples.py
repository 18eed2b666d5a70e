"""The example scripts run (shortened) and write what they say."""

from __future__ import annotations

from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


# examples/five_lines.py is the README's five lines: tests/integration/test_readme_five_lines.py
# checks that they are the same and runs them.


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
