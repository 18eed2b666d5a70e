"""FASTSIM: Kalker's 1982 normalised cases and properties of the grid version."""

from __future__ import annotations

import pytest

from raildyn.contact.creep import Fastsim, Friction, fastsim_kalker1982
from raildyn.contact.creep.fastsim import kalker_flexibilities
from raildyn.contact.creepage import Creepage
from raildyn.contact.kalker import kalker_coefficients
from raildyn.contact.normal import ContactEllipse, Material
from raildyn.errors import ContactError

# Kalker 1982 (VSD 11), as listed in criogenox/C_Cpp-version_FastSim_Algo_Railway test/test.cpp
# (formulas.md sec. 3.2): (ux, uy, fx, fy, TOL) -> (Tx, Ty) with mx = my = 5.
KALKER_1982 = [
    ((0.0, -2.0, 2.0, 4.0, 3.0), (0.0, 0.1843)),
    ((0.0, -2.0, 2.0, 4.0, 0.09), (0.0, 0.1850)),
    ((1.0, -2.0, 2.0, 4.0, 0.09), (0.5720, 0.1838)),
    ((1.0, -2.0, 2.0, 4.0, 3.0), (0.5684, 0.1857)),
    ((1.0, -2.0, 2.0, 1.0, 0.09), (0.4530, 0.8299)),
]


@pytest.mark.parametrize("inputs, expected", KALKER_1982)
def test_kalker_1982_normalised_cases(inputs, expected):
    ux, uy, fx, fy, tol = inputs
    tx, ty = fastsim_kalker1982(ux, uy, fx, fy, 5, 5, tol)
    # The listing reports the longitudinal result with the opposite sign (-Tx): the traction
    # returned here opposes the slip, the paper's Tx is along ux.
    assert -tx == pytest.approx(expected[0], abs=1.5e-3)
    assert ty == pytest.approx(expected[1], abs=1.5e-3)


ELLIPSE = ContactEllipse(6e-3, 4e-3)
STEEL = Material()
LOAD = 60e3


@pytest.mark.parametrize("bound", ["elliptic", "parabolic"])
def test_linear_limit_converges_to_kalker(bound):
    """At vanishing creepage FASTSIM with Kalker's flexibilities is Kalker's linear theory;
    the grid error is O(1/n), about 1.6/n: 4 % at 40 cells, 0.65 % at 200, 0.13 % at 1000."""
    c11, c22, c23 = kalker_coefficients(ELLIPSE.ratio, 0.3)
    g, c = STEEL.shear_modulus, ELLIPSE.c
    for n, tolerance in ((40, 0.045), (200, 0.008), (1000, 0.0015)):
        model = Fastsim(bound, n, n, Friction.constant(0.3))
        fx = model.forces(Creepage(1e-7, 0, 0), LOAD, ELLIPSE, STEEL).longitudinal
        fy = model.forces(Creepage(0, 1e-7, 0), LOAD, ELLIPSE, STEEL).lateral
        fs = model.forces(Creepage(0, 0, 1e-5), LOAD, ELLIPSE, STEEL).lateral
        assert fx == pytest.approx(g * c * c * c11 * 1e-7, rel=tolerance)
        assert fy == pytest.approx(g * c * c * c22 * 1e-7, rel=tolerance)
        assert fs == pytest.approx(g * c**3 * c23 * 1e-5, rel=tolerance)


@pytest.mark.parametrize("bound", ["elliptic", "parabolic"])
def test_full_slip_reaches_mu_n(bound):
    """At large creepage almost every cell slides: the force tends to mu N (the discrete
    pressure integrates to N within the grid error, 1 % at 100 cells)."""
    model = Fastsim(bound, 100, 100, Friction.constant(0.3))
    forces = model.forces(Creepage(0.5, 0, 0), LOAD, ELLIPSE, STEEL)
    assert forces.longitudinal == pytest.approx(0.3 * LOAD, rel=0.01)
    assert forces.tangential <= 0.3 * LOAD * 1.01


def test_forces_are_odd_in_creepage():
    model = Fastsim("elliptic", 30, 30, Friction.constant(0.3))
    plus = model.forces(Creepage(2e-3, -1e-3, 0.5), LOAD, ELLIPSE, STEEL)
    minus = model.forces(Creepage(-2e-3, 1e-3, -0.5), LOAD, ELLIPSE, STEEL)
    assert minus.longitudinal == pytest.approx(-plus.longitudinal, rel=1e-12)
    assert minus.lateral == pytest.approx(-plus.lateral, rel=1e-12)
    assert minus.spin_moment == pytest.approx(-plus.spin_moment, rel=1e-12)


def test_spin_moment_of_lateral_creepage_is_the_simplified_theory_value():
    """Small lateral creepage: Mz = int x p_y = -xi_y pi a^3 b / (4 L2)
    = -(3 pi / 32) G a^2 b C22 xi_y, negative as Kalker's -G c^3 C23 xi_y (creepage.py).

    The simplified theory does not reproduce Kalker's coupling coefficient: here its
    moment is 0.76 of -G c^3 C23 xi_y (a known limitation of FASTSIM, not a grid error).
    """
    _c11, c22, c23 = kalker_coefficients(ELLIPSE.ratio, 0.3)
    g, a, b = STEEL.shear_modulus, ELLIPSE.a, ELLIPSE.b
    model = Fastsim("elliptic", 200, 200, Friction.constant(0.3))
    forces = model.forces(Creepage(0, 1e-7, 0), LOAD, ELLIPSE, STEEL)
    simplified = -(3 * 3.141592653589793 / 32) * g * a * a * b * c22 * 1e-7
    assert forces.spin_moment == pytest.approx(simplified, rel=2e-3)
    kalker = -g * ELLIPSE.c**3 * c23 * 1e-7
    assert forces.spin_moment / kalker == pytest.approx(0.76, abs=0.01)


def test_flexibilities_formula():
    l1, l2, l3 = kalker_flexibilities(ELLIPSE, STEEL)
    c11, c22, c23 = kalker_coefficients(ELLIPSE.ratio, 0.3)
    g, a, b = STEEL.shear_modulus, ELLIPSE.a, ELLIPSE.b
    assert l1 == pytest.approx(8 * a / (3 * c11 * g))
    assert l2 == pytest.approx(8 * a / (3 * c22 * g))
    assert l3 == pytest.approx(3.141592653589793 * a * (a / b) ** 0.5 / (4 * c23 * g))


def test_bad_options():
    with pytest.raises(ContactError, match="traction_bound"):
        Fastsim("square")
    with pytest.raises(ContactError, match="nx"):
        Fastsim(nx=0)
