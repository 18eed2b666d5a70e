"""Quintic fitting: exact for quintics, smooth across knots, warnings that name the place."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from raildyn.profiles import estimate_noise, fit_profile
from raildyn.profiles.diagnostics import ProfileWarning, find_gaps, find_kinks
from raildyn.profiles.kernels import evaluate

COEFFICIENTS = st.lists(st.floats(-1.0, 1.0), min_size=6, max_size=6)


@settings(max_examples=20, deadline=None)
@given(COEFFICIENTS)
def test_quintic_polynomial_is_reproduced(coefficients):
    # f(u) = sum c_k (u / L)^k * 1 mm on +-40 mm: a profile-sized quintic.
    scale = 0.040
    c = np.array(coefficients) * 1e-3
    u = np.linspace(-scale, scale, 81)
    f = np.polynomial.polynomial.polyval(u / scale, c)
    profile = fit_profile(u, f, kind="wheel", smoothing=0.0, check=False)
    probe = np.linspace(-scale, scale, 1001)
    exact = [np.polynomial.polynomial.polyval(probe / scale, c)]
    for _ in range(3):
        c = np.polynomial.polynomial.polyder(c) / scale
        exact.append(np.polynomial.polynomial.polyval(probe / scale, c))
    got = profile.derivatives(probe)
    # f to 1e-9 of its size; each derivative to 1e-9 of its natural scale
    # (1 mm / L^order) times 4^order, the growth of rounding error when the
    # spline (knots 1 mm apart) is differentiated: 6e-8 relative for the third.
    for order in range(4):
        natural = max(1e-3 / scale**order, np.abs(exact[order]).max())
        tolerance = 1e-9 * natural * 4**order
        np.testing.assert_allclose(got[order], exact[order], rtol=0, atol=tolerance)


def test_derivatives_do_not_jump_across_knots():
    u = np.linspace(-0.03, 0.03, 301)
    f = 0.002 * np.sin(u / 0.01)
    profile = fit_profile(u, f, kind="rail", smoothing=0.0, check=False)
    knots = np.unique(profile.spline.t[6:-6])
    eps = 1e-12
    left = profile.derivatives(knots - eps)
    right = profile.derivatives(knots + eps)
    scale = np.abs(profile.derivatives(u)).max(axis=1)
    for order in range(4):
        assert np.abs(right[order] - left[order]).max() < 1e-6 * scale[order]
    # and they follow the function: f''' = -f' / L^2
    probe = np.linspace(-0.025, 0.025, 51)
    np.testing.assert_allclose(
        profile(probe, 3), -0.002 / 0.01**3 * np.cos(probe / 0.01), rtol=0, atol=1e-3 * 20
    )


def test_default_smoothing_from_noise_filters_measurement_noise():
    rng = np.random.default_rng(7)
    u = np.linspace(-0.03, 0.03, 601)
    truth = -(u**2) / (2 * 0.3)
    sigma = 5e-6
    noisy = truth + rng.normal(0.0, sigma, u.size)
    assert estimate_noise(u, noisy) == pytest.approx(sigma, rel=0.2)
    profile = fit_profile(u, noisy, kind="rail")
    assert profile.metadata["smoothing"] == pytest.approx(u.size * sigma**2, rel=0.5)
    error = profile(u[20:-20]) - truth[20:-20]
    assert np.sqrt(np.mean(error**2)) < 0.5 * sigma


def test_exact_points_are_interpolated():
    u = np.linspace(-0.03, 0.03, 61)
    profile = fit_profile(u, -u / 20.0, kind="wheel")
    assert profile.metadata["smoothing"] == 0.0


def test_kink_warning_names_the_position_in_mm():
    u = np.linspace(-0.02, 0.02, 401)
    f = np.where(u < 0.003, 0.0, (u - 0.003) * np.tan(np.radians(8.0)))
    with pytest.warns(ProfileWarning, match=r"kink at u = 3\.00 mm"):
        profile = fit_profile(u, f, kind="wheel", name="kinked")
    assert "kink" in profile.metadata["irregularities"][0]


def test_kink_found_in_noisy_points_and_no_false_alarm():
    u = np.linspace(-0.02, 0.02, 401)
    f = np.where(u < 0.003, 0.0, (u - 0.003) * np.tan(np.radians(8.0)))
    for seed in range(5):
        rng = np.random.default_rng(seed)
        noise = rng.normal(0.0, 5e-6, u.size)
        found = find_kinks(u, f + noise, noise=5e-6)
        assert len(found) == 1 and found[0][0] == pytest.approx(0.003, abs=2e-4)
        assert find_kinks(u, noise, noise=5e-6) == []


def test_gap_warning_names_both_ends():
    u = np.concatenate([np.linspace(-0.02, 0.0, 201), np.linspace(0.005, 0.02, 151)])
    f = -(u**2) / 0.6
    assert find_gaps(u, f) == [(pytest.approx(0.0), pytest.approx(0.005))]
    with pytest.warns(ProfileWarning, match=r"gap .* u = 0\.00 mm and 5\.00 mm"):
        fit_profile(u, f, kind="rail")


def test_smooth_arcs_raise_no_warning():
    angle = np.linspace(-1.2, 1.2, 2000)
    u, f = 0.012 * np.sin(angle), 0.012 * (np.cos(angle) - 1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ProfileWarning)
        fit_profile(u, f, kind="rail", smoothing=0.0)


def test_piecewise_kernel_matches_the_spline():
    u = np.linspace(-0.03, 0.03, 301)
    profile = fit_profile(u, 0.002 * np.sin(u / 0.01), kind="rail", smoothing=0.0)
    breaks, coefficients = profile.piecewise()
    for x in np.linspace(-0.0299, 0.0299, 37):
        np.testing.assert_allclose(
            evaluate(breaks, coefficients, x), profile.derivatives(x), rtol=1e-9, atol=1e-12
        )
