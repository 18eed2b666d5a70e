"""Issue 12, item 6: the CSV opens plainly, and the lateral displacement says what it is."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

import raildyn as rd
from raildyn.railway.irregularities import LateralRamp


@pytest.fixture(scope="module")
def kinked():
    # the track shifts 5 mm to the left over 0.5 m from x = 0.2 m, under a wheelset at 15 m/s
    scenario = rd.scenarios.ConstantSpeed(15.0, rd.scenarios.LateralKink(0.005, 0.2, 0.5))
    return rd.simulate(rd.vehicles.wheelset_in_bogie(), scenario, t_end=0.1)


def test_results_csv_opens_with_plain_read_csv(kinked, tmp_path):
    kinked.save(tmp_path, formats=("csv",))
    table = pd.read_csv(tmp_path / "results.csv")  # no comment="#" needed
    assert list(table.columns[:3]) == ["time_s", "distance_m", "forward_speed_m_per_s"]
    assert len(table) == len(kinked)
    np.testing.assert_array_equal(table["time_s"].to_numpy(), kinked.time)
    metadata = json.loads((tmp_path / "results.metadata.json").read_text())
    assert metadata["scenario"] == kinked.attrs["scenario"]
    assert metadata["initial_speed"] == 15.0


def test_lateral_displacement_absolute_and_relative_to_the_local_track(kinked):
    absolute = kinked.series("wheelset lateral displacement")
    relative = kinked.series("wheelset lateral displacement relative to track")
    x = kinked.series("distance") + 0.0  # the wheelset starts at x = 0
    track = LateralRamp(0.005, 0.2, 0.5)(x)
    np.testing.assert_allclose(relative, absolute - track, atol=1e-15)
    assert track[0] == 0.0 and track[-1] == pytest.approx(0.005)
    assert relative[0] == absolute[0]
    # the wheelset lags the track: it ends to the right of the new centre line
    assert relative[-1] < 0.0 < absolute[-1]
    descriptions = {v: kinked.variable(v).description for v in ("wheelset lateral displacement",
                    "wheelset lateral displacement relative to track")}  # fmt: skip
    assert "undisturbed track centre line" in descriptions["wheelset lateral displacement"]
    assert (
        "local track centre line" in descriptions["wheelset lateral displacement relative to track"]
    )
