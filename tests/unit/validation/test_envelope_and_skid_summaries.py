"""The summaries of the variable-speed and skid cases, on signals with known answers.

* a decaying/growing sinusoid ``A exp(s t) sin(2 pi f t)``: :func:`lateral_response`
  returns ``f`` and ``s``; an aperiodic ``exp(s t)`` gives no frequency and ``s``;
* a hunting envelope that obeys ``d ln A / dt = c (V(t) - V_c)`` under a speed ramp
  (the slow-ramp envelope equation): :func:`envelope_growth_against_speed` finds
  ``V_c`` and the growth rate ``c (V - V_c)``.
"""

from __future__ import annotations

import numpy as np
import pytest

from raildyn.errors import ParameterError
from raildyn.scenarios.summaries import envelope_growth_against_speed, lateral_response


class FakeResults:
    """The few members of :class:`raildyn.results.Results` the summaries read."""

    def __init__(self, time, lateral, speed=None, yaw=None, events=""):
        self.time = np.asarray(time, float)
        self._series = {
            "wheelset lateral displacement": np.asarray(lateral, float),
            "forward speed": np.full_like(self.time, 20.0) if speed is None else speed,
            "wheelset yaw angle": np.zeros_like(self.time) if yaw is None else yaw,
        }
        self.attrs = {"events": events, "disturbance_equilibrium": 0.0}

    def series(self, name):
        return self._series[name]


def test_oscillating_response_frequency_and_growth():
    t = np.arange(0.0, 12.0, 0.005)
    y = 1e-3 * np.exp(0.15 * t) * np.sin(2 * np.pi * 0.2 * t + 0.3)
    yaw = 1e-4 * t
    events = f"wheel lock@1; speed floor@{float(t[-1])!r}"
    found = lateral_response(FakeResults(t, y, yaw=yaw, events=events), 0.0)
    assert found.oscillating
    assert found.frequency == pytest.approx(0.2, rel=2e-3)
    # peaks of exp(s t) sin(w t) sit where tan(w t) = w / s: equally spaced, so exact slope
    assert found.growth_rate == pytest.approx(0.15, rel=1e-3)
    assert found.yaw_trend == pytest.approx(1e-4, rel=1e-9)
    assert found.end_event == "speed floor"


def test_aperiodic_divergence_has_no_frequency():
    t = np.arange(2.0, 3.0, 0.005)
    y = -2e-3 * np.exp(0.9 * (t - 2.0))
    found = lateral_response(FakeResults(t, y), 2.0)
    assert not found.oscillating and found.frequency is None
    assert found.growth_rate == pytest.approx(0.9, rel=1e-9)
    assert found.largest_lateral == pytest.approx(y[-1])
    assert found.end_event is None


def test_bad_window_is_a_parameter_error():
    t = np.linspace(0.0, 1.0, 11)
    with pytest.raises(ParameterError, match="start"):
        lateral_response(FakeResults(t, np.sin(t)), 2.0)
    with pytest.raises(ParameterError, match="window_peaks"):
        envelope_growth_against_speed(FakeResults(t, np.sin(t)), 0.0, window_peaks=2)


@pytest.mark.parametrize("acceleration", [-1.0, 1.0])
def test_envelope_turns_at_the_speed_where_the_growth_rate_vanishes(acceleration):
    """Braking from 32 m/s or traction from 18 m/s at 1 m/s^2 through V_c = 22.6 m/s, with
    sigma(V) = 0.03 (V - V_c) 1/s and a 13.8 m wavelength (f = V / 13.8)."""
    dt = 0.002
    t = np.arange(0.0, 14.0, dt)
    v0 = 32.0 if acceleration < 0 else 18.0
    speed = v0 + acceleration * t
    critical, slope = 22.6, 0.03
    log_amplitude = np.cumsum(slope * (speed - critical)) * dt
    phase = 2 * np.pi * np.cumsum(speed / 13.8) * dt
    y = 1e-3 * np.exp(log_amplitude) * np.sin(phase)
    growth = envelope_growth_against_speed(FakeResults(t, y, speed=speed), 0.0)
    kind = "growing->decaying" if acceleration < 0 else "decaying->growing"
    assert [k for _, k in growth.turning_speeds] == [kind]
    # the sampled peaks sit within dt of the true ones: 0.05 m/s on V_c
    assert growth.turning_speeds[0][0] == pytest.approx(critical, abs=0.05)
    np.testing.assert_allclose(growth.growth_rate, slope * (growth.speed - critical), atol=5e-3)
