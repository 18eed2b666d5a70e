"""Issue 12, item 3: output-folder mistakes are caught before any computation."""

from __future__ import annotations

import os
import stat

import pytest
from typer.testing import CliRunner

import raildyn as rd
from raildyn.cli import app
from raildyn.errors import ParameterError
from raildyn.results.writers import prepare_folder, save_or_keep

runner = CliRunner()

SCENARIO = """
[scenario]
type = "constant_speed"
speed = 15.0
[scenario.disturbance]
type = "none"
[simulation]
t_end = 0.05
output_interval = 0.01
[output]
folder = "results"
plots = []
"""


@pytest.fixture
def a_file(tmp_path):
    path = tmp_path / "taken"
    path.write_text("not a folder\n")
    return path


@pytest.fixture
def no_simulation(monkeypatch):
    """Fail the test if a simulation starts: the folder must be checked first."""

    def refuse(*args, **kwargs):
        raise AssertionError("the computation started before the output folder was checked")

    monkeypatch.setattr("raildyn.simulation.simulate", refuse)
    monkeypatch.setattr("raildyn.studies.sweep.speed_sweep", refuse)


@pytest.mark.parametrize(
    "command",
    [
        ["demo"],
        ["geometry"],
        ["creep-curve", "--model", "polach"],
        ["sweep", "15"],
        ["profile", "show", "S1002"],
    ],
)
def test_out_naming_an_existing_file_is_a_short_error(command, a_file, no_simulation):
    result = runner.invoke(app, [*command, "--out", str(a_file)])
    assert result.exit_code == 2, result.output
    assert f"--out = '{a_file}': is an existing file, not a folder" in result.output
    assert "Traceback" not in result.output
    assert a_file.read_text() == "not a folder\n"


def test_run_with_out_naming_an_existing_file(tmp_path, a_file, no_simulation):
    path = tmp_path / "s.toml"
    path.write_text(SCENARIO)
    result = runner.invoke(app, ["run", str(path), "--out", str(a_file), "--no-progress"])
    assert result.exit_code == 2, result.output
    assert "is an existing file, not a folder" in result.output


def test_folder_under_a_file_cannot_be_created(a_file):
    with pytest.raises(ParameterError, match="cannot be created"):
        prepare_folder(a_file / "sub")


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0, reason="root writes anywhere")
def test_read_only_folder_is_not_writable(tmp_path):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        with pytest.raises(ParameterError, match="is not writable"):
            prepare_folder(folder)
    finally:
        folder.chmod(0o755)


def test_simulate_checks_out_before_integrating(a_file):
    scenario = rd.scenarios.ConstantSpeed(15.0)
    with pytest.raises(ParameterError, match=r"out = .*existing file"):
        rd.simulate(rd.vehicles.wheelset_in_bogie(), scenario, 0.02, out=a_file)


@pytest.fixture(scope="module")
def short_results():
    return rd.simulate(rd.vehicles.wheelset_in_bogie(), rd.scenarios.ConstantSpeed(15.0), 0.02)


def test_results_are_kept_in_a_temporary_folder_when_writing_fails(short_results, a_file):
    kept, message = save_or_keep(short_results, a_file, formats=("csv",))
    assert kept != a_file and (kept / "results.csv").exists()
    assert str(a_file) in message and str(kept) in message


@pytest.mark.skipif(os.name != "posix", reason="POSIX permissions")
@pytest.mark.parametrize(("umask", "mode"), [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_result_files_respect_the_umask(short_results, tmp_path, umask, mode):
    old = os.umask(umask)
    try:
        short_results.save(tmp_path, formats=("csv", "netcdf"))
    finally:
        os.umask(old)
    for name in ("results.csv", "results.nc"):
        assert stat.S_IMODE((tmp_path / name).stat().st_mode) == mode
