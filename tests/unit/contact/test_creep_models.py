"""Every creep model through the one interface: linear limit, saturation, bad input."""

from __future__ import annotations

import math
import re

import pytest

from raildyn.contact.creep import MODELS, creep_model
from raildyn.contact.creepage import Creepage
from raildyn.contact.kalker import kalker_coefficients
from raildyn.contact.normal import ContactEllipse, Material
from raildyn.errors import ContactError

LOAD = 54936.0
ELLIPSE = ContactEllipse(5.643e-3, 4.474e-3)
STEEL = Material()
MU = 0.3

# name, options, relative tolerance of the linear limit (FASTSIM: grid error at 200 cells).
CONFIGURATIONS = [
    ("kalker_linear", {"limit_to_friction": True}, 1e-12),
    ("polach", {}, 1e-6),
    ("fastsim", {"traction_bound": "elliptic", "nx": 200, "ny": 200}, 0.008),
    ("fastsim", {"traction_bound": "parabolic", "nx": 200, "ny": 200}, 0.008),
]


def linear(creepage):
    c11, c22, c23 = kalker_coefficients(ELLIPSE.ratio, STEEL.poisson_ratio)
    g, c = STEEL.shear_modulus, ELLIPSE.c
    return (
        g * c * c * c11 * creepage.longitudinal,
        g * c * c * c22 * creepage.lateral + g * c**3 * c23 * creepage.spin,
    )


def test_every_model_is_configured():
    assert {name for name, _, _ in CONFIGURATIONS} == set(MODELS)


@pytest.mark.parametrize("name, options, tolerance", CONFIGURATIONS)
@pytest.mark.parametrize(
    "creepage",
    [Creepage(1e-6, 0, 0), Creepage(0, 1e-6, 0), Creepage(0, 0, 1e-4), Creepage(-7e-7, 5e-7, 0)],
)
def test_small_creepage_agrees_with_kalker_linear(name, options, tolerance, creepage):
    """Polach with combined xi_x, xi_y uses one coefficient c_jj for both directions
    (its step 2), so there it matches Kalker only to |C11 - C22| / C11 (~10 %)."""
    if name == "polach" and creepage.longitudinal and creepage.lateral:
        c11, c22, _ = kalker_coefficients(ELLIPSE.ratio, STEEL.poisson_ratio)
        tolerance = abs(c11 - c22) / c11
    model = creep_model(name, friction=MU, **options)
    forces = model.forces(creepage, LOAD, ELLIPSE, STEEL, speed=20.0)
    fx, fy = linear(creepage)
    scale = math.hypot(fx, fy)
    assert forces.longitudinal == pytest.approx(fx, abs=tolerance * scale)
    assert forces.lateral == pytest.approx(fy, abs=tolerance * scale)


@pytest.mark.parametrize("name, options, tolerance", CONFIGURATIONS)
@pytest.mark.parametrize(
    "creepage",
    [Creepage(0.3, 0, 0), Creepage(0, -0.3, 0), Creepage(-0.2, 0.2, 0), Creepage(-1.0, 0, 0)],
)
def test_large_creepage_saturates_at_mu_n(name, options, tolerance, creepage):
    """Full sliding: |F| -> mu N (Polach: within 0.5 % at these eps ~ 10^2; FASTSIM: the
    discrete pressure integrates to N within its grid error)."""
    model = creep_model(name, friction=MU, **options)
    forces = model.forces(creepage, LOAD, ELLIPSE, STEEL, speed=20.0)
    assert forces.tangential == pytest.approx(MU * LOAD, rel=0.005)
    assert forces.tangential <= MU * LOAD * (1 + 0.005)
    # The force on the wheel points along the creepage.
    assert forces.longitudinal * creepage.longitudinal >= 0
    assert forces.lateral * creepage.lateral >= 0


@pytest.mark.parametrize("name", MODELS)
def test_zero_normal_force_gives_zero_forces(name):
    forces = creep_model(name, friction=MU).forces(Creepage(0.01, 0.01, 1.0), 0.0, ELLIPSE, STEEL)
    assert (forces.longitudinal, forces.lateral, forces.spin_moment) == (0.0, 0.0, 0.0)


@pytest.mark.parametrize("name", MODELS)
def test_bad_input_raises_contact_error_naming_the_value(name):
    model = creep_model(name, friction=MU)
    with pytest.raises(ContactError, match=re.escape("normal_force = -1.0")):
        model.forces(Creepage(0.01, 0, 0), -1.0, ELLIPSE, STEEL)
    with pytest.raises(ContactError, match=r"friction = 0\.0"):
        model.forces(Creepage(0.01, 0, 0), LOAD, ELLIPSE, STEEL, friction=0.0)
    with pytest.raises(ContactError, match=re.escape("friction = -0.2")):
        model.forces(Creepage(0.01, 0, 0), LOAD, ELLIPSE, STEEL, friction=-0.2)
    with pytest.raises(ContactError, match=re.escape("creepage.longitudinal = nan")):
        model.forces(Creepage(float("nan"), 0, 0), LOAD, ELLIPSE, STEEL)
    with pytest.raises(ContactError, match=re.escape("ellipse.b = 0.0")):
        model.forces(Creepage(0.01, 0, 0), LOAD, ContactEllipse(1e-3, 0.0), STEEL)


def test_unknown_model_and_condition():
    with pytest.raises(ContactError, match="'coulomb'"):
        creep_model("coulomb")
    with pytest.raises(ContactError, match="'icy'"):
        creep_model("polach", condition="icy")


def test_kalker_linear_is_linear_without_limit():
    model = creep_model("kalker_linear")
    forces = model.forces(Creepage(0.1, 0, 0), LOAD, ELLIPSE, STEEL)
    assert forces.longitudinal == pytest.approx(linear(Creepage(0.1, 0, 0))[0], rel=1e-12)
