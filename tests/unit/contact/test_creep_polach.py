"""Polach's method: identities and limits of formulas.md sec. 3.1 (T-P1 .. T-P4)."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from raildyn.contact.creep import Friction, Polach, creep_model, polach_kernel
from raildyn.contact.creepage import Creepage
from raildyn.contact.kalker import kalker_coefficients
from raildyn.contact.normal import ContactEllipse, Material

# The reference contact of T-P2/T-P3: Q = 54 936 N, a = 5.643 mm, b = 4.474 mm, G = 80 769 N/mm^2.
LOAD = 54936.0
ELLIPSE = ContactEllipse(5.643e-3, 4.474e-3)
STEEL = Material()
CONSTANT = Polach(friction=Friction.constant(0.3))


def saturation_ratio(eps, k_adhesion, k_slip):
    """F / (Q mu) of step 5 for a given eps (the formula, for T-P1 and T-P4)."""
    ka = k_adhesion * eps
    return 2 / math.pi * (ka / (1 + ka * ka) + math.atan(k_slip * eps))


def pure_longitudinal_for_eps(eps, mu=0.3):
    """Longitudinal creepage giving the stress gradient eps (step 4 with c_jj = C11)."""
    c11 = kalker_coefficients(ELLIPSE.ratio, 0.3)[0]
    return eps * LOAD * mu / (0.25 * math.pi * STEEL.shear_modulus * ELLIPSE.a * ELLIPSE.b * c11)


def test_tp1_identity_at_eps_one():
    assert saturation_ratio(1.0, 1.0, 1.0) == pytest.approx(0.8183099, abs=1e-7)
    xi = pure_longitudinal_for_eps(1.0)
    forces = CONSTANT.forces(Creepage(xi, 0, 0), LOAD, ELLIPSE, STEEL)
    assert forces.longitudinal / (0.3 * LOAD) == pytest.approx(0.8183099, abs=1e-7)


def test_tp2_small_creepage_equals_kalker_linear():
    c11 = kalker_coefficients(ELLIPSE.ratio, 0.3)[0]
    forces = CONSTANT.forces(Creepage(1e-6, 0, 0), LOAD, ELLIPSE, STEEL)
    linear = STEEL.shear_modulus * ELLIPSE.a * ELLIPSE.b * c11 * 1e-6
    assert forces.longitudinal == pytest.approx(linear, rel=1e-6)
    # formulas.md: 9.27804 N from C11 rounded to 4.5499 (ours is 4.549939).
    assert forces.longitudinal == pytest.approx(9.27804, rel=1e-5)


@pytest.mark.parametrize("condition, slope", [("dry", 0.70), ("wet", 0.20)])
def test_initial_slope_of_2005_parameters_is_mean_of_k_factors(condition, slope):
    model = creep_model("polach", condition=condition)
    c11 = kalker_coefficients(ELLIPSE.ratio, 0.3)[0]
    forces = model.forces(Creepage(1e-7, 0, 0), LOAD, ELLIPSE, STEEL, speed=20.0)
    linear = STEEL.shear_modulus * ELLIPSE.a * ELLIPSE.b * c11 * 1e-7
    assert forces.longitudinal / linear == pytest.approx(slope, rel=1e-5)


def test_tp3_small_spin_equals_kalker_linear_with_positive_sign():
    c23 = kalker_coefficients(ELLIPSE.ratio, 0.3)[2]
    assert c23 == pytest.approx(1.8011, abs=1e-4)
    spin = 1e-3  # 1/m = 1e-6 /mm
    forces = CONSTANT.forces(Creepage(0, 0, spin), LOAD, ELLIPSE, STEEL)
    linear = STEEL.shear_modulus * ELLIPSE.c**3 * c23 * spin
    assert forces.lateral == pytest.approx(18.45, abs=0.01)
    assert forces.lateral == pytest.approx(linear, rel=1e-3)
    # Larger spin: Polach 1834.7 N against linear 1845.4 N (formulas.md T-P3).
    forces = CONSTANT.forces(Creepage(0, 0, 0.1), LOAD, ELLIPSE, STEEL)
    assert forces.lateral == pytest.approx(1834.7, abs=0.1)
    assert forces.longitudinal == 0.0


def test_spin_and_lateral_creepage_of_the_same_sign_add():
    lateral_only = CONSTANT.forces(Creepage(0, 1e-4, 0), LOAD, ELLIPSE, STEEL).lateral
    both = CONSTANT.forces(Creepage(0, 1e-4, 0.05), LOAD, ELLIPSE, STEEL).lateral
    opposed = CONSTANT.forces(Creepage(0, 1e-4, -0.05), LOAD, ELLIPSE, STEEL).lateral
    assert both > lateral_only > opposed


@pytest.mark.parametrize(
    "k_factors, expected", [((1.0, 1.0), 1.00000), ((1.0, 0.4), 0.98092), ((0.3, 0.1), 0.91659)]
)
def test_tp4_saturation(k_factors, expected):
    assert saturation_ratio(50.0, *k_factors) == pytest.approx(expected, abs=1e-5)
    model = Polach(*k_factors, friction=Friction.constant(0.3))
    xi = pure_longitudinal_for_eps(50.0)
    forces = model.forces(Creepage(xi, 0, 0), LOAD, ELLIPSE, STEEL)
    assert forces.longitudinal / (0.3 * LOAD) == pytest.approx(expected, abs=1e-5)


def test_friction_falls_with_slip_velocity():
    """Locked wheel at 20 m/s on a dry rail: w = 20 m/s, mu = 0.55 (0.6 e^(-12) + 0.4)."""
    model = creep_model("polach", condition="dry")
    forces = model.forces(Creepage(-1.0, 0, 0), LOAD, ELLIPSE, STEEL, speed=20.0)
    mu = 0.55 * (0.6 * math.exp(-0.6 * 20.0) + 0.4)
    c11 = kalker_coefficients(ELLIPSE.ratio, 0.3)[0]
    eps = 0.25 * math.pi * STEEL.shear_modulus * ELLIPSE.a * ELLIPSE.b * c11 / (LOAD * mu)
    assert -forces.longitudinal == pytest.approx(
        LOAD * mu * saturation_ratio(eps, 1.0, 0.4), rel=1e-12
    )


def test_zero_normal_force_gives_zero_forces():
    forces = CONSTANT.forces(Creepage(0.01, 0.01, 1.0), 0.0, ELLIPSE, STEEL)
    assert (forces.longitudinal, forces.lateral, forces.spin_moment) == (0.0, 0.0, 0.0)


def test_kernel_returns_zero_without_creepage():
    assert polach_kernel(
        LOAD, 5e-3, 4e-3, 8e10, 4.5, 4.0, 1.8, 0.0, 0.0, 0.0, 0.3, 1.0, 0.0, 20.0, 1.0, 1.0
    ) == (0.0, 0.0, 0.0)


creepage_values = st.floats(-0.05, 0.05, allow_nan=False)
spin_values = st.floats(-5.0, 5.0, allow_nan=False)


@settings(max_examples=300, deadline=None)
@given(
    xi=creepage_values,
    eta=creepage_values,
    phi=spin_values,
    load=st.floats(1e3, 2e5),
    a=st.floats(1e-3, 2e-2),
    b=st.floats(1e-3, 2e-2),
    mu=st.floats(0.05, 0.6),
    condition=st.sampled_from([None, "dry", "wet"]),
)
def test_tangential_force_never_exceeds_mu_n(xi, eta, phi, load, a, b, mu, condition):
    if condition is None:
        model = creep_model("polach", friction=mu)
        bound = mu * load
    else:
        model = creep_model("polach", condition=condition)
        bound = model.friction.static * load  # mu(w) <= mu0
    forces = model.forces(Creepage(xi, eta, phi), load, ContactEllipse(a, b), STEEL, speed=20.0)
    assert forces.tangential <= bound * (1 + 1e-12)


@settings(max_examples=100, deadline=None)
@given(xi=creepage_values, eta=creepage_values, phi=spin_values)
def test_forces_are_odd(xi, eta, phi):
    """Fx odd in xi_x, Fy odd in xi_y (with the spin reversed too: the law is odd overall),
    and with no spin Fy(-eta) = -Fy(eta) at fixed xi."""
    plus = CONSTANT.forces(Creepage(xi, eta, phi), LOAD, ELLIPSE, STEEL)
    minus_x = CONSTANT.forces(Creepage(-xi, eta, phi), LOAD, ELLIPSE, STEEL)
    assert minus_x.longitudinal == pytest.approx(-plus.longitudinal, abs=1e-9)
    assert minus_x.lateral == pytest.approx(plus.lateral, abs=1e-9)
    no_spin = CONSTANT.forces(Creepage(xi, eta, 0.0), LOAD, ELLIPSE, STEEL)
    no_spin_minus = CONSTANT.forces(Creepage(xi, -eta, 0.0), LOAD, ELLIPSE, STEEL)
    assert no_spin_minus.lateral == pytest.approx(-no_spin.lateral, abs=1e-9)
    reversed_all = CONSTANT.forces(Creepage(-xi, -eta, -phi), LOAD, ELLIPSE, STEEL)
    assert reversed_all.lateral == pytest.approx(-plus.lateral, abs=1e-9)


def test_spin_force_keeps_the_coulomb_bound():
    """Large spin on a long ellipse: the spin force added to the creepage force must not
    take |F| above mu(w) N (before the bound it reached 1.019 mu(w) N here, wet rail)."""
    model = creep_model("polach", condition="wet")
    load, speed = 42418.0, 20.0
    creepage = Creepage(0.0, 0.0078125, -2.0)
    forces = model.forces(creepage, load, ContactEllipse(0.0078125, 0.001953125), STEEL,
                          speed=speed)  # fmt: skip
    slip = speed * math.hypot(creepage.longitudinal, creepage.lateral)
    bound = model.friction.coefficient(slip) * load
    assert forces.tangential <= bound * (1 + 1e-12)
    assert forces.tangential > 0.98 * bound  # saturated: the bound is what is tested
