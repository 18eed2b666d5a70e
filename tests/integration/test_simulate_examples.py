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
