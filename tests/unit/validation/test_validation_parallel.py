"""The validation cases as Dask tasks (raildyn.validation.parallel): a failure is recorded
and the others still run; local processes give what the serial run gives, from the
kernel cache."""

import dataclasses

import pytest

from raildyn.errors import ParameterError
from raildyn.validation import cases, parallel, report


def _fake(out, settings):
    case = cases.CaseResult("fake", "A fake case")
    case.quantities["frequency_15ms_hz"] = cases.Quantity(1.08, "Hz", "from a fake run")
    return case


def _broken(out, settings):
    raise TypeError("not one of the errors run_case expects")


def test_a_failing_task_is_recorded_and_the_others_run(monkeypatch, tmp_path):
    # "threads": the Dask path (keys, callbacks, collection) in this process, so that the
    # monkeypatched cases are the ones that run.
    monkeypatch.setattr(cases, "CASES", {"broken": _broken, "fake": _fake})
    said = []
    found = parallel.run_cases(tmp_path, cases.QUICK, progress=said.append, scheduler="threads")
    assert [c.name for c in found] == ["broken", "fake"]
    assert found[0].error.startswith("TypeError: not one of")
    assert found[1].error == "" and found[1].quantities["frequency_15ms_hz"].value == 1.08
    assert any("FAILED: TypeError" in line for line in said)


def test_processes_give_the_serial_keys_and_values_without_compiling(tmp_path):
    # v15 with a negative output interval fails in its worker (ParameterError), before any
    # integration; conicity (contact geometry only) runs.
    settings = dataclasses.replace(cases.QUICK, output_interval=-1.0)
    only = ["conicity", "v15"]
    serial = report.write_report(tmp_path / "serial", settings, only=only, workers=1)
    found = parallel.run_cases(tmp_path / "parallel", settings, only=only, workers=2)
    quantities = report.validation_map(found, settings)
    assert set(quantities) == set(serial) - {"_cases"}
    for name, entry in quantities.items():
        assert entry["value"] == serial[name]["value"], name
    by_name = {c.name: c for c in found}
    assert by_name["v15"].error.startswith("ParameterError") and "output_interval" in (
        by_name["v15"].error
    )
    assert not by_name["conicity"].error
    # the serial run above warmed the cache: the workers load every kernel from disk
    assert [c.kernels_compiled for c in found] == [0, 0]
    assert all(c.cpu_time > 0.0 for c in found)


def test_bad_scheduler_and_workers_are_named():
    with pytest.raises(ParameterError, match="scheduler"):
        parallel.run_cases(None, cases.QUICK, scheduler="nowhere")
    with pytest.raises(ParameterError, match="workers"):
        parallel.run_cases(None, cases.QUICK, workers=0)


def test_the_tight_curve_runs_only_when_named():
    from raildyn.validation import cases

    assert "coach_tight_curve" in cases.CASES  # ``--case coach_tight_curve`` takes it
    assert "coach_tight_curve" not in cases.default_cases()
    assert set(cases.default_cases()) == set(cases.CASES) - cases.ON_REQUEST
