"""``raildyn animate RESULTS.nc --out FILE``."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from raildyn.cli import app
from raildyn.results import Results

runner = CliRunner()


@pytest.fixture(scope="module")
def results_file(tmp_path_factory):
    import raildyn as rd

    scenario = rd.scenarios.ConstantSpeed(
        speed=15.0, disturbance=rd.scenarios.LateralKink(0.005, at=0.5)
    )
    results = rd.simulate(rd.vehicles.wheelset_in_bogie(), scenario, t_end=0.15)
    return results.to_netcdf(tmp_path_factory.mktemp("animate") / "results.nc")


def test_animate_writes_a_gif(results_file, tmp_path):
    out = tmp_path / "run.gif"
    args = ["animate", str(results_file), "--out", str(out), "--max-frames", "3", "--dpi", "30"]
    result = runner.invoke(app, [*args, "--no-progress"])
    assert result.exit_code == 0, result.output
    assert out.stat().st_size > 1000
    assert str(out) in result.output


def test_animate_names_what_a_results_file_lacks(results_file, tmp_path):
    dataset = Results.from_netcdf(results_file).dataset.drop_vars(["normal_force"])
    dataset.attrs = {k: v for k, v in dataset.attrs.items() if "cross_section" not in k}
    lacking = Results(dataset).to_netcdf(tmp_path / "lacking.nc")
    result = runner.invoke(app, ["animate", str(lacking), "--out", str(tmp_path / "a.gif")])
    assert result.exit_code == 1
    assert "normal_force" in result.output and "cross_section_*" in result.output


def test_animate_refuses_a_missing_file(tmp_path):
    missing = tmp_path / "none.nc"
    result = runner.invoke(app, ["animate", str(missing), "--out", str(tmp_path / "a.gif")])
    assert result.exit_code == 1
    assert "no such file" in result.output
