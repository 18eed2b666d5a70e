"""Oscillation metrics on synthetic signals of known frequency, damping, growth and phase.

Tolerances come from the discretisation (sample interval h), not from trial:
* a zero crossing located by linear interpolation between samples h apart is off
  by at most h^2/8 max|y''| / |y'| over that step; for y = A exp(-a t) sin(w t + p),
  y'' = A exp(-a t) ((a^2 - w^2) sin - 2 a w cos) and |sin| <= w h within a step of
  the zero, |y'| ~ A exp(-a t) w, so each crossing is within h^2/8 (2 a + (w^2 + a^2) h)
  (x 1.1 for the variation of y' and of the envelope over one step), and a
  frequency from crossings spanning a time S is within twice that times f / S;
* a peak refined by the parabola through three samples errs, relative to its
  value, by at most (w h)^4 (the quartic Taylor term of the sampled cosine near
  its vertex, with margin), so a least-squares envelope slope over peaks spanning
  S is within 4 (w h)^4 / S, and the damping ratio within the same relative
  order.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from raildyn.errors import ParameterError
from raildyn.results import metrics
from raildyn.results.metrics import InsufficientOscillationError

H = 0.01  # sample interval (s)
T = np.arange(0.0, 12.0, H)


def damped_sine(frequency, zeta, amplitude=0.005, phase=0.3, t=T):
    """exp(-zeta wn t) sin(wd t + phase) with damped frequency ``frequency`` (Hz)."""
    wd = 2.0 * np.pi * frequency
    wn = wd / np.sqrt(1.0 - zeta**2)
    return amplitude * np.exp(-zeta * wn * t) * np.sin(wd * t + phase), zeta * wn, wd


def crossing_frequency_tolerance(frequency, decay_rate, span, omega=None):
    omega = 2.0 * np.pi * frequency if omega is None else omega
    per_crossing = 1.1 * H**2 / 8.0 * (2.0 * decay_rate + (omega**2 + decay_rate**2) * H)
    return frequency * 2.0 * per_crossing / span


def envelope_tolerance(omega, span):
    return 4.0 * (omega * H) ** 4 / span


# ------------------------------------------------------------------ crossings
def test_zero_crossings_of_a_sine_are_at_its_zeros():
    f = 1.13
    y = np.sin(2 * np.pi * f * T)
    up = metrics.zero_crossings(T, y, direction="up")
    down = metrics.zero_crossings(T, y, direction="down")
    # t = 0 itself is a sample at exactly zero with y rising: counted once (zero = positive),
    # as the crossing from "negative" never happened: the first up-crossing is the next one.
    np.testing.assert_allclose(up, np.arange(1, up.size + 1) / f, atol=H**2 * (2 * np.pi * f))
    np.testing.assert_allclose(down, (np.arange(down.size) + 0.5) / f, atol=H**2 * 2 * np.pi * f)
    both = metrics.zero_crossings(T, y)
    assert both.size == up.size + down.size
    with pytest.raises(ParameterError, match="direction"):
        metrics.zero_crossings(T, y, direction="sideways")


def test_crossings_about_an_equilibrium():
    y = 0.01 + 0.002 * np.sin(2 * np.pi * T)
    assert metrics.dominant_frequency(T, y, equilibrium=0.01) == pytest.approx(1.0, abs=1e-9)
    with pytest.raises(InsufficientOscillationError, match="0 zero crossings"):
        metrics.dominant_frequency(T, y)  # about 0 it never crosses


# ------------------------------------------------------------------ frequency
@pytest.mark.parametrize(("frequency", "zeta"), [(1.13, 0.08), (1.89, 0.03), (0.5, 0.2)])
def test_frequency_of_a_damped_sine_from_zero_crossings(frequency, zeta):
    y, decay, _ = damped_sine(frequency, zeta)
    crossings = metrics.zero_crossings(T, y)
    span = crossings[-1] - crossings[0]
    measured = metrics.dominant_frequency(T, y)
    assert measured == pytest.approx(
        frequency, abs=crossing_frequency_tolerance(frequency, decay, span)
    )


@pytest.mark.parametrize("frequency", [0.83, 1.07, 1.13, 1.79, 1.89])
def test_frequency_of_a_steady_sine_from_the_spectrum(frequency):
    y = 0.004 * np.sin(2 * np.pi * frequency * T + 0.7)
    # Gaussian (log-parabolic) interpolation of a Hann-windowed peak sampled at 8x
    # zero padding: bias below 0.2 % of the padded bin (scan of 0.8..2 Hz: < 0.13 %).
    n_fft = 8 * (1 << int(np.ceil(np.log2(T.size))))
    padded_bin = 1.0 / (n_fft * H)
    measured = metrics.dominant_frequency(T, y, method="fft")
    assert measured == pytest.approx(frequency, abs=2e-3 * padded_bin)


def test_fft_needs_uniform_sampling_and_a_known_method():
    t = np.sort(np.random.default_rng(1).uniform(0, 10, 500))
    with pytest.raises(ParameterError, match="uniform"):
        metrics.dominant_frequency(t, np.sin(t), method="fft")
    with pytest.raises(ParameterError, match="method"):
        metrics.dominant_frequency(T, np.sin(T), method="wavelet")


def test_wavelength_is_speed_over_frequency():
    # The thesis' 15 m/s case: 1.13 Hz <-> 13.27 m; a distance that is not proportional to
    # time (accelerating) must still give the spatial period.
    speed, frequency = 15.0, 1.13
    y, decay, _ = damped_sine(frequency, 0.08)
    distance = speed * T
    expected = speed / frequency
    # s = V t: the crossings in distance are V times those in time, same relative error
    crossings = metrics.zero_crossings(T, y)
    relative = crossing_frequency_tolerance(frequency, decay, crossings[-1] - crossings[0])
    tolerance = expected * relative / frequency
    assert metrics.wavelength(distance, y) == pytest.approx(expected, abs=tolerance)
    # Spatially periodic signal on an accelerating wheelset: y = sin(2 pi s / L).
    s = 10.0 * T + 0.5 * 1.0 * T**2
    wave = 13.25
    y_space = np.sin(2 * np.pi * s / wave)
    ds_max = float(np.max(np.diff(s)))
    assert metrics.wavelength(s, y_space) == pytest.approx(wave, abs=ds_max**2 / wave)


def test_wavelength_needs_forward_motion():
    s = np.concatenate((np.linspace(0, 10, 50), np.linspace(10, 5, 50)))
    with pytest.raises(ParameterError, match=r"distance\[50\]"):
        metrics.wavelength(s, np.sin(np.arange(100)))


# ------------------------------------------------------------------ damping
@pytest.mark.parametrize(("frequency", "zeta"), [(1.13, 0.08), (1.89, 0.03), (0.8, 0.15)])
def test_damping_ratio_growth_rate_and_decrement_of_a_damped_sine(frequency, zeta):
    y, decay, wd = damped_sine(frequency, zeta)
    peaks = metrics.oscillation_peaks(T, y)
    span = peaks.times[-1] - peaks.times[0]
    tol = envelope_tolerance(wd, span)
    assert metrics.growth_rate(T, y) == pytest.approx(-decay, abs=tol)
    delta = decay * 2 * np.pi / wd  # exact log decrement of the mode
    assert metrics.logarithmic_decrement(T, y) == pytest.approx(delta, abs=tol * 2 * np.pi / wd)
    assert metrics.damping_ratio(T, y) == pytest.approx(zeta, rel=tol / decay)


def test_peaks_alternate_and_lie_on_the_envelope():
    y, decay, wd = damped_sine(1.13, 0.08)
    peaks = metrics.oscillation_peaks(T, y)
    assert np.all(np.sign(peaks.values[1:]) == -np.sign(peaks.values[:-1]))
    # successive extrema of a damped sine are exactly half a damped period apart
    np.testing.assert_allclose(np.diff(peaks.times), np.pi / wd, atol=H**2)
    ratio = np.abs(peaks.values[:-1] / peaks.values[1:])
    np.testing.assert_allclose(ratio, np.exp(decay * np.pi / wd), rtol=2 * (wd * H) ** 4)


def test_growing_oscillation_has_positive_growth_rate_and_negative_damping():
    sigma, f = 0.3, 1.2
    y = 1e-4 * np.exp(sigma * T) * np.sin(2 * np.pi * f * T)
    peaks = metrics.oscillation_peaks(T, y)
    tol = envelope_tolerance(2 * np.pi * f, peaks.times[-1] - peaks.times[0])
    assert metrics.growth_rate(T, y) == pytest.approx(sigma, abs=tol)
    zeta = -sigma / np.hypot(sigma, 2 * np.pi * f)
    assert metrics.damping_ratio(T, y) == pytest.approx(zeta, abs=tol / (2 * np.pi * f))


def test_limit_cycle_amplitude_of_a_steady_sine():
    amplitude, f = 0.0042, 1.5
    y = amplitude * np.sin(2 * np.pi * f * T + 0.2)
    measured = metrics.limit_cycle_amplitude(T, y, cycles=3)
    assert measured == pytest.approx(amplitude, rel=(2 * np.pi * f * H) ** 4)


def test_amplitude_floor_ignores_noise_half_cycles():
    rng = np.random.default_rng(0)
    y, _, _ = damped_sine(1.13, 0.08)
    noisy = y + 1e-9 * rng.standard_normal(T.size)
    clean_peaks = metrics.oscillation_peaks(T, y, amplitude_floor=1e-7)
    noisy_peaks = metrics.oscillation_peaks(T, noisy, amplitude_floor=1e-7)
    assert len(noisy_peaks) == len(clean_peaks)
    np.testing.assert_allclose(noisy_peaks.values, clean_peaks.values, atol=1e-8)


# ------------------------------------------------------------------ phase
@pytest.mark.parametrize("lag_degrees", [0.0, 30.0, 90.0, 170.0, -45.0, 179.0])
def test_phase_lag_of_a_shifted_damped_sine(lag_degrees):
    y1, _, _ = damped_sine(1.13, 0.08, phase=0.3)
    y2, _, _ = damped_sine(1.13, 0.08, amplitude=0.0013, phase=0.3 - np.radians(lag_degrees))
    # the only error is the frequency and decay estimate (relative ~1e-6 here), whose phase
    # drift over the record stays below 1e-3 degree
    assert metrics.phase_lag(T, y1, y2) == pytest.approx(lag_degrees, abs=1e-3)


def test_phase_lag_of_half_a_cycle_is_180_and_independent_of_offset():
    f = 1.07
    y1 = 0.003 * np.sin(2 * np.pi * f * T)
    y2 = 0.02 - 0.001 * np.sin(2 * np.pi * f * T)  # opposite phase, about an offset
    assert abs(metrics.phase_lag(T, y1, y2)) == pytest.approx(180.0, abs=1e-6)


def test_phase_lag_of_a_growing_mode():
    sigma, f = 0.2, 1.8
    y1 = 1e-4 * np.exp(sigma * T) * np.sin(2 * np.pi * f * T)
    y2 = 5e-5 * np.exp(sigma * T) * np.sin(2 * np.pi * f * T - np.radians(60.0))
    assert metrics.phase_lag(T, y1, y2) == pytest.approx(60.0, abs=1e-3)


# ------------------------------------------------------------------ verdict
def test_verdicts_of_decaying_growing_and_steady_oscillations():
    decaying, _, _ = damped_sine(1.13, 0.08)
    verdict = metrics.stability_verdict(T, decaying)
    assert verdict.verdict == "stable"
    assert verdict.damping_ratio == pytest.approx(0.08, rel=1e-5)
    assert "per cycle" in verdict.evidence and verdict.peaks_used == 6
    growing = 1e-4 * np.exp(0.3 * T) * np.sin(2 * np.pi * 1.2 * T)
    assert metrics.stability_verdict(T, growing).verdict == "unstable"
    steady = 0.004 * np.sin(2 * np.pi * 1.5 * T)
    verdict = metrics.stability_verdict(T, steady)
    assert verdict.verdict == "limit cycle"
    assert abs(verdict.change_per_cycle) < 1e-6


def test_growth_that_saturates_is_a_limit_cycle():
    # amplitude grows, then settles at 5 mm (a flange-limited hunting cycle)
    t = np.arange(0.0, 30.0, H)
    envelope = 0.005 / (1.0 + 99.0 * np.exp(-0.8 * t))
    y = envelope * np.sin(2 * np.pi * 1.9 * t)
    verdict = metrics.stability_verdict(t, y)
    assert verdict.verdict == "limit cycle"
    assert metrics.limit_cycle_amplitude(t, y) == pytest.approx(0.005, rel=1e-4)
    # the first part alone is unstable
    early = t < 5.0
    assert metrics.stability_verdict(t[early], y[early]).verdict == "unstable"


def test_no_oscillation_gives_a_clear_answer_not_nan():
    flat = np.zeros_like(T)
    verdict = metrics.stability_verdict(T, flat)
    assert verdict.verdict == "undetermined" and "no motion" in verdict.evidence
    decaying = 0.005 * np.exp(-T)
    verdict = metrics.stability_verdict(T, decaying)
    assert verdict.verdict == "stable" and "without oscillating" in verdict.evidence
    diverging = 1e-4 * np.exp(0.5 * T)  # the friction-0.1 skid: grows without oscillating
    verdict = metrics.stability_verdict(T, diverging)
    assert verdict.verdict == "unstable" and "without oscillating" in verdict.evidence
    with pytest.raises(InsufficientOscillationError, match="a frequency needs at least 3"):
        metrics.dominant_frequency(T, decaying)


def test_too_few_peaks_says_so():
    short = T < 0.9  # peaks of sin(2 pi 1.13 t + 0.3) at 0.18 s and 0.62 s only
    y, _, _ = damped_sine(1.13, 0.3)
    with pytest.raises(InsufficientOscillationError, match="2 peaks"):
        metrics.damping_ratio(T[short], y[short])
    verdict = metrics.stability_verdict(T[short], y[short])
    assert verdict.verdict in {"stable", "undetermined"}
    assert "need 3" in verdict.evidence
    summary = metrics.oscillation_metrics(T[short], y[short])
    assert summary.damping_ratio is None
    assert any("damping ratio" in note and "2 peaks" in note for note in summary.notes)


def test_summary_of_a_damped_run_with_distance():
    y, _, _ = damped_sine(1.13, 0.08)
    summary = metrics.oscillation_metrics(T, y, distance=15.0 * T)
    assert summary.frequency == pytest.approx(1.13, rel=1e-5)
    assert summary.wavelength == pytest.approx(15.0 / 1.13, rel=1e-5)
    assert summary.damping_ratio == pytest.approx(0.08, rel=1e-5)
    assert summary.verdict.verdict == "stable" and summary.limit_cycle_amplitude is None
    record = summary.as_dict()
    assert record["verdict"] == "stable" and record["frequency_Hz"] == summary.frequency


def test_bad_signals_are_named():
    with pytest.raises(ParameterError, match=r"signal\[3\]"):
        metrics.dominant_frequency(T[:10], np.array([0, 1, 2, np.nan, 4, 5, 6, 7, 8, 9.0]))
    with pytest.raises(ParameterError, match="as many samples"):
        metrics.growth_rate(T, np.sin(T[:-1]))
    with pytest.raises(ParameterError, match="at least 3 samples"):
        metrics.stability_verdict([0.0, 1.0], [0.0, 1.0])
    with pytest.raises(ParameterError, match="amplitude_floor"):
        metrics.oscillation_peaks(T, np.sin(T), amplitude_floor=-1.0)


# ------------------------------------------------------------------ slip
def test_slip_distance_of_the_braking_case():
    # Thesis ch. 4: braking 21 s <= t < 31 s, 469.52 rad at r0 = 0.425 m rolls 199.55 m while
    # 199.65 m are travelled: 0.10 m of slip. Synthetic records with those increments: the
    # speed falls linearly from 25 to 14.93 m/s (10 s * (25 + 14.93) / 2 = 199.65 m) and the
    # wheel turns in proportion to the distance, 469.52 rad over the interval.
    t = np.linspace(21.0, 31.0, 1001)
    speed = 25.0 + (14.93 - 25.0) * (t - 21.0) / 10.0
    distance = 25.0 * (t - 21.0) + 0.5 * (14.93 - 25.0) / 10.0 * (t - 21.0) ** 2
    rotation = distance / distance[-1] * 469.52
    assert np.allclose(np.gradient(distance, t, edge_order=2), speed)
    slip = metrics.slip_distance(distance, rotation, 0.425, 21.0, 31.0, time=t)
    assert 469.52 * 0.425 == pytest.approx(199.55, abs=0.005)  # the thesis' rolled distance
    assert slip == pytest.approx(199.65 - 469.52 * 0.425, abs=1e-9)
    assert slip == pytest.approx(0.10, abs=0.005)  # 0.104 m, printed as 0.10 m


def test_slip_is_zero_for_pure_rolling_and_negative_for_spin():
    t = np.linspace(0.0, 10.0, 101)
    distance = 10.0 * t + 0.5 * t**2
    rolling = distance / 0.425
    assert metrics.slip_distance(distance, rolling, 0.425, 2.0, 7.5, time=t) == pytest.approx(
        0.0, abs=1e-12
    )
    spinning = rolling * 1.01  # traction: the wheel turns 1 % more than it rolls
    expected = -0.01 * (np.interp(7.5, t, distance) - np.interp(2.0, t, distance))
    assert metrics.slip_distance(distance, spinning, 0.425, 2.0, 7.5, time=t) == pytest.approx(
        expected, rel=1e-12
    )


def test_slip_distance_rejects_bad_intervals():
    t = np.linspace(0.0, 10.0, 11)
    with pytest.raises(ParameterError, match="t1"):
        metrics.slip_distance(t, t, 0.425, 5.0, 12.0, time=t)
    with pytest.raises(ParameterError, match="t1"):
        metrics.slip_distance(t, t, 0.425, 5.0, 4.0, time=t)
    with pytest.raises(ParameterError, match="rolling_radius"):
        metrics.slip_distance(t, t, -0.425, 1.0, 4.0, time=t)


# ------------------------------------------------------------------ property
@settings(max_examples=40, deadline=None)
@given(
    frequency=st.floats(0.5, 2.5),
    zeta=st.floats(0.0, 0.15),
    phase=st.floats(-np.pi, np.pi),
    amplitude=st.floats(1e-4, 1e-2),
)
def test_any_damped_sine_is_measured_within_the_sampling_bounds(frequency, zeta, phase, amplitude):
    y, decay, wd = damped_sine(frequency, zeta, amplitude=amplitude, phase=phase)
    crossings = metrics.zero_crossings(T, y)
    span = crossings[-1] - crossings[0]
    assert metrics.dominant_frequency(T, y) == pytest.approx(
        frequency, abs=crossing_frequency_tolerance(frequency, decay, span)
    )
    peaks = metrics.oscillation_peaks(T, y)
    tol = envelope_tolerance(wd, peaks.times[-1] - peaks.times[0])
    assert metrics.growth_rate(T, y) == pytest.approx(-decay, abs=tol)
