"""Equivalent conicity and Klingel wavelength against closed forms."""

from __future__ import annotations

import numpy as np
import pytest

from raildyn.contact.characteristics import (
    conicity_from_wavelength,
    equivalent_conicity_en15302,
    equivalent_conicity_regression,
    klingel_wavelength,
)
from raildyn.errors import ParameterError


def test_klingel_wavelength_of_the_reference_case():
    """λ = 2π √(r0 l0 / γ) = 13.31 m for r0 = 0.425 m, l0 = 0.57 m, γ = 0.054."""
    assert klingel_wavelength(0.425, 0.57, 0.054) == pytest.approx(13.308, abs=1e-3)
    assert conicity_from_wavelength(0.425, 0.57, 13.308064) == pytest.approx(0.054, rel=1e-6)


@pytest.mark.parametrize("taper", [0.025, 0.054, 0.2])
def test_linear_delta_r_gives_its_taper_at_every_amplitude(taper):
    shifts = np.linspace(-0.01, 0.01, 201)
    delta_r = 2.0 * taper * shifts
    amplitudes = [0.001, 0.002, 0.003, 0.004, 0.009]
    np.testing.assert_allclose(
        equivalent_conicity_en15302(shifts, delta_r, amplitudes), taper, rtol=1e-6
    )
    np.testing.assert_allclose(
        equivalent_conicity_regression(shifts, delta_r, amplitudes), taper, rtol=1e-12
    )


def test_offset_does_not_change_the_annex_b_conicity():
    """A constant Δr offset (unequal radii) only moves the centre of the oscillation."""
    shifts = np.linspace(-0.01, 0.01, 201)
    delta_r = 2.0 * 0.1 * shifts + 2e-4
    assert equivalent_conicity_en15302(shifts, delta_r, 0.003)[0] == pytest.approx(0.1, rel=1e-6)


def test_cubic_delta_r_matches_the_closed_form_integral():
    """Δr = 2 (a y + b y^3): tan γe = π² / (∫ dy / √(C - S))² evaluated independently."""
    a, b = 0.05, 2000.0
    shifts = np.linspace(-0.01, 0.01, 2001)
    delta_r = 2.0 * (a * shifts + b * shifts**3)
    amplitude = 0.006
    # Independent quadrature: y = ŷ sin(t) removes the end singularity of the
    # symmetric case; C - S = a (ŷ² - y²) + b (ŷ⁴ - y⁴) / 2.
    t = np.linspace(-np.pi / 2, np.pi / 2, 200001)[1:-1]
    y = amplitude * np.sin(t)
    integrand = (
        amplitude * np.cos(t) / np.sqrt(a * (amplitude**2 - y**2) + 0.5 * b * (amplitude**4 - y**4))
    )
    integral = np.trapezoid(integrand, t)
    expected = np.pi**2 / integral**2
    got = equivalent_conicity_en15302(shifts, delta_r, amplitude)[0]
    assert got == pytest.approx(expected, rel=1e-4)
    assert got > a  # the cubic stiffens the profile


def test_unreachable_amplitude_raises_naming_it():
    shifts = np.linspace(-0.005, 0.005, 101)
    with pytest.raises(ParameterError, match="amplitude"):
        equivalent_conicity_en15302(shifts, 0.1 * shifts, 0.006)
    with pytest.raises(ParameterError, match="amplitude"):
        equivalent_conicity_regression(shifts, 0.1 * shifts, 0.006)


def test_dead_band_gives_zero_conicity():
    shifts = np.linspace(-0.01, 0.01, 201)
    delta_r = np.where(np.abs(shifts) < 0.003, 0.0, 0.1 * (shifts - np.sign(shifts) * 0.003))
    assert equivalent_conicity_en15302(shifts, delta_r, 0.002)[0] == 0.0


def test_bad_tables_raise():
    with pytest.raises(ParameterError, match="rolling_radius_difference"):
        equivalent_conicity_en15302([0.0, 1.0], [0.0], 0.001)
    with pytest.raises(ParameterError, match="rolling_radius_difference"):
        equivalent_conicity_en15302(np.linspace(-1, 1, 5), [0, np.nan, 0, 0, 0], 0.1)
    with pytest.raises(ParameterError, match="nominal_radius"):
        klingel_wavelength(-0.4, 0.57, 0.05)
