"""Speed sweeps on Dask: the same numbers as a direct run, wherever the tasks run."""

import json

import pytest
from typer.testing import CliRunner

from raildyn.cli import app
from raildyn.errors import ParameterError
from raildyn.scenarios.definitions import LateralKink
from raildyn.studies.sweep import constant_speed_point, speed_sweep

KINK = LateralKink(0.005, at=2.0)


@pytest.fixture(scope="module")
def direct():
    return constant_speed_point(15.0, 3.0, KINK)


def test_synchronous_sweep_equals_a_direct_run_and_measures_the_hunting(direct):
    (point,) = speed_sweep([15.0], t_end=3.0, disturbance=KINK, scheduler="synchronous")
    assert point.speed == 15.0 and point.simulated_time == pytest.approx(3.0)
    assert point.frequency == pytest.approx(direct["frequency"], rel=1e-12)
    # Klingel-like hunting of the stand-in at 15 m/s (wavelength ~13.8 m, ~1.08 Hz).
    assert point.wavelength == pytest.approx(13.8, rel=0.03)
    assert point.verdict in {"stable", "limit cycle", "unstable", "undetermined"}


@pytest.mark.slow
def test_local_processes_give_the_same_numbers(direct):
    points = speed_sweep([15.0, 15.0], t_end=3.0, disturbance=KINK, workers=2)
    for point in points:
        assert point.frequency == pytest.approx(direct["frequency"], rel=1e-12)
        assert point.peak_lateral_displacement == pytest.approx(
            direct["peak_lateral_displacement"], rel=1e-12
        )


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"speeds": [15.0, -1.0]}, "speeds[1]"),
        ({"speeds": [15.0, "fast"]}, "speeds[1]"),
        ({"speeds": []}, "speeds"),
        ({"speeds": [15.0], "scheduler": "cluster-please"}, "scheduler"),
    ],
)
def test_bad_sweeps_are_named(kwargs, field):
    with pytest.raises(ParameterError) as info:
        speed_sweep(t_end=0.1, **kwargs)
    assert info.value.name == field


def test_cli_writes_table_json_and_plot(tmp_path):
    result = CliRunner().invoke(
        app,
        ["sweep", "15", "--t-end", "1.0", "--scheduler", "synchronous", "--out", str(tmp_path)],
    )
    assert result.exit_code == 0, result.output
    rows = json.loads((tmp_path / "sweep.json").read_text())
    assert [r["speed"] for r in rows] == [15.0]
    header = (tmp_path / "sweep.csv").read_text().splitlines()[0]
    assert header.startswith("speed_m_s,verdict,frequency_Hz")
    assert (tmp_path / "sweep.png").stat().st_size > 0


@pytest.mark.slow
def test_a_distributed_client_runs_the_same_tasks(direct):
    distributed = pytest.importorskip("dask.distributed")
    # In-process workers (inproc transport): no network at all.
    cluster = distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None
    )
    with cluster, distributed.Client(cluster) as client:
        (point,) = speed_sweep([15.0], t_end=3.0, disturbance=KINK, scheduler=client)
    assert point.frequency == pytest.approx(direct["frequency"], rel=1e-12)
