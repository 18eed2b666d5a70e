"""The numbers a torque-sequence or braking run is judged by (thesis ch. 4).

* :func:`interval_summary`: distance travelled, wheelset rotation (rad and
  revolutions), distance rolled ``r * rotation`` and the slip distance over an
  interval (the thesis: braking 21-31 s, 74.72 rev, 199.55 m rolled, 199.65 m
  travelled, 0.10 m slip).
* :func:`segment_summaries`: the same for each phase of a torque sequence.
* :func:`wheel_lock_summary`: time from the brake application to the wheel
  lock, the speed at the lock.
* :func:`rigid_rolling_acceleration`: the slip-free estimate of the
  acceleration under an axle torque, with and without the wheelset's rotary
  inertia, to compare a traction run with.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from raildyn.errors import ParameterError, require_positive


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
    from raildyn.simulation import events_of

    locks = [t for name, t in events_of(results) if name == "wheel lock" and t >= brake_time]
    if not locks:
        return None
    lock = locks[0]
    speed = float(np.interp(lock, results.time, results.series("forward speed")))
    return WheelLock(float(brake_time), lock, lock - float(brake_time), speed)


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
