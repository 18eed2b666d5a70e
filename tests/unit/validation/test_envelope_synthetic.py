"""The hunting-envelope estimator on synthetic signals with known time-varying growth
rate and frequency (issue 13: is the variable-speed turning speed a method artefact?).

* a prescribed envelope ``exp(int sigma dt)`` with ``sigma = c (V(t) - V_c)`` and a
  frequency proportional to the speed, under a ramp of +-1 m/s^2: the estimator reads
  ``sigma`` and the turn at ``V_c`` (no lag from the 6-peak window, no artefact of the
  changing frequency);
* the slowly varying oscillator ``x'' + omega(t)^2 x = 0`` (``omega ~ V``): its
  displacement amplitude goes as ``omega^-1/2``, so the estimator reads
  ``-(1/2) (dV/dt) / V`` (the adiabatic invariant ``E / omega``), and the WKB drift
  coefficient of :func:`raildyn.studies.linear.drift_of` is ``-1 / (2 V)``; a
  first-order system ``x' = V B x`` (the kinematic wheelset: a fixed wavelength)
  has no drift;
* :func:`raildyn.studies.critical_speed.predicted_envelope_growth`: a ramp across a
  curve's onset is read at the onset; a step from a decaying to a growing curve is read
  after the step, within the estimator's window.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from raildyn.scenarios.summaries import envelope_growth
from raildyn.studies import linear
from raildyn.studies.critical_speed import (
    HuntingCurve,
    predicted_envelope_growth,
    synthetic_oscillation,
)

WAVELENGTH = 13.9  # m, the stand-in's hunting wavelength
SLOPE = 0.025  # d sigma / dV (1/m) near the onset
ONSET = 22.6  # m/s


def _ramp(start_speed, acceleration, t_end=14.0, dt=0.005):
    t = np.arange(0.0, t_end, dt)
    return t, start_speed + acceleration * t


@pytest.mark.parametrize("start_speed, acceleration", [(32.0, -1.0), (15.0, 1.0)])
def test_prescribed_envelope_and_frequency_are_read_without_bias(start_speed, acceleration):
    t, v = _ramp(start_speed, acceleration)
    sigma = SLOPE * (v - ONSET)
    y = synthetic_oscillation(t, sigma, 2 * np.pi * v / WAVELENGTH, phase=0.4)
    found = envelope_growth(t, y, v)
    np.testing.assert_allclose(found.growth_rate, SLOPE * (found.speed - ONSET), atol=2e-3)
    (turn,) = found.turning_speeds
    assert turn[0] == pytest.approx(ONSET, abs=0.05)
    assert turn[1] == ("growing->decaying" if acceleration < 0 else "decaying->growing")


def test_slowly_varying_oscillator_amplitude_follows_the_adiabatic_invariant():
    acceleration, start_speed = -1.0, 32.0

    def omega(t):
        return 2 * np.pi * (start_speed + acceleration * t) / WAVELENGTH

    def rhs(t, x):
        return [x[1], -(omega(t) ** 2) * x[0]]

    t = np.arange(0.0, 12.0, 0.005)
    sol = solve_ivp(rhs, (0.0, t[-1]), [0.0, 1.0], t_eval=t, rtol=1e-10, atol=1e-12)
    v = start_speed + acceleration * t
    found = envelope_growth(t, sol.y[0], v)
    expected = -0.5 * acceleration / found.speed  # d ln A/dt = -(1/2) omega'/omega
    np.testing.assert_allclose(found.growth_rate, expected, rtol=0.05)


def test_wkb_drift_coefficient_of_second_and_first_order_systems():
    def oscillator(v):
        w = 2 * np.pi * v / WAVELENGTH
        return np.array([[0.0, 1.0], [-(w**2), -0.01]])

    drift = linear.drift_of(oscillator, 20.0)
    assert drift.kappa == pytest.approx(-1.0 / (2 * 20.0), rel=1e-4)
    k = 2 * np.pi / WAVELENGTH
    kinematic = np.array([[-0.01, 1.0], [-(k**2), 0.0]])  # y' = V psi, psi' = -k^2 V y
    drift = linear.drift_of(lambda v: v * kinematic, 20.0)
    assert drift.kappa == pytest.approx(0.0, abs=1e-9)
    assert drift.growth_rate == pytest.approx(-0.01 * 20.0 / 2, rel=1e-3)


def _curve(torque, onset):
    speeds = np.arange(15.0, 35.0, 1.0)
    values = SLOPE * (speeds - onset) + 1j * 2 * np.pi * speeds / WAVELENGTH
    return HuntingCurve(torque, speeds, values)


def test_prediction_reads_the_onset_of_a_ramp_and_lags_a_step():
    t, v = _ramp(32.0, -1.0)
    ramp = predicted_envelope_growth(t, v, np.zeros_like(t), [_curve(0.0, ONSET)])
    (turn,) = ramp.turning_speeds
    assert turn[0] == pytest.approx(ONSET, abs=0.05)
    # traction from 20 m/s: decaying (onset 22.6) until a step to a torque whose onset
    # (19.1 m/s) is below the speed; the estimator turns while its window straddles it
    t = np.arange(0.0, 10.0, 0.005)
    step = 2.5
    v = 20.0 + np.maximum(t - step, 0.0)
    torque = np.where(t >= step, 5000.0, 0.0)
    curves = [_curve(0.0, ONSET), _curve(5000.0, 19.1)]
    found = predicted_envelope_growth(t, v, torque, curves)
    (turn,) = found.turning_speeds
    window = 6 * 0.5 * WAVELENGTH / 20.0  # six half-periods
    assert 20.0 < turn[0] < 20.0 + window
    assert turn[1] == "decaying->growing"
