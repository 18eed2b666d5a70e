"""Issue 12, item 6: ``raildyn --version`` and ``python -m raildyn``."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from typer.testing import CliRunner

import raildyn
from raildyn.cli import app

SRC = str(Path(__file__).resolve().parents[3] / "src")


def test_version_option():
    result = CliRunner().invoke(app, ["--version"])
    assert result.exit_code == 0
    assert result.output.strip() == f"raildyn {raildyn.__version__}"


def test_python_dash_m_raildyn():
    env = {**os.environ, "PYTHONPATH": SRC}
    done = subprocess.run(
        [sys.executable, "-m", "raildyn", "--version"],
        env=env, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == f"raildyn {raildyn.__version__}"
