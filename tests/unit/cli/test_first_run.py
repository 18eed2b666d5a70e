"""Issue 12, item 4: a cold kernel cache is announced, and ``raildyn compile`` warms it."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

import raildyn.cli.compile_cmd as compile_cmd
import raildyn.kernel_cache as kernel_cache
from raildyn.cli import app

runner = CliRunner()
SRC = str(Path(__file__).resolve().parents[3] / "src")


def _python(code: str, cache_dir: Path) -> str:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache_dir), "PYTHONPATH": SRC}
    done = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    return done.stdout.strip()


def test_an_empty_cache_is_cold_and_a_compiled_kernel_is_cached(tmp_path):
    code = "from raildyn.kernel_cache import cache_is_cold; print(cache_is_cold())"
    assert _python(code, tmp_path / "empty") == "True"
    from raildyn.contact import geometry
    from raildyn.railway import reference_case as ref

    geometry.ContactGeometry(ref.reference_track(), ref.reference_wheelset_profiles()).solve(0.0)
    assert kernel_cache._cached(geometry._solve_rigid)  # compiled now, so on disk
    assert "_solve_rigid" not in kernel_cache.cold_kernels()


def test_cold_cache_says_compiling_before_the_run(monkeypatch):
    monkeypatch.setattr(kernel_cache, "cache_is_cold", lambda *a, **k: True)
    monkeypatch.setattr(kernel_cache, "warm_up", lambda report=None: 151.0)
    result = runner.invoke(app, ["compile"])
    assert result.exit_code == 0, result.output
    assert "compiling kernels (first run only, a few minutes)" in result.output
    assert "kernels ready in 151 s" in result.output


@pytest.mark.parametrize("command", ["demo", "run"])
def test_demo_and_run_check_the_cache_before_computing(command, monkeypatch, tmp_path):
    def announced():
        typer.echo("cache checked")
        raise typer.Exit(7)

    monkeypatch.setattr(f"raildyn.cli.{'demo' if command == 'demo' else 'dynamics'}_cmd"
                        ".ensure_compiled", announced)  # fmt: skip
    monkeypatch.setattr("raildyn.simulation.simulate", None)  # never reached
    args = ["demo", "--out", str(tmp_path)]
    if command == "run":
        scenario = (
            Path(__file__).resolve().parents[3] / "examples/scenarios/reference_15ms_kink.toml"
        )
        args = ["run", str(scenario), "--out", str(tmp_path), "--no-progress"]
    result = runner.invoke(app, args)
    assert result.exit_code == 7 and "cache checked" in result.output, result.output


def test_warm_cache_runs_no_warm_up(monkeypatch):
    monkeypatch.setattr(kernel_cache, "cache_is_cold", lambda *a, **k: False)
    monkeypatch.setattr(compile_cmd, "compile_kernels", lambda: pytest.fail("compiled again"))
    compile_cmd.ensure_compiled()
