"""Oscillation metrics of a time history: frequency, wavelength, damping, stability.

Pure functions on NumPy arrays (SI units), for the hunting motion of a wheelset
(its lateral displacement against time or distance) but valid for any signal
that oscillates about a known equilibrium.

Method in brief
---------------
* **Zero crossings** of ``y - equilibrium`` are located by linear interpolation
  between the two samples of opposite sign. For a sampled smooth signal the
  error of one crossing time is at most ``h**2 / 8 * |y''| / |y'|`` (``h`` the
  sample interval): for a damped sine ``exp(-a t) sin(w t)`` the ratio
  ``|y''/y'|`` at a zero is exactly ``2 a``, so crossings of a damped sine are
  exact to ``h**2 a / 4``.
* **Oscillation peaks**: between two successive zero crossings (one half cycle)
  the sample of largest ``|y - equilibrium|``, refined by the vertex of the
  parabola through it and its two neighbours. Half cycles whose peak is below
  an amplitude floor (noise) are ignored; a peak on the first or last sample is
  not a peak.
* For a linear mode ``y = C exp(s t) sin(w t + phi)`` the extrema are spaced
  exactly half a period apart and ``|y|`` at them lies on ``C' exp(s t)``, so
  the least-squares slope of ``ln|peak|`` against time is the **growth rate**
  ``s`` (1/s; negative when decaying), the **logarithmic decrement** is
  ``delta = ln(y_k / y_{k+1})`` for successive same-sign peaks, ``= -s T``, and the
  **damping ratio** ``zeta = delta / sqrt(4 pi^2 + delta^2)`` (= ``-s / w_n``
  with ``w_n^2 = s^2 + w^2``; e.g. Inman, *Engineering Vibration*, sec. 1.6).
* **Phase lag** of a second signal behind the first: both are fitted by least
  squares with ``exp(s t) (a cos wt + b sin wt) + c`` at the complex frequency
  ``s + i w`` of the first signal (the cross-spectrum at the dominant frequency,
  generalized to a decaying or growing mode); the lag is the difference of the
  fitted phases.

Functions that cannot give an answer (no oscillation, too few peaks) raise
:class:`InsufficientOscillationError` saying how many crossings or peaks were
found and how many are needed; :func:`stability_verdict` and
:func:`oscillation_metrics` never raise for that reason and report it instead.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

from raildyn.errors import ParameterError

#: Default amplitude floor relative to the largest excursion of the signal: half
#: cycles smaller than this are treated as noise.
RELATIVE_AMPLITUDE_FLOOR = 1e-3


class InsufficientOscillationError(ParameterError):
    """The signal does not oscillate enough for the metric asked for."""


# --------------------------------------------------------------------- checks
def _as_signal(time, signal, time_name: str = "time", signal_name: str = "signal"):
    """Validated ``(time, signal)`` float arrays: 1-D, equal length >= 3, finite, t increasing."""
    try:
        t = np.asarray(time, dtype=float)
        y = np.asarray(signal, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(signal_name, type(signal).__name__, "must be numbers") from None
    if t.ndim != 1 or y.ndim != 1:
        raise ParameterError(signal_name, y.shape, f"{time_name} and {signal_name} must be 1-D")
    if t.size != y.size:
        raise ParameterError(
            signal_name, y.size, f"must have as many samples as {time_name} ({t.size})"
        )
    if t.size < 3:
        raise ParameterError(signal_name, t.size, "needs at least 3 samples")
    for name, a in ((time_name, t), (signal_name, y)):
        if not np.all(np.isfinite(a)):
            bad = int(np.argmax(~np.isfinite(a)))
            raise ParameterError(f"{name}[{bad}]", float(a[bad]), "must be finite")
    if np.any(np.diff(t) <= 0.0):
        bad = int(np.argmax(np.diff(t) <= 0.0)) + 1
        raise ParameterError(f"{time_name}[{bad}]", float(t[bad]), "must be strictly increasing")
    return t, y


def _floor(deviation: np.ndarray, amplitude_floor: float | None) -> float:
    if amplitude_floor is None:
        return RELATIVE_AMPLITUDE_FLOOR * float(np.max(np.abs(deviation)))
    if not amplitude_floor >= 0.0:
        raise ParameterError("amplitude_floor", amplitude_floor, "must be >= 0")
    return float(amplitude_floor)


# ------------------------------------------------------------ crossings, peaks
def _crossing_indices(deviation: np.ndarray) -> np.ndarray:
    # Zero counts as positive so that a sample exactly at zero is one crossing, not two.
    positive = deviation >= 0.0
    return np.flatnonzero(positive[1:] != positive[:-1])


def zero_crossings(time, signal, direction: str = "both", equilibrium: float = 0.0) -> np.ndarray:
    """Times (s) at which ``signal`` crosses ``equilibrium``, by linear interpolation.

    Parameters
    ----------
    time, signal
        Samples, ``time`` strictly increasing (any unit for ``time``: the
        result is in the same unit, e.g. m when ``time`` is a distance).
    direction
        ``"up"`` (rising), ``"down"`` (falling) or ``"both"``.
    equilibrium
        Value about which the signal oscillates.
    """
    t, y = _as_signal(time, signal)
    if direction not in ("up", "down", "both"):
        raise ParameterError("direction", direction, "must be 'up', 'down' or 'both'")
    d = y - equilibrium
    i = _crossing_indices(d)
    rising = d[i + 1] >= 0.0
    if direction == "up":
        i = i[rising]
    elif direction == "down":
        i = i[~rising]
    # Linear interpolation between the two samples on either side of the zero.
    return t[i] + (t[i + 1] - t[i]) * (-d[i]) / (d[i + 1] - d[i])


def _parabola_vertex(t: np.ndarray, y: np.ndarray, k: int) -> tuple[float, float]:
    """Vertex (time, value) of the parabola through samples k-1, k, k+1 (any spacing)."""
    t0, t1, t2 = t[k - 1], t[k], t[k + 1]
    y0, y1, y2 = y[k - 1], y[k], y[k + 1]
    # Newton form: y = y0 + d1 (t - t0) + d2 (t - t0)(t - t1)
    d1 = (y1 - y0) / (t1 - t0)
    d2 = ((y2 - y1) / (t2 - t1) - d1) / (t2 - t0)
    if d2 == 0.0:
        return float(t1), float(y1)
    tv = 0.5 * (t0 + t1) - d1 / (2.0 * d2)
    # Keep the vertex within the bracket (it is, for a true interior extremum).
    tv = min(max(tv, t0), t2)
    return float(tv), float(y0 + d1 * (tv - t0) + d2 * (tv - t0) * (tv - t1))


@dataclass(frozen=True)
class Peaks:
    """Oscillation peaks, one per half cycle, alternating in sign.

    Attributes
    ----------
    times
        Times (s) of the peaks (parabolic refinement).
    values
        Deviations from the equilibrium at the peaks (signed, signal units).
    floor
        Amplitude below which half cycles were ignored.
    """

    times: np.ndarray
    values: np.ndarray
    floor: float

    def __len__(self) -> int:
        return int(self.times.size)


def oscillation_peaks(
    time, signal, equilibrium: float = 0.0, amplitude_floor: float | None = None
) -> Peaks:
    """The largest excursion of each half cycle of ``signal`` about ``equilibrium``.

    A half cycle runs from one zero crossing to the next (the stretches before
    the first and after the last crossing count too if their extremum is an
    interior sample). Its peak is the sample of largest ``|y - equilibrium|``
    refined by the parabola through it and its neighbours. Half cycles whose
    peak is below ``amplitude_floor`` (default ``1e-3`` of the largest
    excursion) are ignored as noise.
    """
    t, y = _as_signal(time, signal)
    d = y - equilibrium
    floor = _floor(d, amplitude_floor)
    bounds = np.concatenate(([0], _crossing_indices(d) + 1, [d.size]))
    times, values = [], []
    for start, stop in itertools.pairwise(bounds):
        if stop <= start:
            continue
        k = start + int(np.argmax(np.abs(d[start:stop])))
        if k == 0 or k == d.size - 1:
            continue  # on the edge of the record: not a turning point
        if abs(d[k]) <= floor or abs(d[k]) < max(abs(d[k - 1]), abs(d[k + 1])):
            continue
        tk, vk = _parabola_vertex(t, d, k)
        times.append(tk)
        values.append(vk)
    return Peaks(np.asarray(times), np.asarray(values), floor)


def _need(count: int, needed: int, what: str, metric: str) -> None:
    if count < needed:
        raise InsufficientOscillationError(
            "signal", f"{count} {what}", f"{metric} needs at least {needed} {what}"
        )


# -------------------------------------------------------------- frequency etc.
def dominant_frequency(
    time, signal, method: str = "zero_crossings", equilibrium: float = 0.0
) -> float:
    """Dominant frequency (Hz) of ``signal``.

    Parameters
    ----------
    method
        ``"zero_crossings"``: ``(n - 1) / (2 (t_n - t_1))`` from the ``n``
        interpolated crossings of ``equilibrium`` (n >= 3, one full period);
        exact for any signal whose zeros are evenly spaced, as a damped sine's
        are. ``"fft"``: peak of the Hann-windowed, 8x zero-padded spectrum of
        ``signal - equilibrium``, refined by a parabola through the logarithm
        of the three largest bins (Gaussian interpolation); needs uniform
        sampling and suits steady oscillations (limit cycles).

    Raises
    ------
    InsufficientOscillationError
        With fewer than 3 crossings (zero_crossings) or a spectrum with no
        peak above zero frequency (fft).
    """
    t, y = _as_signal(time, signal)
    if method == "zero_crossings":
        crossings = zero_crossings(t, y, equilibrium=equilibrium)
        _need(crossings.size, 3, "zero crossings", "a frequency")
        return float((crossings.size - 1) / (2.0 * (crossings[-1] - crossings[0])))
    if method == "fft":
        return _fft_peak_frequency(t, y - equilibrium)
    raise ParameterError("method", method, "must be 'zero_crossings' or 'fft'")


def _fft_peak_frequency(t: np.ndarray, d: np.ndarray) -> float:
    steps = np.diff(t)
    h = float(np.mean(steps))
    if np.max(np.abs(steps - h)) > 1e-6 * h:
        raise ParameterError("time", "non-uniform", "the fft method needs uniform sampling")
    n_fft = 8 * (1 << int(np.ceil(np.log2(d.size))))
    spectrum = np.abs(np.fft.rfft(d * np.hanning(d.size), n=n_fft))
    k = 1 + int(np.argmax(spectrum[1:-1]))
    if k < 2 or spectrum[k] <= 0.0:
        raise InsufficientOscillationError(
            "signal", "no spectral peak", "the fft method finds no peak above zero frequency"
        )
    a, b, c = np.log(spectrum[k - 1 : k + 2] + 1e-300)
    offset = 0.5 * (a - c) / (a - 2.0 * b + c)  # vertex of the parabola, in bins
    return float((k + offset) / (n_fft * h))


def wavelength(distance, signal, equilibrium: float = 0.0) -> float:
    """Wavelength (m): distance travelled per cycle of ``signal``.

    Twice the mean distance between successive crossings of ``equilibrium``
    (crossings located by linear interpolation against ``distance``), i.e. the
    distance between same-direction crossings. ``distance`` must increase
    strictly (the vehicle moves forward).
    """
    s, y = _as_signal(distance, signal, time_name="distance")
    crossings = zero_crossings(s, y, equilibrium=equilibrium)
    _need(crossings.size, 3, "zero crossings", "a wavelength")
    return float(2.0 * (crossings[-1] - crossings[0]) / (crossings.size - 1))


def _log_peak_fit(peaks: Peaks) -> tuple[float, float]:
    """Least-squares slope (1/s) of ln|peak| against time, and the mean half period (s)."""
    slope = np.polyfit(peaks.times, np.log(np.abs(peaks.values)), 1)[0]
    half_period = (peaks.times[-1] - peaks.times[0]) / (len(peaks) - 1)
    return float(slope), float(half_period)


def growth_rate(
    time, signal, equilibrium: float = 0.0, amplitude_floor: float | None = None
) -> float:
    """Growth rate sigma (1/s) of the oscillation envelope, ``A(t) ~ exp(sigma t)``.

    Least-squares slope of ``ln|peak|`` against the peak times (at least 3
    peaks); negative for a decaying oscillation, positive for a growing one.
    """
    peaks = oscillation_peaks(time, signal, equilibrium, amplitude_floor)
    _need(len(peaks), 3, "peaks", "a growth rate")
    return _log_peak_fit(peaks)[0]


def logarithmic_decrement(
    time, signal, equilibrium: float = 0.0, amplitude_floor: float | None = None
) -> float:
    """Logarithmic decrement delta = ln(y_k / y_{k+1}) of successive same-sign peaks.

    Computed as ``-sigma T`` from the least-squares envelope slope ``sigma``
    of all peaks and the mean period ``T`` (twice the mean peak spacing);
    negative for a growing oscillation.
    """
    peaks = oscillation_peaks(time, signal, equilibrium, amplitude_floor)
    _need(len(peaks), 3, "peaks", "a logarithmic decrement")
    slope, half_period = _log_peak_fit(peaks)
    return -slope * 2.0 * half_period


def damping_ratio_from_decrement(decrement: float) -> float:
    """Damping ratio zeta = delta / sqrt(4 pi^2 + delta^2) of a logarithmic decrement delta."""
    return float(decrement / np.sqrt(4.0 * np.pi**2 + decrement**2))


def damping_ratio(
    time, signal, equilibrium: float = 0.0, amplitude_floor: float | None = None
) -> float:
    """Damping ratio zeta (dimensionless) by the logarithmic decrement; negative if growing."""
    return damping_ratio_from_decrement(
        logarithmic_decrement(time, signal, equilibrium, amplitude_floor)
    )


def limit_cycle_amplitude(
    time,
    signal,
    equilibrium: float = 0.0,
    cycles: int = 3,
    amplitude_floor: float | None = None,
) -> float:
    """Amplitude (signal units): mean ``|peak|`` over the last ``cycles`` full cycles.

    Meaningful when the envelope is flat (see :func:`stability_verdict`, which
    says whether it is). Needs at least ``2 * cycles`` peaks.
    """
    if int(cycles) < 1:
        raise ParameterError("cycles", cycles, "must be >= 1")
    peaks = oscillation_peaks(time, signal, equilibrium, amplitude_floor)
    _need(len(peaks), 2 * int(cycles), "peaks", f"an amplitude over {int(cycles)} cycles")
    return float(np.mean(np.abs(peaks.values[-2 * int(cycles) :])))


def phase_lag(time, leading, lagging, equilibrium: tuple[float, float] | None = None) -> float:
    """Phase lag (degrees) of ``lagging`` behind ``leading`` at the dominant frequency.

    The complex frequency ``sigma + i omega`` of ``leading`` is found first
    (:func:`dominant_frequency`, :func:`growth_rate`; ``sigma = 0`` with fewer
    than 3 peaks). Each signal is then fitted by least squares with
    ``exp(sigma t) (a cos(omega t) + b sin(omega t)) + c``, whose phase is
    ``phi = atan2(a, b)`` for ``R exp(sigma t) sin(omega t + phi)``. The result
    is ``phi_leading - phi_lagging`` wrapped to (-180, 180]: positive when
    ``lagging`` lags (its peaks come later), negative when it leads.

    Parameters
    ----------
    equilibrium
        Equilibria of the two signals for the crossing and peak search (the
        fit estimates its own offset ``c``); default ``(0, 0)``.
    """
    t, y1 = _as_signal(time, leading, signal_name="leading")
    _, y2 = _as_signal(t, lagging, signal_name="lagging")
    eq1, _eq2 = (0.0, 0.0) if equilibrium is None else equilibrium
    omega = 2.0 * np.pi * dominant_frequency(t, y1, equilibrium=eq1)
    try:
        sigma = growth_rate(t, y1, equilibrium=eq1)
    except InsufficientOscillationError:
        sigma = 0.0
    # Envelope referred to mid-record, so that it stays of order one at both ends.
    envelope = np.exp(sigma * (t - 0.5 * (t[0] + t[-1])))
    basis = np.column_stack(
        (envelope * np.cos(omega * t), envelope * np.sin(omega * t), np.ones_like(t))
    )
    phases = []
    for y in (y1, y2):
        (a, b, _c), *_ = np.linalg.lstsq(basis, y, rcond=None)
        if a == 0.0 and b == 0.0:
            raise InsufficientOscillationError(
                "lagging", "no component", "has no component at the dominant frequency"
            )
        phases.append(np.arctan2(a, b))
    lag = np.degrees(phases[0] - phases[1])
    wrapped = (lag + 180.0) % 360.0 - 180.0  # to [-180, 180)
    return float(180.0 if wrapped == -180.0 else wrapped)


# ------------------------------------------------------------------ verdict
@dataclass(frozen=True)
class StabilityVerdict:
    """A stability verdict and the evidence for it.

    Attributes
    ----------
    verdict
        ``"stable"``, ``"unstable"``, ``"limit cycle"`` or ``"undetermined"``.
    evidence
        In words: what was measured and why it leads to the verdict.
    growth_rate
        Envelope growth rate (1/s) over the peaks used, or ``None``.
    damping_ratio
        Damping ratio over the peaks used (negative if growing), or ``None``.
    change_per_cycle
        Relative change of the amplitude per cycle, ``exp(sigma T) - 1``, or ``None``.
    peaks_found
        Number of oscillation peaks above the amplitude floor.
    peaks_used
        Number of (trailing) peaks the verdict rests on.
    """

    verdict: str
    evidence: str
    growth_rate: float | None = None
    damping_ratio: float | None = None
    change_per_cycle: float | None = None
    peaks_found: int = 0
    peaks_used: int = 0

    def __str__(self) -> str:
        return f"{self.verdict}: {self.evidence}"


def _non_oscillatory_verdict(t, d, floor, peaks_found) -> StabilityVerdict:
    """Verdict for a signal with fewer than 3 peaks: judge the trend of |y|."""
    magnitude = np.abs(d)
    biggest, final = float(np.max(magnitude)), float(magnitude[-1])
    tail = f"{peaks_found} peak(s) above the floor {floor:.3g}, need 3 to measure damping"
    if biggest <= floor or biggest == 0.0:
        return StabilityVerdict(
            "undetermined",
            f"no motion to judge: the signal stays within {floor:.3g} of the equilibrium",
            peaks_found=peaks_found,
        )
    if final >= 0.99 * biggest and final > 2.0 * float(magnitude[0]):
        return StabilityVerdict(
            "unstable",
            f"the deviation grows to its largest value {final:.3g} at the end "
            f"without oscillating ({tail})",
            peaks_found=peaks_found,
        )
    if final < 0.1 * biggest:
        return StabilityVerdict(
            "stable",
            f"the deviation decays from {biggest:.3g} to {final:.3g} without oscillating ({tail})",
            peaks_found=peaks_found,
        )
    return StabilityVerdict(
        "undetermined", f"too few peaks: {tail}; run longer", peaks_found=peaks_found
    )


def stability_verdict(
    time,
    signal,
    equilibrium: float = 0.0,
    amplitude_floor: float | None = None,
    tolerance: float = 0.02,
    trailing_peaks: int = 6,
) -> StabilityVerdict:
    """Judge whether an oscillation decays, grows or has settled into a limit cycle.

    The envelope of the last ``trailing_peaks`` peaks (at least 3) gives the
    growth rate ``sigma`` and, with the mean period ``T``, the change of
    amplitude per cycle ``r = exp(sigma T) - 1``: ``|r| <= tolerance`` is a
    limit cycle, ``r < 0`` stable, ``r > 0`` unstable. With fewer than 3 peaks
    above the amplitude floor, a deviation that grows monotonically to its
    maximum at the end is unstable (divergence), one that has decayed below a
    tenth of its maximum is stable, anything else undetermined.
    """
    t, y = _as_signal(time, signal)
    if not tolerance > 0.0:
        raise ParameterError("tolerance", tolerance, "must be > 0")
    if int(trailing_peaks) < 3:
        raise ParameterError("trailing_peaks", trailing_peaks, "must be >= 3")
    d = y - equilibrium
    peaks = oscillation_peaks(t, y, equilibrium, amplitude_floor)
    if len(peaks) < 3:
        return _non_oscillatory_verdict(t, d, peaks.floor, len(peaks))
    used = Peaks(
        peaks.times[-int(trailing_peaks) :], peaks.values[-int(trailing_peaks) :], peaks.floor
    )
    sigma, half_period = _log_peak_fit(used)
    change = float(np.expm1(sigma * 2.0 * half_period))
    zeta = damping_ratio_from_decrement(-sigma * 2.0 * half_period)
    if abs(change) <= tolerance:
        verdict = "limit cycle"
        amplitude = float(np.mean(np.abs(used.values)))
        why = f"|change| <= {tolerance:.1%}: steady amplitude {amplitude:.3g}"
    elif change < 0.0:
        verdict, why = "stable", "the oscillation decays"
    else:
        verdict, why = "unstable", "the oscillation grows"
    evidence = (
        f"last {len(used)} of {len(peaks)} peaks: amplitude changes by {change:+.1%} per "
        f"cycle (sigma = {sigma:.4g} 1/s, zeta = {zeta:.4g}); {why}"
    )
    return StabilityVerdict(verdict, evidence, sigma, zeta, change, len(peaks), len(used))


# ------------------------------------------------------------------ summary
@dataclass(frozen=True)
class OscillationMetrics:
    """All oscillation metrics of one signal; ``None`` where not measurable (see ``notes``)."""

    frequency: float | None
    wavelength: float | None
    growth_rate: float | None
    logarithmic_decrement: float | None
    damping_ratio: float | None
    limit_cycle_amplitude: float | None
    verdict: StabilityVerdict
    notes: tuple[str, ...] = field(default_factory=tuple)

    def as_dict(self) -> dict[str, object]:
        """Plain dict (units: Hz, m, 1/s, -, -, signal units) for JSON reports."""
        return {
            "frequency_Hz": self.frequency,
            "wavelength_m": self.wavelength,
            "growth_rate_per_s": self.growth_rate,
            "logarithmic_decrement": self.logarithmic_decrement,
            "damping_ratio": self.damping_ratio,
            "limit_cycle_amplitude": self.limit_cycle_amplitude,
            "verdict": self.verdict.verdict,
            "evidence": self.verdict.evidence,
            "notes": list(self.notes),
        }


def oscillation_metrics(
    time,
    signal,
    distance=None,
    equilibrium: float = 0.0,
    amplitude_floor: float | None = None,
) -> OscillationMetrics:
    """Every metric of this module for one signal; what cannot be measured is ``None``."""
    t, y = _as_signal(time, signal)
    notes: list[str] = []

    def attempt(label, function, *args):
        try:
            return function(*args)
        except InsufficientOscillationError as exc:
            notes.append(f"{label}: {exc}")
            return None

    verdict = stability_verdict(t, y, equilibrium, amplitude_floor)
    limit = None
    if verdict.verdict == "limit cycle":
        limit = attempt("limit cycle amplitude", limit_cycle_amplitude, t, y, equilibrium)
    return OscillationMetrics(
        frequency=attempt("frequency", dominant_frequency, t, y, "zero_crossings", equilibrium),
        wavelength=None
        if distance is None
        else attempt("wavelength", wavelength, distance, y, equilibrium),
        growth_rate=attempt("growth rate", growth_rate, t, y, equilibrium, amplitude_floor),
        logarithmic_decrement=attempt(
            "logarithmic decrement", logarithmic_decrement, t, y, equilibrium, amplitude_floor
        ),
        damping_ratio=attempt("damping ratio", damping_ratio, t, y, equilibrium, amplitude_floor),
        limit_cycle_amplitude=limit,
        verdict=verdict,
        notes=tuple(notes),
    )


# ------------------------------------------------------------------ slip
def slip_distance(
    distance, rotation_angle, rolling_radius: float, t0: float, t1: float, *, time
) -> float:
    """Slip distance (m) over ``t0 <= t <= t1``: distance travelled minus distance rolled.

    ``slip = (s(t1) - s(t0)) - r (theta(t1) - theta(t0))`` with ``s`` the
    distance travelled (m), ``theta`` the wheelset rotation angle (rad,
    positive rolling forward) and ``r`` the rolling radius (m); ``s`` and
    ``theta`` are interpolated linearly at ``t0`` and ``t1``. Positive when
    the wheelset slides ahead of its rolling (braking), negative when it spins
    (traction). Reference thesis, ch. 4: braking 21 s <= t < 31 s, 469.52 rad
    at r = 0.425 m rolls 199.55 m, 199.65 m travelled, slip 0.10 m.
    """
    t, s = _as_signal(time, distance, signal_name="distance")
    _, theta = _as_signal(t, rotation_angle, signal_name="rotation_angle")
    if not (np.isfinite(rolling_radius) and rolling_radius > 0.0):
        raise ParameterError("rolling_radius", rolling_radius, "must be > 0 (m)")
    for name, value in (("t0", t0), ("t1", t1)):
        if not (t[0] <= value <= t[-1]):
            raise ParameterError(name, value, f"must lie within the record {t[0]:g}..{t[-1]:g} s")
    if not t1 > t0:
        raise ParameterError("t1", t1, f"must be after t0 = {t0}")
    travelled = float(np.interp(t1, t, s) - np.interp(t0, t, s))
    rolled = rolling_radius * float(np.interp(t1, t, theta) - np.interp(t0, t, theta))
    return travelled - rolled


def stability_boundaries(
    real_part, speed_range: tuple[float, float], grid: int, tolerance: float
) -> list[tuple[float, str]]:
    """Speeds (m/s) where a growth rate ``real_part(V)`` (1/s) changes sign.

    Scans ``grid`` evenly spaced speeds of ``speed_range`` and refines each sign
    change by Brent's method (a safeguarded bisection) to ``tolerance`` (m/s).
    Returns ``(speed, "onset")`` where the motion becomes unstable with rising
    speed and ``(speed, "recovery")`` where it becomes stable again. Sign changes
    between two grid speeds that cancel are not seen: choose the grid accordingly.
    """
    from scipy.optimize import brentq

    from raildyn.errors import require_positive

    lo, hi = (float(s) for s in speed_range)
    require_positive("speed_range[0]", lo)
    if hi <= lo:
        raise ParameterError("speed_range", speed_range, "must be (low, high) with high > low")
    speeds = np.linspace(lo, hi, int(grid))
    growth = [real_part(v) for v in speeds]
    found = []
    for k in range(1, len(speeds)):
        if (growth[k - 1] < 0.0) != (growth[k] < 0.0):
            v = brentq(real_part, speeds[k - 1], speeds[k], xtol=tolerance)
            found.append((float(v), "onset" if growth[k] >= 0.0 else "recovery"))
    return found
