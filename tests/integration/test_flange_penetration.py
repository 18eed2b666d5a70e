"""Issue 12, item 1: a flange passing through the rail ends the run, on every path."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

import raildyn as rd
from raildyn.cli import app
from raildyn.errors import IntegrationError
from raildyn.railway.penetration import EVENT_NAME
from raildyn.simulation import events_of

KINK_150 = """
[scenario]
type = "constant_speed"
speed = 150.0
[scenario.disturbance]
type = "kink"
amplitude = 0.005
position = 2.0
length = 2.0
[simulation]
t_end = 0.3
output_interval = 0.01
[output]
folder = "out"
formats = ["csv"]
plots = []
"""


def test_150_m_s_over_a_kink_ends_when_the_flange_enters_the_rail():
    # Before: the wheelset passed 19.9 mm (flange clearance 9.47 mm) with no event and the
    # run died at 0.172 s with "Required step size is less than spacing between numbers".
    scenario = rd.scenarios.ConstantSpeed(
        speed=150.0, disturbance=rd.scenarios.LateralKink(0.005, at=2.0)
    )
    with pytest.raises(IntegrationError) as info:
        rd.simulate(rd.vehicles.wheelset_in_bogie(), scenario, t_end=0.3)
    error = info.value
    assert 0.07 < error.time < 0.11
    assert "left wheel's flange passes through the rail" in error.cause
    results = error.results
    assert results.partial and results.failure.time == pytest.approx(error.time)
    assert [name for name, _ in events_of(results)] == [EVENT_NAME]
    assert float(results.time[-1]) == pytest.approx(error.time)
    # up to that time the wheelset has moved most of the flange clearance
    lateral = results.series("wheelset lateral displacement")
    assert 0.005 < abs(float(lateral[-1])) < 0.02


def test_scenario_file_run_reports_the_penetration(tmp_path):
    path = tmp_path / "kink150.toml"
    path.write_text(KINK_150)
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["run", str(path), "--out", str(out), "--no-progress"])
    assert result.exit_code == 1
    assert "flange passes through the rail" in result.output
    assert (out / "results.csv").exists()  # results so far are kept


def test_the_15_m_s_reference_case_does_not_trigger_it():
    scenario = rd.scenarios.ConstantSpeed(15.0, rd.scenarios.reference_disturbance())
    # the kink at 20 m is reached at 1.33 s; 2 s covers its largest lateral excursion
    results = rd.simulate(rd.vehicles.wheelset_in_bogie(), scenario, t_end=2.0)
    assert results.failure is None
    assert events_of(results) == []
