"""Linearisation about steady rolling with a constant axle torque at constant speed
(raildyn.studies.linear, issue 13).

Checks: the steady state found is steady (accelerations zero) and is pure rolling
without torque; with Kalker's linear law the wheel's creepage ``d_omega r / V`` is odd
and linear in the torque and does not depend on the speed (``F = f11 xi``, no working
point); Polach's law needs more creepage for the same force (saturation) and the same
for either sign; and with Kalker's law the hunting growth rate moves oddly with the
torque (the only effect left is the creep force's direction on the moving wheelset,
linear in the force), traction destabilising.
"""

import numpy as np
import pytest

from raildyn.railway.vehicles import wheelset_in_bogie
from raildyn.studies import linear

TORQUE = 5000.0  # N m
R0 = 0.42482  # rolling radius at the stand-in's contact (m), docs/validation.md
SPIN = 2 * len(linear.INDEPENDENT) - 1  # the spin rate in the reduced state


@pytest.fixture(scope="module")
def kalker():
    return wheelset_in_bogie(constant_speed=20.0, creep_model="kalker_linear")


def _creepage(model, torque, speed):
    """(longitudinal creepage, largest residual acceleration) of steady rolling: the spin
    offset's tread speed over the larger of the wheel's and the rail's speed through the
    contact (raildyn.contact.creepage's reference speed)."""
    chart = linear.SteadyRollingChart(model.rebuild(constant_speed=speed, torque=torque))
    x0 = linear.steady_rolling_offset(chart)
    residual = chart.reduced_rhs(x0)[len(linear.INDEPENDENT) :]
    slip = x0[SPIN] * R0
    return slip / max(speed, speed + slip), float(np.max(np.abs(residual)))


def test_steady_rolling_with_torque_is_steady_and_linear_in_kalker(kalker):
    xi, residual = _creepage(kalker, TORQUE, 20.0)
    assert residual < 1e-8
    assert 1e-4 < xi < 1e-2  # traction: the wheel turns faster than it rolls
    assert _creepage(kalker, -TORQUE, 20.0)[0] == pytest.approx(-xi, rel=1e-5)
    assert _creepage(kalker, TORQUE / 2, 20.0)[0] == pytest.approx(xi / 2, rel=1e-5)
    assert _creepage(kalker, TORQUE, 10.0)[0] == pytest.approx(xi, rel=1e-4)
    chart = linear.SteadyRollingChart(kalker)
    np.testing.assert_array_equal(linear.steady_rolling_offset(chart), 0.0)


def test_polach_needs_more_creepage_for_the_same_force(kalker):
    polach = kalker.rebuild(creep_model="polach")
    xi_k = _creepage(kalker, TORQUE, 20.0)[0]
    xi_p, residual = _creepage(polach, TORQUE, 20.0)
    assert residual < 1e-8
    assert xi_p > xi_k
    assert _creepage(polach, -TORQUE, 20.0)[0] == pytest.approx(-xi_p, rel=1e-4)


def test_kalker_hunting_growth_rate_moves_oddly_with_the_torque(kalker):
    sigma = {t: linear.hunting_real_part(kalker, 22.6, torque=t) for t in (-TORQUE, 0.0, TORQUE)}
    up, down = sigma[TORQUE] - sigma[0.0], sigma[-TORQUE] - sigma[0.0]
    assert up > 0.005 and down < -0.005
    assert abs(up + down) < 0.1 * (up - down)
