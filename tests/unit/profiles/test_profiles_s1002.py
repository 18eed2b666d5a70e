"""S1002 from its analytic definition: the published check values (formulas.md §1.1)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from raildyn.profiles import library
from raildyn.profiles.library import s1002_height
from raildyn.profiles.transforms import WHEEL_MAX_SLOPE


def test_published_values_of_the_definition():
    assert s1002_height(60.0) == pytest.approx(-2.63568, abs=5e-6)
    assert s1002_height(-70.0) == pytest.approx(9.51926, abs=5e-6)
    assert s1002_height(0.0) == pytest.approx(0.0, abs=1e-12)
    assert s1002_height(-55.0) == pytest.approx(28.000, abs=1e-9)


def test_definition_is_continuous_at_the_section_joints():
    # formulas.md: value jumps <= 1.2e-4 mm (largest at y = -35), slopes continuous.
    joints = [32.15796, -26.0, -35.0, -38.426669071, -39.764473993, -49.662510381, -62.764705882]
    for y in joints:
        left, right = s1002_height(y - 1e-9), s1002_height(y + 1e-9)
        assert abs(left - right) <= 1.2e-4
        slope_left = (s1002_height(y - 1e-4) - s1002_height(y - 2e-4)) / 1e-4
        slope_right = (s1002_height(y + 2e-4) - s1002_height(y + 1e-4)) / 1e-4
        assert abs(slope_left - slope_right) < 2e-3


def test_outside_the_definition_raises():
    with pytest.raises(ValueError, match="-70 <= y <= 60"):
        s1002_height(61.0)


def test_spline_flange_tip_is_28_mm_at_minus_55():
    wheel = library.get("S1002")
    best = minimize_scalar(
        lambda u: -wheel(u), bounds=(-0.060, -0.050), method="bounded", options={"xatol": 1e-10}
    )
    assert best.x == pytest.approx(-0.055, abs=1e-6)
    assert -best.fun == pytest.approx(0.028000, abs=1e-9)


def test_spline_values_at_the_published_points():
    wheel = library.get("S1002")
    assert float(wheel(0.060)) == pytest.approx(-2.63568e-3, abs=5e-9)
    assert float(wheel(0.0)) == pytest.approx(0.0, abs=1e-12)
    # Tread bevel (section A) is the 1:15 line.
    assert float(wheel(0.045, 1)) == pytest.approx(-0.066666667, abs=1e-9)
    # The flange back is vertical at y = -70, so the spline stops where the slope is 5.
    lo, hi = wheel.domain
    assert hi == pytest.approx(0.060)
    assert -0.0700 < lo < -0.0695
    assert float(wheel(lo, 1)) == pytest.approx(WHEEL_MAX_SLOPE, rel=1e-3)
    assert wheel.metadata["flange_back_to_tape_circle"] == 0.070


def test_spline_follows_the_definition():
    wheel = library.get("S1002")
    y = np.linspace(-69.6, 60.0, 20001)
    error = np.abs(wheel(y * 1e-3) - s1002_height(y) * 1e-3)
    # Largest at the y = -35 joint, where the definition itself jumps by 1.2e-4 mm.
    assert error.max() < 2e-7
    # Away (> 1 mm) from the joints where the definition is only C1 the
    # interpolating quintic reproduces it to rounding error.
    joints = np.array([32.15796, -26.0, -35.0, -38.426669071, -39.764473993, -49.662510381])
    tread = (y > -20.0) & (y < 58.0) & (np.abs(y[:, None] - joints).min(axis=1) > 1.0)
    assert error[tread].max() < 1e-12


def test_manchester_benchmark_wheel_is_s1002():
    # formulas.md: the benchmark's (mirrored) point file matches the definition.
    wheel = library.get("MBench_S1002_v3")
    inside = wheel.lateral > -0.0696
    error = wheel.height[inside] - s1002_height(wheel.lateral[inside] * 1e3) * 1e-3
    assert np.abs(error).max() < 1e-8
    assert float(wheel(-0.0696126)) == pytest.approx(13.4856e-3, abs=1e-6)
