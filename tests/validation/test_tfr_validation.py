"""TFR model against closed forms, the reference text and the inertial-frame model."""

import numpy as np
import pytest

from raildyn.railway.vehicles.parameters import SpringDamper, Suspension, WheelsetInBogieParameters
from raildyn.tfr import linear
from raildyn.tfr.creep_laws import creep_law
from raildyn.tfr.model import TFRModel
from raildyn.tfr.tables import CHANNELS, REFERENCE_CONTACT, conical_table


def test_critical_speed_of_the_wheelset_on_springs_to_a_straight_frame():
    """formulas.md §5: 20.39 m/s for the reference-case numbers.

    Inputs: f11 = G a b C11, f22 = G a b C22 with the Hertz ellipse of the reference
    contact (a = 5.643 mm, b = 4.474 mm, G = 80.769 GPa, C11 = 4.5499, C22 = 4.0813 at
    a/b = 1.261, nu = 0.3), lambda = 0.054, r0 = 0.425 m, l0 = 0.57 m, m = 1200 kg,
    I = 720 kg m^2, ky = 2 x 8e4 N/m, kpsi = 2 x 20e4 x 0.35^2 N m/rad, no damping.
    """
    ab = REFERENCE_CONTACT["semi_axis_a"] * REFERENCE_CONTACT["semi_axis_b"]
    g = REFERENCE_CONTACT["shear_modulus"]
    closed = linear.wickens_critical_speed(
        g * ab * REFERENCE_CONTACT["c11"], g * ab * REFERENCE_CONTACT["c22"],
        0.054, 0.425, 0.57, 1200.0, 720.0, 2 * 8e4, 2 * 20e4 * 0.35**2,
    )  # fmt: skip
    assert closed == pytest.approx(20.39, abs=0.01)
    undamped = Suspension(SpringDamper(20e4, 0.0), SpringDamper(8e4, 0.0), SpringDamper(5e4, 0.0))
    model = TFRModel(
        conical_table(0.054),
        WheelsetInBogieParameters(suspension=undamped),
        frame_fixed=True,
        spin=False,
    )
    assert linear.critical_speed(model, (5.0, 60.0)) == pytest.approx(closed, rel=0.01)


@pytest.fixture(scope="module")
def reference_model():
    from raildyn.studies.compare import reference_table

    table, _ = reference_table()
    return TFRModel(table, creep=creep_law("polach"))


def test_kinematic_wavelength_of_the_reference_profiles(reference_model):
    """Slow, softly held wheelset: Klingel's kinematic wavelength 2 pi sqrt(r0 l0 / lambda),
    lengthened by sqrt(1 + r0 dphi/dy): the wheelset's roll rate phi' = (dphi/dy) y'
    moves the contact points (a radius r below the axle) laterally by r phi', which
    Klingel's derivation leaves out (Wickens 2003, ch. 2, with roll)."""
    table = reference_model.table
    soft = Suspension(SpringDamper(1.0, 0.0), SpringDamper(1.0, 0.0), SpringDamper(5e4, 0.0))
    model = TFRModel(table, WheelsetInBogieParameters(suspension=soft), frame_fixed=True)
    r0, l0, lam = table.nominal_radius, table.half_contact_distance(), table.linear_conicity()
    _, slope = table.evaluate(0.0)
    roll_slope = slope[list(CHANNELS).index("roll")]
    klingel = 2 * np.pi * np.sqrt(r0 * l0 / lam)
    modes = linear.modes(model, 2.0)
    k = modes.hunting()
    assert modes.wavelength[k] == pytest.approx(klingel * np.sqrt(1 + r0 * roll_slope), rel=2e-3)


def test_hunting_of_the_reference_case_at_15_m_s_is_near_vampire(reference_model):
    # Reference text, Fig. 4.10: VAMPIRE (a TFR code) 14 m, 1.07 Hz at 15 m/s (RBD
    # 13.25 m, 1.13 Hz). The measured LW2 profile is not public; the stand-in reference
    # profiles give lambda = 0.053, so agreement within 5 % is what the geometry allows.
    modes = linear.modes(reference_model, 15.0)
    k = modes.hunting()
    assert modes.wavelength[k] == pytest.approx(14.0, rel=0.05)
    assert modes.frequency[k] == pytest.approx(1.07, rel=0.05)
    assert modes.damping_ratio[k] > 0.0  # stable at 15 m/s, as in the thesis


def test_two_formulations_agree_at_15_m_s(tmp_path):
    """The issue's acceptance test: wavelength within 3 %, peak lateral within 10 %."""
    pytest.importorskip("raildyn.simulation", reason="inertial-frame model not available yet")
    from raildyn.studies.compare import compare

    result = compare("v15", tmp_path, critical_speed=False)
    assert result.inertial.results is not None, result.inertial.note
    assert not result.inertial.results.partial, result.inertial.note
    inertial, tfr = result.inertial.metrics, result.tfr.metrics
    assert tfr["wavelength"] == pytest.approx(inertial["wavelength"], rel=0.03)
    key = "peak wheelset lateral displacement"
    assert tfr[key] == pytest.approx(inertial[key], rel=0.10)
