"""Small-amplitude nonlinear runs of a built vehicle: kick, run, growth rate of hunting.

The inertial-frame model at constant speed, started from steady rolling with one wheelset
given a small lateral velocity (:func:`kicked_state`), integrated by
:func:`raildyn.integrate.solver.simulate`; :func:`growth_rate` fits the logarithm of the
lateral peaks against time. At amplitudes of micrometres the run should grow or decay at
the real part of the linearised model's hunting eigenvalue
(:mod:`raildyn.studies.vehicle_modes`) when the creep law is differentiable at zero
creepage (Kalker's linear law). Polach's law is not: its coefficient ``c_jj`` blends
``C11`` and ``C22`` by the direction of the creepage (:mod:`raildyn.contact.creep.polach`),
so its force is homogeneous but not linear in ``(xi_x, xi_y)`` about rolling without
creepage, and a per-coordinate linearisation need not predict the run.
"""

from __future__ import annotations

import numpy as np

from raildyn.integrate.initial import consistent_velocities


def kicked_state(vehicle, speed: float, lateral_velocity: float, wheelset: str | None = None):
    """Steady rolling at ``speed`` (m/s) with ``wheelset`` (default the first) moving
    sideways at ``lateral_velocity`` (m/s); the other velocities made consistent."""
    system = vehicle.system
    q, s, qd, sd = (np.array(v) for v in system.unpack(vehicle.initial_state(speed)))
    ws = vehicle.coordinates(wheelset or vehicle.wheelsets[0])
    qd[ws.start + 1] = lateral_velocity
    fixed = {ws.start, ws.start + 1, *(vehicle.coordinates(w).start for w in vehicle.wheelsets)}
    qd, sd = consistent_velocities(system, q, s, qd, sd, fixed=sorted(fixed))
    return system.pack(q, s, qd, sd)


def growth_rate(time, lateral, start: float) -> float | None:
    """Growth rate (1/s) of the positive peaks of ``lateral`` after ``start`` (s): the
    least-squares slope of their logarithm against time; ``None`` with fewer than 3."""
    from scipy.signal import find_peaks

    time, lateral = np.asarray(time), np.asarray(lateral)
    x = lateral - np.mean(lateral[time >= start])
    peaks, _ = find_peaks(x)
    peaks = peaks[(time[peaks] >= start) & (x[peaks] > 0.0)]
    if peaks.size < 3:
        return None
    return float(np.polyfit(time[peaks], np.log(x[peaks]), 1)[0])


def nonlinear_growth_rate(
    vehicle,
    speed: float,
    duration: float = 1.5,
    lateral_velocity: float = 1e-3,
    rtol: float = 1e-8,
    method: str = "DOP853",
):
    """``(growth rate (1/s), result)`` of the first wheelset's lateral motion after a kick.

    ``vehicle`` must be built with ``constant_speed = speed``; the rate is fitted over the
    last two thirds of ``duration`` (s) (``method``, :func:`raildyn.integrate.solver.simulate`,
    ``atol = rtol * 1e-4``).
    """
    from raildyn.integrate.solver import simulate

    y0 = kicked_state(vehicle, speed, lateral_velocity)
    result = simulate(
        vehicle.system,
        y0,
        duration,
        method=method,
        rtol=rtol,
        atol=rtol * 1e-4,
        output_interval=0.002,
    )
    lateral = result.y[:, vehicle.coordinates(vehicle.wheelsets[0]).start + 1]
    return growth_rate(result.t, lateral, duration / 3.0), result
