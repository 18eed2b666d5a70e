"""Lateral rail irregularities: shapes, C3 smoothness and derivatives."""

import numpy as np
import pytest

from raildyn.errors import ParameterError
from raildyn.railway.irregularities import (
    LateralBump,
    LateralRamp,
    NoIrregularity,
    lateral_displacement,
)


def test_bump_peak_and_support():
    bump = LateralBump(amplitude=0.005, start=10.0, length=4.0)
    assert bump(12.0) == pytest.approx(0.005, rel=1e-14)  # (1 - cos pi)^2 / 4 = 1
    assert bump(9.99) == 0.0
    assert bump(14.01) == 0.0
    # Symmetric about mid-length.
    assert bump(11.0) == pytest.approx(bump(13.0), rel=1e-13)


def test_ramp_reaches_amplitude_and_passes_half_way_at_mid_length():
    ramp = LateralRamp(amplitude=-0.004, start=5.0, length=2.0)
    assert ramp(4.0) == 0.0
    assert ramp(6.0) == pytest.approx(-0.002, rel=1e-13)  # S(1/2) = 1/2 by symmetry
    assert ramp(8.0) == -0.004


@pytest.mark.parametrize(
    "shape",
    [LateralBump(0.005, 10.0, 4.0), LateralRamp(0.003, 10.0, 4.0)],
    ids=["bump", "ramp"],
)
def test_derivatives_match_central_differences(shape):
    rows = shape.parameters()
    h = 1e-5
    for x in np.linspace(10.1, 13.9, 13):
        values = np.array(lateral_displacement(rows, x))
        plus = np.array(lateral_displacement(rows, x + h))
        minus = np.array(lateral_displacement(rows, x - h))
        numeric = (plus[:3] - minus[:3]) / (2 * h)
        scale = np.abs(values[1:]).max()
        assert np.abs(numeric - values[1:]).max() <= 1e-7 * scale


@pytest.mark.parametrize(
    "shape",
    [LateralBump(0.005, 10.0, 4.0), LateralRamp(0.003, 10.0, 4.0)],
    ids=["bump", "ramp"],
)
def test_c3_continuous_at_both_ends(shape):
    # Just inside each end d, d', d'', d''' approach their outside values: the
    # shape is C3 (only d'''' jumps), as the constraint's Q_d needs.
    rows = shape.parameters()
    for end in (10.0, 14.0):
        inside = np.array(lateral_displacement(rows, end + (1e-6 if end == 10.0 else -1e-6)))
        outside = np.array(lateral_displacement(rows, end + (-1e-6 if end == 10.0 else 1e-6)))
        scale = np.array([0.005, 0.005 / 4, 0.005 / 16, 0.005 / 64]) * 2 * np.pi**3
        assert np.all(np.abs(inside - outside) <= 1e-5 * scale)


def test_sum_and_none():
    both = LateralBump(0.002, 0.0, 2.0) + LateralRamp(0.001, 0.5, 1.0)
    x = np.array([0.3, 1.0, 1.7])
    expected = LateralBump(0.002, 0.0, 2.0)(x) + LateralRamp(0.001, 0.5, 1.0)(x)
    np.testing.assert_allclose(both(x), expected, rtol=1e-15)
    assert NoIrregularity()(3.0) == 0.0
    assert NoIrregularity().parameters().shape == (0, 4)


def test_bad_parameters_name_the_field():
    with pytest.raises(ParameterError, match=r"lateral_bump\.length"):
        LateralBump(0.001, 0.0, -1.0)
    with pytest.raises(ParameterError, match=r"lateral_ramp\.amplitude"):
        LateralRamp(float("nan"), 0.0, 1.0)
    with pytest.raises(ParameterError, match="derivative"):
        LateralRamp(0.001, 0.0, 1.0)(0.5, derivative=4)
