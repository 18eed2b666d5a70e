"""``raildyn creep-curve``: files written, columns, physics of the curve, errors."""

from __future__ import annotations

import csv

import numpy as np
import pytest
from typer.testing import CliRunner

from raildyn.cli import app

runner = CliRunner()


def read(path):
    with path.open() as handle:
        rows = list(csv.reader(handle))
    return rows[0], np.array(rows[1:], dtype=float)


@pytest.mark.parametrize("model", ["polach", "kalker_linear", "fastsim"])
def test_writes_csv_and_png(tmp_path, model):
    result = runner.invoke(app, ["creep-curve", "--model", model, "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    header, data = read(tmp_path / "creep_curve.csv")
    assert header == [
        "creepage",
        "spin/(1/m)",
        "longitudinal_Fx/N",
        "longitudinal_Fy/N",
        "lateral_Fx/N",
        "lateral_Fy/N",
        "spin_Fx/N",
        "spin_Fy/N",
    ]
    assert (tmp_path / "creep_curve.png").stat().st_size > 10_000
    # Reference contact, mu = 0.3: forces odd, along the creepage, bounded by mu N.
    bound = 0.3 * 54936.0
    fx = data[:, 2]
    assert np.allclose(fx, -fx[::-1], atol=1e-6 * bound)
    assert np.all(fx * data[:, 0] >= 0)
    assert np.max(np.abs(data[:, 2:])) <= bound * 1.005
    assert abs(fx[-1]) > 0.95 * bound


def test_condition_and_material_options(tmp_path):
    result = runner.invoke(
        app,
        [
            "creep-curve",
            "--model",
            "polach",
            "--condition",
            "wet",
            "--normal-force",
            "82000",
            "--semi-axes",
            "0.008",
            "0.004",
            "--shear-modulus",
            "82e9",
            "--poisson",
            "0.28",
            "--speed",
            "30",
            "--out",
            str(tmp_path),
        ],
    )
    assert result.exit_code == 0, result.output
    _, data = read(tmp_path / "creep_curve.csv")
    assert np.max(np.abs(data[:, 2])) < 0.30 * 82000.0


def test_bad_friction_is_a_clear_error(tmp_path):
    result = runner.invoke(
        app, ["creep-curve", "--model", "polach", "--friction", "0", "--out", str(tmp_path)]
    )
    assert result.exit_code == 1
    assert "friction = 0.0" in result.output
