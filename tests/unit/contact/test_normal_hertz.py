"""Hertz normal contact against closed forms and published values (formulas.md sec. 2.2)."""

from __future__ import annotations

import math

import pytest

from raildyn.contact.normal import (
    Material,
    elliptic_integrals,
    hertz_coefficients,
    hertz_contact,
    hertz_normal_force,
)
from raildyn.errors import ContactError, ParameterError

# formulas.md sec. 2.2, computed from the elliptic integrals [D]; the classical
# Timoshenko table agrees to its printed digits at 30, 60, 80 degrees.
HERTZ_TABLE = {
    10: (6.6115, 0.3110),
    20: (3.8160, 0.4121),
    30: (2.7306, 0.4931),
    40: (2.1357, 0.5673),
    50: (1.7541, 0.6407),
    60: (1.4858, 0.7171),
    70: (1.2851, 0.7999),
    80: (1.1278, 0.8927),
    85: (1.0609, 0.9442),
}


@pytest.mark.parametrize("degrees", sorted(HERTZ_TABLE))
def test_hertz_coefficients_match_elliptic_integral_table(degrees):
    m, n = hertz_coefficients(math.radians(degrees))
    assert m == pytest.approx(HERTZ_TABLE[degrees][0], abs=6e-5)
    assert n == pytest.approx(HERTZ_TABLE[degrees][1], abs=6e-5)


@pytest.mark.parametrize(
    "degrees, m_ref, n_ref", [(30, 2.731, 0.493), (60, 1.486, 0.717), (80, 1.128, 0.893)]
)
def test_hertz_coefficients_classical_table(degrees, m_ref, n_ref):
    m, n = hertz_coefficients(math.radians(degrees))
    assert m == pytest.approx(m_ref, abs=6e-4)
    assert n == pytest.approx(n_ref, abs=6e-4)


def test_elliptic_integrals_known_values():
    # K(0) = E(0) = pi/2; K(0.5) = 1.854074677301372, E(0.5) = 1.350643881047675 (A&S table 17.1).
    k0, e0 = elliptic_integrals(0.0)
    assert k0 == pytest.approx(math.pi / 2, rel=1e-15)
    assert e0 == pytest.approx(math.pi / 2, rel=1e-15)
    k5, e5 = elliptic_integrals(0.5)
    assert k5 == pytest.approx(1.854074677301372, rel=1e-14)
    assert e5 == pytest.approx(1.350643881047675, rel=1e-14)


def test_sphere_on_sphere_closed_form():
    """Equal curvatures: m = n = 1 and Hertz's a = (3 N R / (4 E*))^(1/3), delta = a^2 / R."""
    radius_1, radius_2, force = 0.5, 0.3, 10e3
    material = Material()
    curvature = 1 / radius_1 + 1 / radius_2
    contact = hertz_contact(force, curvature, curvature, material)
    effective = 1 / curvature
    a = (3 * force * effective / (4 * material.contact_modulus)) ** (1 / 3)
    assert contact.m == contact.n == 1.0
    assert contact.ellipse.a == pytest.approx(a, rel=1e-12)
    assert contact.ellipse.b == pytest.approx(a, rel=1e-12)
    assert contact.approach == pytest.approx(a * a / effective, rel=1e-12)
    assert contact.peak_pressure == pytest.approx(3 * force / (2 * math.pi * a * a), rel=1e-12)


def test_contact_case_curvatures_give_published_ellipse_pressure_and_approach():
    """CONTACT examples/fastsim.ref_out: A1, B1 = 0.8464e-3, 0.2406e-2 /mm, FN = 82 kN,
    G = 82 000 N/mm^2, nu = 0.28 -> a = 8 mm, b = 4 mm, PMAX = 1223 N/mm^2, approach 9.266e-2 mm."""
    material = Material.from_shear_modulus(82000e6, 0.28)
    contact = hertz_contact(82000.0, 2 * 0.8464, 2 * 2.406, material)
    assert contact.ellipse.a == pytest.approx(8e-3, rel=2e-4)
    assert contact.ellipse.b == pytest.approx(4e-3, rel=2e-4)
    assert contact.peak_pressure / 1e6 == pytest.approx(1223.0, abs=0.5)
    assert contact.approach == pytest.approx(9.266e-5, rel=1e-3)


def test_peak_pressure_for_given_ellipse():
    """p0 = 3 N / (2 pi a b): 82 kN on a = 8 mm, b = 4 mm; CONTACT prints PMAX = 1223 N/mm^2.

    The quotient is 1223.50 N/mm^2 (formulas.md's 1223.3 is a slip); CONTACT prints the
    maximum over its cell centres, (0.2, 0.1) mm off the centre: 1222.7 -> "1223".
    """
    contact = hertz_contact(82000.0, 2 * 0.8464, 2 * 2.406, Material.from_shear_modulus(82e9, 0.28))
    a, b = contact.ellipse.a, contact.ellipse.b
    assert contact.peak_pressure == pytest.approx(3 * 82000 / (2 * math.pi * a * b), rel=1e-14)
    assert 3 * 82000 / (2 * math.pi * 8e-3 * 4e-3) / 1e6 == pytest.approx(1223.50, abs=0.005)
    assert contact.peak_pressure / 1e6 == pytest.approx(1223.0, abs=1.0)


def test_major_axis_along_smaller_curvature():
    contact = hertz_contact(50e3, 1 / 0.425, 1 / 0.3, Material())
    assert contact.ellipse.a > contact.ellipse.b
    swapped = hertz_contact(50e3, 1 / 0.3, 1 / 0.425, Material())
    assert swapped.ellipse.a == pytest.approx(contact.ellipse.b, rel=1e-12)
    assert swapped.ellipse.b == pytest.approx(contact.ellipse.a, rel=1e-12)


def test_semi_axes_scale_with_cube_root_of_force():
    one = hertz_contact(10e3, 2.0, 5.0).ellipse
    eight = hertz_contact(80e3, 2.0, 5.0).ellipse
    assert eight.a == pytest.approx(2 * one.a, rel=1e-12)
    assert eight.b == pytest.approx(2 * one.b, rel=1e-12)


def test_normal_force_from_approach_inverts_hertz():
    material = Material()
    contact = hertz_contact(54936.0, 2.35, 3.1, material)
    force, stiffness = hertz_normal_force(contact.approach, 2.35, 3.1, material)
    assert force == pytest.approx(54936.0, rel=1e-10)
    # dN/d(delta) against a central difference of the forward relation.
    h = 1e-3 * contact.approach
    up = hertz_normal_force(contact.approach + h, 2.35, 3.1, material)[0]
    down = hertz_normal_force(contact.approach - h, 2.35, 3.1, material)[0]
    assert stiffness == pytest.approx((up - down) / (2 * h), rel=1e-5)
    assert hertz_normal_force(-1e-6, 2.35, 3.1, material) == (0.0, 0.0)


@pytest.mark.parametrize(
    "force, rolling, lateral, needle",
    [
        (-1.0, 2.0, 3.0, "normal_force = -1.0"),
        (float("nan"), 2.0, 3.0, "normal_force = nan"),
        (0.0, 2.0, 3.0, "normal_force = 0.0"),
        (1e3, -0.1, 3.0, "rolling_curvature = -0.1"),
        (1e3, 2.0, 0.0, "lateral_curvature = 0.0"),
    ],
)
def test_bad_input_names_the_value(force, rolling, lateral, needle):
    with pytest.raises(ContactError, match=needle.replace("(", r"\(")):
        hertz_contact(force, rolling, lateral)


@pytest.mark.parametrize("a, b", [(0.0, 1e-3), (1e-3, -1e-3), (float("nan"), 1e-3)])
def test_ellipse_rejects_non_positive_semi_axes(a, b):
    from raildyn.contact.normal import ContactEllipse

    with pytest.raises(ContactError, match="ellipse"):
        ContactEllipse(a, b)


def test_material_checks_and_derived_modulus():
    material = Material()
    assert material.shear_modulus == pytest.approx(210e9 / 2.6)
    with pytest.raises(ParameterError, match="poisson_ratio"):
        Material(poisson_ratio=0.51)
    with pytest.raises(ParameterError, match="youngs_modulus"):
        Material(youngs_modulus=-1.0)
