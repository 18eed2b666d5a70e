"""Kalker's linear creepage coefficients (Table E.3, formulas.md sec. 2.1)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from raildyn.contact.kalker import KALKER_TABLE, TABLE_POISSON, TABLE_RATIOS, kalker_coefficients
from raildyn.errors import ParameterError


@pytest.mark.parametrize("case", [0, 1])
@pytest.mark.parametrize("row", range(10))
@pytest.mark.parametrize("column", range(3))
def test_table_points_are_returned_exactly(case, row, column):
    g = TABLE_RATIOS[row]
    ratio = g if case == 0 else 1.0 / g
    values = kalker_coefficients(ratio, TABLE_POISSON[column])
    np.testing.assert_allclose(values, KALKER_TABLE[case, row, :, column], rtol=1e-12)


def test_typo_corrected_value_is_used():
    # CONTACT's usetab_table.f90 has 1.15 here; m_hertz.f90 and monotonicity give 1.25.
    assert kalker_coefficients(0.8, 0.25)[2] == pytest.approx(1.25, rel=1e-12)


@pytest.mark.parametrize(
    "ratio, expected",
    [
        (0.2, (3.585, 2.637, 0.635)),
        (0.5, (3.813, 3.036, 0.953)),
        (1.0, (4.300, 3.729, 1.500)),
        (2.0, (5.275, 5.020, 2.682)),
        (5.0, (7.968, 8.425, 6.848)),
    ],
)
def test_poisson_030_values(ratio, expected):
    np.testing.assert_allclose(kalker_coefficients(ratio, 0.30), expected, atol=2e-3)


def test_contact_flexibilities_reproduced_without_blending():
    """Kalker's L = 8a/(3 C G) from these coefficients at nu = 0.28, a/b = 2 (CONTACT's case).

    CONTACT prints FLX = 0.4937e-4, 0.5152e-4, 0.4090e-4 mm^3/N, but it blends the three
    flexibilities towards one (m_hertz.f90 simpflex, weight ~0.11 here) and uses an
    equivalent ellipse of the discretised area; the unblended values must be within 2 %.
    """
    c11, c22, c23 = kalker_coefficients(2.0, 0.28)
    g, a, b = 82000.0, 8.0, 4.0  # N/mm^2, mm
    flex = (
        8 * a / (3 * c11 * g),
        8 * a / (3 * c22 * g),
        math.pi * a * math.sqrt(a / b) / (4 * c23 * g),
    )
    np.testing.assert_allclose(flex, (0.4937e-4, 0.5152e-4, 0.4090e-4), rtol=0.02)


def test_reference_case_coefficients():
    """Reference contact a = 5.643, b = 4.474 mm, nu = 0.3: C11 = 4.5499, C23 = 1.8011 (T-P2/3)."""
    c11, _c22, c23 = kalker_coefficients(5.643 / 4.474, 0.3)
    assert c11 == pytest.approx(4.5499, abs=1e-4)
    assert c23 == pytest.approx(1.8011, abs=1e-4)


def test_asymptotes_outside_the_table():
    nu = 0.3
    g = 0.05
    c11, c22, c23 = kalker_coefficients(g, nu)
    assert c11 == pytest.approx(math.pi**2 / (4 * (1 - nu)), rel=1e-14)
    assert c22 == pytest.approx(math.pi**2 / 4, rel=1e-14)
    assert c23 == pytest.approx(
        math.pi * math.sqrt(g) / (3 * (1 - nu)) * (1 + nu * (math.log(16 / g) - 5)), rel=1e-14
    )
    lam = math.log(16 / g**2)
    slender = kalker_coefficients(1 / g, nu)
    assert slender[2] == pytest.approx(
        2 * math.pi / (3 * g**1.5 * ((1 - nu) * lam - 2 + 4 * nu)), rel=1e-14
    )
    # The asymptotes stay within 10 % of the table where they meet it (g = 0.1).
    for ratio_in, ratio_out in ((0.1, 0.0999), (10.0, 10.01)):
        np.testing.assert_allclose(
            kalker_coefficients(ratio_out, nu), kalker_coefficients(ratio_in, nu), rtol=0.1
        )


def test_linear_in_ratio_between_rows():
    lower = np.array(kalker_coefficients(0.3, 0.25))
    upper = np.array(kalker_coefficients(0.4, 0.25))
    np.testing.assert_allclose(
        kalker_coefficients(0.325, 0.25), 0.75 * lower + 0.25 * upper, rtol=1e-12
    )


@pytest.mark.parametrize(
    "ratio, nu, name",
    [
        (0.0, 0.3, "a_over_b"),
        (-1.0, 0.3, "a_over_b"),
        (1.0, 0.51, "poisson_ratio"),
        (float("nan"), 0.3, "a_over_b"),
    ],
)
def test_bad_input(ratio, nu, name):
    with pytest.raises(ParameterError, match=name):
        kalker_coefficients(ratio, nu)
