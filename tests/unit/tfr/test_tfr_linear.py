"""Linear TFR analysis against the closed forms of formulas.md §5 (Wickens-type model)."""

import numpy as np
import pytest

from raildyn.railway.vehicles.parameters import SpringDamper, Suspension, WheelsetInBogieParameters
from raildyn.tfr import linear
from raildyn.tfr.model import TFRModel
from raildyn.tfr.tables import REFERENCE_CONTACT, conical_table

CONICITY = 0.054
R0 = 0.425
L0 = 0.57
AB = REFERENCE_CONTACT["semi_axis_a"] * REFERENCE_CONTACT["semi_axis_b"]
F11 = REFERENCE_CONTACT["shear_modulus"] * AB * REFERENCE_CONTACT["c11"]
F22 = REFERENCE_CONTACT["shear_modulus"] * AB * REFERENCE_CONTACT["c22"]
KY = 2 * 8e4
KPSI = 2 * 20e4 * 0.35**2


def two_dof_model(**kwargs):
    """Wheelset on undamped springs to a frame moving straight: the model of §5."""
    undamped = Suspension(SpringDamper(20e4, 0.0), SpringDamper(8e4, 0.0), SpringDamper(5e4, 0.0))
    return TFRModel(
        conical_table(CONICITY, nominal_radius=R0, half_contact_distance=L0),
        WheelsetInBogieParameters(suspension=undamped),
        frame_fixed=True,
        spin=False,
        **kwargs,
    )


def test_state_matrix_equals_the_two_dof_equations():
    v = 20.0
    a = linear.state_matrix(two_dof_model(), v)
    m, i = 1200.0, 720.0
    expected = np.array(
        [
            [0, 0, 1, 0],
            [0, 0, 0, 1],
            [-KY / m, 2 * F22 / m, -2 * F22 / (m * v), 0],
            [-2 * F11 * CONICITY * L0 / (R0 * i), -KPSI / i, 0, -2 * F11 * L0**2 / (i * v)],
        ]
    )
    np.testing.assert_allclose(a, expected, rtol=1e-6, atol=1e-6)


def test_eigenvalues_are_the_roots_of_the_quartic():
    v = 17.0
    m, i = 1200.0, 720.0
    quartic = [
        i * m * v**2,
        2 * v * (i * F22 + m * F11 * L0**2),
        v**2 * (i * KY + m * KPSI) + 4 * F11 * F22 * L0**2,
        2 * v * (F11 * L0**2 * KY + F22 * KPSI),
        v**2 * (4 * F11 * F22 * L0 * CONICITY / R0 + KY * KPSI),
    ]
    roots = np.sort_complex(np.roots(quartic))
    eig = np.sort_complex(np.linalg.eigvals(linear.state_matrix(two_dof_model(), v)))
    np.testing.assert_allclose(eig, roots, rtol=1e-6)


def test_critical_speed_with_the_frame_held_straight_matches_the_closed_form():
    closed = linear.wickens_critical_speed(F11, F22, CONICITY, R0, L0, 1200.0, 720.0, KY, KPSI)
    # formulas.md §5 check value for the reference-case numbers
    assert closed == pytest.approx(20.39, abs=0.005)
    found = linear.critical_speed(two_dof_model(), speed_range=(5.0, 60.0))
    assert found == pytest.approx(closed, rel=0.01)
    # and the largest real part indeed changes sign there
    assert linear.largest_real_part(two_dof_model(), 0.98 * closed) < 0.0
    assert linear.largest_real_part(two_dof_model(), 1.02 * closed) > 0.0


def test_hunting_wavelength_tends_to_klingel():
    # Large creep coefficients: the hunting mode is Klingel's kinematic oscillation.
    modes = linear.modes(two_dof_model(), 15.0)
    klingel = 2 * np.pi * np.sqrt(R0 * L0 / CONICITY)
    assert modes.wavelength[modes.hunting()] == pytest.approx(klingel, rel=0.03)


def test_full_model_modes_have_the_wheelset_and_frame_in_antiphase_at_15_m_s():
    model = TFRModel(conical_table(CONICITY))
    modes = linear.modes(model, 15.0)
    k = modes.hunting()
    shape = modes.shapes[:, k]
    phase = np.angle(shape[2] / shape[0], deg=True)
    # the thesis (Fig. 4.9) reports the frame lagging the wheelset by about 180 degrees
    assert abs(abs(phase) - 180.0) < 45.0
    assert modes.damping_ratio[k] > 0.0


def test_critical_speed_reports_none_when_stable_over_the_range():
    assert linear.critical_speed(two_dof_model(), speed_range=(2.0, 15.0), grid=10) is None
