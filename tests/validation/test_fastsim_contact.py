"""FASTSIM against CONTACT's examples/fastsim (tests/data/contact_fastsim, Apache-2.0).

Case: Hertz a = 8 mm, b = 4 mm, FN = 82 kN, G = 82 000 N/mm^2, nu = 0.28, mu = 0.3,
CONTACT creepages (Kalker's sign) eta = -0.000625, phi = +0.000625 /mm. In raildyn's sign
(creepage = minus the wheel's slip) that is xi_y = +0.000625, phi = -0.625 /m, and the
forces on the wheel are the same numbers: Fy, Mz as printed.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from raildyn.contact.creep import Fastsim, Friction
from raildyn.contact.creepage import Creepage
from raildyn.contact.normal import ContactEllipse, Material

DATA = Path(__file__).resolve().parents[1] / "data" / "contact_fastsim" / "fastsim.ref_out"
LOAD = 82000.0
MU = 0.3
ELLIPSE = ContactEllipse(8e-3, 4e-3)
MATERIAL = Material.from_shear_modulus(82000e6, 0.28)
CREEPAGE = Creepage(0.0, 0.000625, -0.625)
# CONTACT's printed flexibilities (mm^3/N = 1e-9 m/Pa), after its 3-to-1 blending.
CONTACT_FLEXIBILITIES = (0.4937e-13, 0.5152e-13, 0.4090e-13)


def contact_results():
    """(bound, grid) -> (Fy/(mu FN), Mz in N m) read from the reference output."""
    text = DATA.read_text()
    cases = text.split(" Case ")[1:]
    results = {}
    for case in cases:
        if "FASTSIM APPROACH" not in case:
            continue
        bound = "parabolic" if "PARABOLICAL TRACTION BOUND" in case else "elliptic"
        grid = int(re.search(r"DISCRETISATION MX,MY, DX,DY:\s+(\d+)", case).group(1))
        forces = re.search(r"FRIC.POWER\s*\n\s*(\S+)\s+(\S+)\s+(\S+)\s+(\S+)", case)
        ratios = re.search(r"PMAX\s*\n\s*(\S+)\s+(\S+)\s+(\S+)", case)
        cells = round(grid / 1.1)  # potential area scaled by 1.1: cells across the ellipse
        mz = float(forces.group(4)) * 1e-3  # N mm -> N m
        if mz > 0:  # the eighth case reverses rolling direction and spin: skip it
            continue
        results.setdefault((bound, cells), (float(ratios.group(3)), mz))
    return results


RESULTS = contact_results()


def test_reference_file_parsed():
    assert RESULTS[("parabolic", 40)][0] == pytest.approx(-0.6118)
    assert RESULTS[("elliptic", 40)][0] == pytest.approx(-0.6016)
    assert RESULTS[("parabolic", 200)][0] == pytest.approx(-0.6359)
    assert RESULTS[("elliptic", 200)][0] == pytest.approx(-0.5956)


@pytest.mark.parametrize("bound, cells", sorted(RESULTS))
def test_kalker_flexibilities_within_001(bound, cells):
    """raildyn's FASTSIM (Kalker's three flexibilities) within 0.01 in Fy/(mu N)."""
    reference, _ = RESULTS[(bound, cells)]
    model = Fastsim(bound, cells, cells, Friction.constant(MU))
    forces = model.forces(CREEPAGE, LOAD, ELLIPSE, MATERIAL)
    assert forces.lateral / (MU * LOAD) == pytest.approx(reference, abs=0.01)


@pytest.mark.parametrize("bound, cells", sorted(RESULTS))
def test_contact_flexibilities_reproduce_contact(bound, cells):
    """With CONTACT's own (blended) flexibilities the kernel is CONTACT's FASTSIM: Fy/(mu N)
    to the 4 printed digits and Mz to 0.3 %."""
    reference, moment = RESULTS[(bound, cells)]
    model = Fastsim(bound, cells, cells, Friction.constant(MU), flexibilities=CONTACT_FLEXIBILITIES)
    forces = model.forces(CREEPAGE, LOAD, ELLIPSE, MATERIAL)
    assert forces.lateral / (MU * LOAD) == pytest.approx(reference, abs=1e-4)
    assert forces.spin_moment == pytest.approx(moment, rel=3e-3)
