"""The numbers a torque-sequence or braking run is judged by (thesis ch. 4).

* :func:`interval_summary`: distance travelled, wheelset rotation (rad and
  revolutions), distance rolled ``r * rotation`` and the slip distance over an
  interval (the thesis: braking 21-31 s, 74.72 rev, 199.55 m rolled, 199.65 m
  travelled, 0.10 m slip).
* :func:`segment_summaries`: the same for each phase of a torque sequence.
* :func:`wheel_lock_summary`: time from the brake application to the wheel
  lock, the speed at the lock.
* :func:`lateral_response`: the lateral motion over a time window (after a wheel
  lock): oscillating or not, its frequency, the growth rate of its envelope.
* :func:`envelope_growth_against_speed`: the local growth rate of the hunting
  envelope against the forward speed of a variable-speed run, and the speeds at
  which it changes sign.
* :func:`rigid_rolling_acceleration`: the slip-free estimate of the
  acceleration under an axle torque, with and without the wheelset's rotary
  inertia, to compare a traction run with.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from raildyn.errors import ParameterError, require_positive
from raildyn.results.dataset import events_of


@dataclass(frozen=True)
class IntervalSummary:
    """Motion over ``[start, end]`` (s); lengths in m, angles in rad."""

    start: float
    end: float
    distance: float
    rotation: float
    revolutions: float
    rolled_distance: float
    slip_distance: float


def interval_summary(results, start: float, end: float, rolling_radius: float) -> IntervalSummary:
    """Distance travelled, rotation and slip of the wheelset over ``[start, end]``.

    ``slip = distance - rolling_radius * rotation``
    (:func:`raildyn.results.metrics.slip_distance`): positive when the wheelset
    slides ahead of its rolling (braking), negative when it spins (traction).
    """
    require_positive("rolling_radius", rolling_radius)
    t = results.time
    distance = float(np.interp(end, t, results.distance) - np.interp(start, t, results.distance))
    theta = results.series("wheelset rotation angle")
    rotation = float(np.interp(end, t, theta) - np.interp(start, t, theta))
    slip = results.slip_distance(start, end, rolling_radius)
    return IntervalSummary(
        start, end, distance, rotation, rotation / (2.0 * np.pi), rolling_radius * rotation, slip
    )


def segment_summaries(results, breakpoints, rolling_radius: float) -> list[IntervalSummary]:
    """:func:`interval_summary` between successive ``breakpoints`` (s) inside the run.

    With the breakpoints of a torque sequence (:attr:`PiecewiseLinearTorque.breakpoints`)
    these are the phases of the run: traction, coasting, braking.
    """
    t0, t1 = float(results.time[0]), float(results.time[-1])
    edges = sorted({t0, t1, *(float(b) for b in breakpoints if t0 < b < t1)})
    return [interval_summary(results, a, b, rolling_radius) for a, b in itertools.pairwise(edges)]


@dataclass(frozen=True)
class WheelLock:
    """When the wheel locked after the brake application, and how fast the wheelset ran."""

    brake_time: float
    lock_time: float
    time_to_lock: float
    speed_at_lock: float


def wheel_lock_summary(results, brake_time: float) -> WheelLock | None:
    """The wheel lock of a braking run (``None`` if the wheel did not lock).

    The lock is the ``"wheel lock"`` event recorded by the run
    (:meth:`raildyn.scenarios.TorqueSequence.events`): the wheel's circumferential
    speed falling to the scenario's ``lock_ratio`` of the forward speed.
    """

    locks = [t for name, t in events_of(results) if name == "wheel lock" and t >= brake_time]
    if not locks:
        return None
    lock = locks[0]
    speed = float(np.interp(lock, results.time, results.series("forward speed")))
    return WheelLock(float(brake_time), lock, lock - float(brake_time), speed)


@dataclass(frozen=True)
class LateralResponse:
    """Lateral motion of the wheelset over ``[start, end]`` (s), relative to the track.

    ``oscillating`` is True when the lateral displacement changes sign at least
    twice in the window; then ``frequency`` (Hz) is from the mean spacing of those
    zero crossings and ``growth_rate`` (1/s) the slope of ``ln |peak|`` of the
    half-cycle peaks against time (a partial half-cycle at either end of the window
    counts when its extremum lies inside it). Otherwise ``frequency`` is ``None`` and
    ``growth_rate`` the slope of ``ln |y|`` over the window's second half (an
    aperiodic divergence ``y ~ exp(s t)`` has slope ``s``). ``yaw_trend`` (rad/s) is
    the least-squares slope of the yaw angle over the window (a drift of the
    heading). ``end_event`` names what ended the run (``None``: it ran to its end
    time).
    """

    start: float
    end: float
    oscillating: bool
    frequency: float | None
    growth_rate: float | None
    zero_crossings: int
    largest_lateral: float
    final_lateral: float
    largest_yaw: float
    final_yaw: float
    yaw_trend: float
    end_event: str | None


def _zero_crossings(t, y) -> np.ndarray:
    """Times (s) where ``y`` changes sign, by linear interpolation between samples."""
    k = np.nonzero(np.signbit(y[:-1]) != np.signbit(y[1:]))[0]
    return t[k] - y[k] * (t[k + 1] - t[k]) / (y[k + 1] - y[k])


def lateral_response(results, start: float, end: float | None = None) -> LateralResponse:
    """How the wheelset moves laterally over ``[start, end]`` (s) of a run.

    The lateral displacement is taken relative to the track's position after the
    disturbance (``results.attrs["disturbance_equilibrium"]``, 0 without one); the
    yaw is the wheelset's yaw angle (rad). See :class:`LateralResponse` for the
    frequency and growth rate.
    """

    t_all = results.time
    end = float(t_all[-1]) if end is None else float(end)
    if not (t_all[0] <= start < end <= t_all[-1]):
        raise ParameterError("start", start, f"must lie in the run, before end = {end} s")
    window = (t_all >= start) & (t_all <= end)
    t = t_all[window]
    centre = float(results.attrs.get("disturbance_equilibrium", 0.0))
    y = results.series("wheelset lateral displacement")[window] - centre
    yaw = results.series("wheelset yaw angle")[window]
    crossings = _zero_crossings(t, y)
    oscillating = crossings.size >= 2
    frequency = growth = None
    if oscillating:
        frequency = float(0.5 * (crossings.size - 1) / (crossings[-1] - crossings[0]))
        edges = np.concatenate(([t[0]], crossings, [t[-1]]))
        peak_t, peak_y = [], []
        for a, b in itertools.pairwise(edges):
            inside = np.nonzero((t >= a) & (t <= b))[0]
            if inside.size < 3:
                continue
            k = inside[np.argmax(np.abs(y[inside]))]
            if 0 < k < t.size - 1:  # an extremum, not the window's edge
                peak_t.append(t[k])
                peak_y.append(abs(y[k]))
        if len(peak_t) >= 2:
            growth = float(np.polyfit(peak_t, np.log(peak_y), 1)[0])
    else:
        half = t >= 0.5 * (t[0] + t[-1])
        magnitude = np.abs(y[half])
        if half.sum() >= 3 and np.all(magnitude > 0.0):
            growth = float(np.polyfit(t[half], np.log(magnitude), 1)[0])
    names = [name for name, time in events_of(results) if abs(time - t_all[-1]) < 1e-9]
    return LateralResponse(
        float(start), end, bool(oscillating), frequency, growth, int(crossings.size),
        float(y[np.argmax(np.abs(y))]), float(y[-1]), float(yaw[np.argmax(np.abs(yaw))]),
        float(yaw[-1]), float(np.polyfit(t, yaw, 1)[0]), names[-1] if names else None,
    )  # fmt: skip


@dataclass(frozen=True)
class EnvelopeGrowth:
    """Growth rate of the hunting envelope against speed, and where it changes sign.

    ``peak_time``, ``peak_speed`` (m/s), ``peak_amplitude`` (m): the half-cycle
    peaks of the lateral displacement relative to the track; ``speed`` (m/s) and
    ``growth_rate`` (1/s): the local slope ``d ln A / dt`` between successive
    pairs of peaks against the mean speed there (smoothed, see
    :func:`envelope_growth_against_speed`); ``turning_speeds``: speeds (m/s) where
    the smoothed growth rate changes sign, with ``"growing->decaying"`` or
    ``"decaying->growing"`` in the run's own time order.
    """

    peak_time: np.ndarray
    peak_speed: np.ndarray
    peak_amplitude: np.ndarray
    speed: np.ndarray
    growth_rate: np.ndarray
    turning_speeds: list[tuple[float, str]]


def envelope_growth_against_speed(results, start: float, window_peaks: int = 6) -> EnvelopeGrowth:
    """Local growth rate of the lateral hunting envelope against the forward speed.

    For a slowly varying speed ``V(t)`` the envelope obeys ``d ln A / dt =
    sigma(V(t))`` with ``sigma`` the real part of the hunting eigenvalue at that
    speed (and amplitude), so the speed where ``d ln A / dt`` changes sign is
    where the hunting turns from growing to decaying (the critical speed met on
    the way). ``d ln A/dt`` is the slope of a straight line through ``ln |peak|``
    of ``window_peaks`` successive half-cycle peaks (about ``window_peaks / 2``
    periods, which averages out the frame modes riding on the peaks), assigned to
    the mean speed of those peaks.

    Parameters
    ----------
    results
        A run with ``forward speed`` and ``wheelset lateral displacement``.
    start
        Time (s) from which the peaks count (after the disturbance has passed).
    window_peaks
        Peaks per local fit, >= 3.
    """
    t_all = results.time
    window = t_all >= start
    centre = float(results.attrs.get("disturbance_equilibrium", 0.0))
    y = results.series("wheelset lateral displacement")[window] - centre
    speed = results.series("forward speed")[window]
    return envelope_growth(t_all[window], y, speed, window_peaks)


def envelope_growth(time, signal, speed, window_peaks: int = 6) -> EnvelopeGrowth:
    """:func:`envelope_growth_against_speed` on arrays: the half-cycle peaks of ``signal``
    (about its zero) at ``time`` (s), the local slope of ``ln |peak|`` over
    ``window_peaks`` successive peaks (1/s) against the mean ``speed`` (m/s) of
    those peaks, and the speeds where it changes sign."""
    if int(window_peaks) < 3:
        raise ParameterError("window_peaks", window_peaks, "must be >= 3")
    t, y, speed = (np.asarray(v, dtype=float) for v in (time, signal, speed))
    crossings = _zero_crossings(t, y)
    peak_t, peak_v, peak_a = [], [], []
    for a, b in itertools.pairwise(crossings):
        inside = (t >= a) & (t <= b)
        if inside.sum() >= 2:
            k = np.argmax(np.abs(y[inside]))
            peak_t.append(t[inside][k])
            peak_v.append(speed[inside][k])
            peak_a.append(abs(y[inside][k]))
    peak_t, peak_v, peak_a = map(np.asarray, (peak_t, peak_v, peak_a))
    n = int(window_peaks)
    rates, speeds = [], []
    for k in range(peak_t.size - n + 1):
        sl = slice(k, k + n)
        rates.append(np.polyfit(peak_t[sl], np.log(peak_a[sl]), 1)[0])
        speeds.append(float(np.mean(peak_v[sl])))
    rates, speeds = np.asarray(rates), np.asarray(speeds)
    turning = []
    for k in range(rates.size - 1):
        if np.signbit(rates[k]) != np.signbit(rates[k + 1]):
            v = speeds[k] - rates[k] * (speeds[k + 1] - speeds[k]) / (rates[k + 1] - rates[k])
            kind = "growing->decaying" if rates[k] > 0.0 else "decaying->growing"
            turning.append((float(v), kind))
    return EnvelopeGrowth(peak_t, peak_v, peak_a, speeds, rates, turning)


def rigid_rolling_acceleration(
    torque: float,
    rolling_radius: float,
    total_mass: float,
    spin_inertia: float = 0.0,
) -> float:
    """Acceleration (m/s^2) of a vehicle rolling without slip under an axle torque.

    ``a = (T / r) / (M + I / r^2)`` (Newton for the translation, ``I omega_dot =
    T - r F`` for the axle, ``omega = V / r``). With ``spin_inertia = 0`` it is the
    thesis's estimate ``T / (r M)`` (1.05 m/s^2 for 5000 N m, r = 0.425 m, M = 11 200 kg);
    the wheelset's ``I = 112 kg m^2`` adds ``I / r^2 = 620 kg`` and gives 0.995 m/s^2.
    """
    r = require_positive("rolling_radius", rolling_radius)
    m = require_positive("total_mass", total_mass)
    i = require_positive("spin_inertia", spin_inertia, allow_zero=True)
    if not np.isfinite(torque):
        raise ParameterError("torque", torque, "must be finite")
    return float(torque) / r / (m + i / r**2)
