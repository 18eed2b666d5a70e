"""raildyn compare: the TFR side of a comparison run and its files."""

import json

import pytest

from raildyn.errors import ScenarioError
from raildyn.studies.compare import compare
from raildyn.tfr import linear


def test_compare_v15_writes_plots_and_a_table_consistent_with_the_linear_modes(tmp_path):
    result = compare("v15", tmp_path, critical_speed=False)
    names = {p.name for p in result.files}
    for expected in ("lateral_displacement.png", "creep_forces_right.png", "comparison.csv",
                     "comparison.md", "comparison.json", "tfr.nc"):  # fmt: skip
        assert expected in names
    payload = json.loads((tmp_path / "comparison.json").read_text())
    assert payload["differences"]
    # the nonlinear run's wavelength after the kink is the linear hunting mode's
    from raildyn.studies.compare import load_case, reference_table, tfr_model_for

    model = tfr_model_for(load_case("v15"), reference_table()[0])
    modes = linear.modes(model, 15.0)
    expected_wavelength = modes.wavelength[modes.hunting()]
    assert result.tfr.metrics["wavelength"] == pytest.approx(expected_wavelength, rel=0.02)
    assert result.tfr.metrics["longitudinal creep force amplitude (right)"] > 0.0


def test_unknown_case_names_the_case(tmp_path):
    with pytest.raises(ScenarioError, match="no_such_case"):
        compare("no_such_case", tmp_path)
