"""Closed-form cross-checks of the validation report (numbers from the issue and the thesis)."""

import pytest

from raildyn.errors import ParameterError
from raildyn.validation import checks


def test_rigid_rolling_acceleration_counts_the_spin_inertia():
    a = checks.rigid_rolling_acceleration(5000.0, 0.425, 11200.0, spin_inertia=112.0)
    assert a == pytest.approx(5000 / 0.425 / (11200 + 112 / 0.425**2), rel=1e-12)
    assert a == pytest.approx(0.995, abs=5e-4)
    assert checks.rigid_rolling_acceleration(5000.0, 0.425, 11200.0) == pytest.approx(1.05, 2e-3)


def test_adhesion_limited_brake_torque_is_14_knm():
    torque = checks.adhesion_brake_torque(0.3, 11200.0, 0.425)
    assert torque == pytest.approx(14.0e3, rel=1e-3)
    assert torque / 0.425 / 2 == pytest.approx(16.48e3, rel=1e-3)  # per rail (thesis)


def test_rigid_lock_times_are_inside_the_issue_bounds():
    t03 = checks.rigid_lock_time(25e3, 0.3, 11200.0, 0.425, 112.0, 25.0)
    t01 = checks.rigid_lock_time(25e3, 0.1, 11200.0, 0.425, 112.0, 25.0)
    assert t03 == pytest.approx(112 * 25 / 0.425 / (25e3 - 0.3 * 11200 * 9.81 * 0.425))
    assert t01 < 0.4 < t03 < 0.7
    with pytest.raises(ParameterError, match="brake_torque"):
        checks.rigid_lock_time(10e3, 0.3, 11200.0, 0.425, 112.0, 25.0)


def test_klingel_wavelength_of_the_reference_conicity():
    # 2 pi sqrt(0.425 x 0.57 / 0.0533) = 13.395 m
    assert checks.klingel_wavelength(0.425, 0.57, 0.0533) == pytest.approx(13.395, abs=1e-3)
