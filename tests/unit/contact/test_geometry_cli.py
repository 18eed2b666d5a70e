"""``raildyn geometry`` and ``raildyn demo``: files, keys and units."""

from __future__ import annotations

import csv
import json

import pytest
from typer.testing import CliRunner

from raildyn.cli import app

runner = CliRunner()


def test_geometry_reference_case_writes_all_outputs(tmp_path):
    result = runner.invoke(app, ["geometry", "--out", str(tmp_path), "--step", "0.05"])
    assert result.exit_code == 0, result.output
    for name in (
        "geometry.csv",
        "conicity.csv",
        "summary.json",
        "rolling_radius_difference.png",
        "contact_positions.png",
    ):
        assert (tmp_path / name).stat().st_size > 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["contact_distance_m"] == pytest.approx(1.137, abs=1e-3)
    assert summary["flange_contact_shift_m"] == pytest.approx(0.0095, abs=5e-4)
    assert {"2", "3", "4"} <= set(summary["conicity"])
    assert summary["conicity"]["3"] == pytest.approx(0.0533, abs=2e-4)
    assert len(summary["contact_jumps_m"]) == 2
    with open(tmp_path / "geometry.csv") as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == 481
    assert float(rows[240]["lateral_shift_mm"]) == 0.0
    assert all(name.endswith(("_mm", "_deg", "_mrad")) for name in rows[0])


def test_geometry_manchester_from_files_in_mm(tmp_path):
    result = runner.invoke(
        app,
        [
            "geometry", "--wheel", "MBench_S1002_v3", "--rail", "MBench_UIC60_v3",
            "--gauge", "1435", "--inclination", "0", "--back-to-back", "1360",
            "--nominal-radius", "460", "--max-shift", "10", "--step", "0.1",
            "--out", str(tmp_path),
        ],
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["gauge_m"] == 1.435
    assert summary["back_to_back_m"] == pytest.approx(1.360)
    assert summary["contact_distance_m"] == pytest.approx(1.507, abs=2e-3)


def test_geometry_bad_inclination_is_a_clear_error(tmp_path):
    result = runner.invoke(app, ["geometry", "--inclination", "steep", "--out", str(tmp_path)])
    assert result.exit_code == 1
    assert "--inclination" in result.output


def test_geometry_unknown_profile_is_a_clear_error(tmp_path):
    result = runner.invoke(app, ["geometry", "--wheel", "no_such_wheel", "--out", str(tmp_path)])
    assert result.exit_code == 1
    assert "no_such_wheel" in result.output


def test_demo_writes_profiles_and_geometry(tmp_path):
    # a short run (0.2 s, 3 m) keeps the test fast; the default 10 s takes ~11 s
    result = runner.invoke(
        app, ["demo", "--out", str(tmp_path / "demo"), "--t-end", "0.2", "--no-progress"]
    )
    assert result.exit_code == 0, result.output
    assert (tmp_path / "demo" / "dynamics" / "results.nc").is_file()
    assert (tmp_path / "demo" / "geometry" / "summary.json").is_file()
    assert list((tmp_path / "demo" / "profiles").glob("reference_wheel*.png"))
