"""``raildyn info``, ``raildyn run`` and ``raildyn demo``."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from raildyn.cli import app
from raildyn.results import Results

runner = CliRunner()

SCENARIO = """
[scenario]
type = "constant_speed"
speed = 15.0
[scenario.disturbance]
type = "kink"
amplitude = 0.005
length = 2.0
position = 1.0
[simulation]
t_end = 0.1
output_interval = 0.01
[output]
folder = "results"
plots = ["wheelset lateral displacement", "normal force"]
"""


def test_info_json_is_the_dof_report():
    result = runner.invoke(app, ["info", "--json"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    assert report == {
        "coordinates": 28,
        "surface_parameters": 8,
        "constraints": 27,
        "dof": 9,
        "augmented_size": 63,
    }


def test_info_constant_speed_text():
    result = runner.invoke(app, ["info", "--constant-speed"])
    assert result.exit_code == 0, result.output
    assert "constant speed" in result.output
    lines = {line.split()[0]: line.split()[-1] for line in result.output.splitlines()[1:]}
    assert (lines["constraints"], lines["dof"], lines["augmented"]) == ("28", "8", "64")


def test_run_writes_results_and_plots(tmp_path):
    case = tmp_path / "case.toml"
    case.write_text(SCENARIO)
    result = runner.invoke(app, ["run", str(case), "--no-progress"])
    assert result.exit_code == 0, result.output
    folder = tmp_path / "results"
    for name in (
        "results.nc",
        "results.csv",
        "wheelset_lateral_displacement.png",
        "normal_force.png",
    ):
        assert (folder / name).is_file(), name
    results = Results.from_netcdf(folder / "results.nc")
    assert results.time[-1] == pytest.approx(0.1) and not results.partial


def test_run_progress_bar_and_out_option(tmp_path):
    case = tmp_path / "case.toml"
    case.write_text(SCENARIO)
    result = runner.invoke(app, ["run", str(case), "--out", str(tmp_path / "elsewhere")])
    assert result.exit_code == 0, result.output
    assert "remaining" in result.output  # the rich bar with the time remaining
    assert (tmp_path / "elsewhere" / "results.nc").is_file()


@pytest.mark.parametrize(
    ("change", "key"),
    [
        (("speed = 15.0", "speed = 15.0\nsped = 3.0"), "scenario.sped"),
        (("speed = 15.0", "speed = -15.0"), "scenario.speed"),
        (("t_end = 0.1", "t_end = 0.1\nrtol = 2.0"), "simulation.rtol"),
    ],
)
def test_run_rejects_bad_files_naming_the_key(tmp_path, change, key):
    case = tmp_path / "bad.toml"
    case.write_text(SCENARIO.replace(*change))
    result = runner.invoke(app, ["run", str(case)])
    assert result.exit_code == 2
    assert key in result.output
    assert not (tmp_path / "results").exists()  # nothing run, nothing written


def test_run_missing_file(tmp_path):
    result = runner.invoke(app, ["run", str(tmp_path / "nope.toml")])
    assert result.exit_code == 2
    assert "no such file" in result.output


def test_demo_short_run(tmp_path):
    out = tmp_path / "demo"
    result = runner.invoke(app, ["demo", "--out", str(out), "--t-end", "0.05", "--no-progress"])
    assert result.exit_code == 0, result.output
    dynamics = out / "dynamics"
    written = ("results.nc", "results.csv", "overview.png", "wheelset_lateral_displacement.png")
    for name in (*written, "animation.gif"):
        assert (dynamics / name).is_file(), name
    assert (out / "geometry" / "summary.json").is_file()
    results = Results.from_netcdf(dynamics / "results.nc")
    assert "15 m/s" in results.attrs["scenario"] and "kink 5 mm" in results.attrs["scenario"]


def test_demo_help_gives_the_default_time():
    result = runner.invoke(app, ["demo", "--help"])
    assert result.exit_code == 0
    assert "--t-end" in result.output and "10 s" in result.output


def test_run_ctrl_c_keeps_partial_results(tmp_path, monkeypatch):
    from contextlib import contextmanager

    import raildyn.cli.dynamics_cmd as dynamics_cmd

    @contextmanager
    def interrupting_bar(enabled=True):
        calls = []

        def update(t, t_end):
            calls.append(t)
            if len(calls) == 2:
                raise KeyboardInterrupt  # as Ctrl-C during the integration

        yield update

    monkeypatch.setattr(dynamics_cmd, "progress_bar", interrupting_bar)
    case = tmp_path / "case.toml"
    case.write_text(SCENARIO.replace("t_end = 0.1", "t_end = 2.0"))
    result = runner.invoke(app, ["run", str(case)])
    assert result.exit_code == dynamics_cmd.EXIT_INTERRUPTED
    assert "interrupted at t = " in result.output
    results = Results.from_netcdf(tmp_path / "results" / "results.nc")
    assert results.partial and results.failure.cause == "interrupted"
    assert 0.0 < results.time[-1] < 2.0


@pytest.mark.slow
def test_run_sigint_in_a_real_process(tmp_path):
    import signal
    import subprocess
    import sys
    import time

    case = tmp_path / "case.toml"
    # Far longer than the test waits, so the interrupt (1 s after the first chunk) always
    # comes while it integrates.
    long_run = SCENARIO.replace("t_end = 0.1", "t_end = 3600.0")
    case.write_text(long_run.replace("output_interval = 0.01", "output_interval = 0.1"))
    command = [sys.executable, "-c", "from raildyn.cli import main; main()", "run", str(case)]

    # The child starts with SIGINT at its default, as from a terminal. A shell starts a
    # background job (``pytest &``) with SIGINT ignored; a child inheriting that gets no
    # KeyboardInterrupt handler from Python. The likely cause of this test's failures in
    # full-suite runs started in the background (exit 0, or a timeout); not proven.
    def default_sigint():
        signal.signal(signal.SIGINT, signal.SIG_DFL)

    process = subprocess.Popen(command, stderr=subprocess.PIPE, stdout=subprocess.PIPE,
                               text=True, preexec_fn=default_sigint)  # fmt: skip
    assert process.stderr.readline().startswith("running ")
    # after the model build: the first chunk of the integration is done
    assert process.stderr.readline().startswith("integrating")
    time.sleep(1.0)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 130, err
    results = Results.from_netcdf(tmp_path / "results" / "results.nc")
    assert results.partial and results.failure.cause == "interrupted"
    assert 0.0 < results.time[-1] < 3600.0


def test_run_torque_sequence_prints_the_phases(tmp_path):
    case = tmp_path / "torque.toml"
    case.write_text(
        """
[scenario]
type = "torque_sequence"
initial_speed = 10.0
torque = [[0.0, 5000.0], [0.1, 5000.0], [0.1, -5000.0]]
[simulation]
t_end = 0.2
output_interval = 0.01
"""
    )
    result = runner.invoke(app, ["run", str(case), "--no-progress", "--no-plots"])
    assert result.exit_code == 0, result.output
    phases = [line for line in result.output.splitlines() if line.strip().startswith("0.")]
    assert len(phases) == 2  # 0-0.1 s traction, 0.1-0.2 s braking
    distance, revolutions, slip = (float(v) for v in phases[0].split()[-3:])
    # between the whole vehicle accelerating (0.995 m/s^2) and the wheelset alone, its
    # frame left behind on the springs: (T / r) / (1200 kg + I / r^2) = 6.46 m/s^2
    assert 1.0 + 0.5 * 0.995 * 0.01 < distance < 1.0 + 0.5 * 6.46 * 0.01
    assert revolutions == pytest.approx(distance / (2 * 3.14159265 * 0.425), rel=0.01)
    assert slip < 0.0  # traction
