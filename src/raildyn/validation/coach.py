"""Validation case ``coach``: the Manchester benchmark vehicle 1 on straight track.

Static wheel loads against the weight; the linear modes of the inertial-frame model
(:mod:`raildyn.studies.vehicle_modes`) with the closed-form estimates of the car body's
modes beside them (:mod:`raildyn.vehicle.estimates`); the hunting mode and the linear
critical speed. Parameters: :func:`raildyn.vehicle.manchester_coach` (public values of
Iwnicki 1998, listed with their sources in ``docs/vehicle.md``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from raildyn.conventions import GRAVITY


@dataclass
class Quantity:
    """A value with its unit, a note and the model it came from (as the validation
    cases' :class:`raildyn.validation.cases.Quantity`)."""

    value: float | None
    unit: str
    note: str = ""
    model: str = "inertial frame"


@dataclass
class CoachFindings:
    """What :func:`coach_findings` measured: quantities by key, and notes."""

    quantities: dict[str, Quantity] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    simulated_time: float = 0.0


#: Speed (m/s) of the modes reported (the hunting mode and the bogie modes).
MODE_SPEED = 30.0
#: Speed range (m/s) of the linear critical-speed search.
SPEED_RANGE = (10.0, 120.0)

_BODY_MODES = (
    ("bounce", "z"),
    ("pitch", "pitch"),
    ("lateral", "y"),
    ("roll", "roll"),
    ("yaw", "yaw"),
)
_BOGIE_MODES = (
    ("bounce", "z"),
    ("pitch", "pitch"),
    ("roll", "roll"),
    ("lateral", "y"),
    ("yaw", "yaw"),
)


def _static(case: CoachFindings) -> None:
    from raildyn.vehicle import build_vehicle, manchester_coach

    coach = build_vehicle(manchester_coach())
    q, s = coach.static_state()
    system = coach.system
    _, _, multipliers = system.solve(0.0, q, s, np.zeros(system.n_q), np.zeros(system.n_s))
    loads = coach.vertical_wheel_loads(q, s, multipliers)
    weight = sum(b.mass for b in coach.description.bodies) + sum(
        w.mass for w in coach.description.wheelsets
    )
    case.quantities["coach_total_wheel_load_n"] = Quantity(
        float(loads.sum()), "N", "sum of the 8 vertical contact forces at static equilibrium"
    )
    case.quantities["coach_total_weight_n"] = Quantity(
        weight * GRAVITY, "N", f"closed form: {weight:.0f} kg x {GRAVITY} m/s^2"
    )
    case.quantities["coach_wheel_load_n"] = Quantity(
        float(loads.mean()), "N", f"mean of the 8 wheels; spread {np.ptp(loads):.3g} N"
    )
    case.quantities["coach_wheel_load_expected_n"] = Quantity(
        weight * GRAVITY / 8.0, "N", "weight / 8 (symmetry)"
    )


def _modes(case: CoachFindings) -> None:
    from raildyn.studies.vehicle_modes import first_mode, vehicle_modes
    from raildyn.vehicle import build_vehicle, manchester_coach
    from raildyn.vehicle.estimates import car_body_estimates

    # Like for like with the closed forms: their springs keep the track's directions, so
    # the undamped coach here has track-fixed suspension axes (the default coach's, fixed
    # in the bogie frames, turn the springs' preload with the frames: docs/vehicle.md).
    undamped = build_vehicle(
        manchester_coach(damping=0.0, axis_frame="inertial"), constant_speed=MODE_SPEED
    )
    estimates = car_body_estimates(undamped.description)
    _, named = vehicle_modes(undamped)
    for label, coordinate in _BODY_MODES:
        mode = first_mode(named, "car_body", coordinate)
        if mode is None:
            case.notes.append(f"no mode dominated by the car body's {coordinate}")
            continue
        case.quantities[f"coach_body_{label}_hz"] = Quantity(
            mode.frequency,
            "Hz",
            f"undamped coach (track-fixed suspension axes) at {MODE_SPEED:g} m/s, linearised; "
            f"{mode.share:.0%} of the mode's kinetic energy in the body's {coordinate}",
        )
        kind = {
            "bounce": "two-mass chain",
            "pitch": "two-mass chain",
            "lateral": "lower sway, body on both stages in series, massless frames",
            "roll": "upper sway, body on both stages in series, massless frames",
            "yaw": "one degree of freedom, both stages in series",
        }[label]
        case.quantities[f"coach_body_{label}_closed_form_hz"] = Quantity(
            estimates[f"{label}_hz"], "Hz", f"closed-form estimate ({kind})", model="closed form"
        )
    damped = build_vehicle(manchester_coach(), constant_speed=MODE_SPEED)
    modes, named = vehicle_modes(damped)
    frames = tuple(b.name for b in damped.description.bodies if b.name.endswith("_frame"))
    for label, coordinate in _BOGIE_MODES:
        mode = first_mode(named, frames, coordinate)
        if mode is None:
            case.notes.append(f"no mode dominated by a bogie frame's {coordinate}")
            continue
        case.quantities[f"coach_bogie_{label}_hz"] = Quantity(
            mode.frequency,
            "Hz",
            f"lowest mode led by a bogie frame's {coordinate}, damped "
            f"coach at {MODE_SPEED:g} m/s; damping ratio {mode.damping_ratio:.3f}",
        )
    k = modes.hunting()
    case.quantities["coach_hunting_frequency_hz"] = Quantity(
        float(modes.frequency[k]), "Hz", f"at {MODE_SPEED:g} m/s"
    )
    case.quantities["coach_hunting_damping_ratio"] = Quantity(
        float(modes.damping_ratio[k]), "-", f"at {MODE_SPEED:g} m/s"
    )
    case.quantities["coach_hunting_wavelength_m"] = Quantity(
        float(modes.wavelength[k]), "m", f"at {MODE_SPEED:g} m/s"
    )
    case.notes.append(
        "coach modes below 20 Hz at 30 m/s (damped): "
        + ", ".join(
            f"{m.name} {m.frequency:.2f} Hz (zeta {m.damping_ratio:.3f})"
            for m in named
            if m.frequency < 20.0
        )
    )


def _critical_speed(case: CoachFindings) -> None:
    from raildyn.studies import linear
    from raildyn.vehicle import build_vehicle, manchester_coach

    for creep, key, why in (
        (
            "kalker_linear",
            "coach_critical_speed_linear_ms",
            "Kalker's linear creep law, "
            "differentiable at zero creepage: the nonlinear runs grow at its eigenvalue",
        ),
        (
            "polach",
            "coach_critical_speed_linear_polach_ms",
            "Polach's law (friction 0.3) "
            "linearised by central differences per coordinate; not differentiable at zero "
            "creepage (its c_jj depends on the creepage's direction), so this figure depends "
            "on the linearisation scheme",
        ),
    ):
        coach = build_vehicle(manchester_coach(creep_model=creep), constant_speed=MODE_SPEED)
        vc, boundaries = linear.critical_speed(coach, SPEED_RANGE, grid=12, tolerance=0.05)
        band = ", ".join(f"{v:.2f} m/s ({kind})" for v, kind in boundaries) or "none"
        case.quantities[key] = Quantity(
            vc,
            "m/s",
            f"least stable oscillatory eigenvalue crosses zero for good in "
            f"{SPEED_RANGE[0]:g}-{SPEED_RANGE[1]:g} m/s; {why}; sign changes: {band}",
        )


#: Speed (m/s) of the nonlinear small-amplitude runs (above the linear critical speed).
RUN_SPEED = 100.0


def _growth(creep: str, speed: float, linear_rate: bool = True):
    """``(nonlinear rate, linear rate or None, run)`` at ``speed``; ``linear_rate=False``
    skips the linearisation (the Brent search needs only the run)."""
    from raildyn.studies import linear
    from raildyn.studies.vehicle_runs import nonlinear_growth_rate
    from raildyn.vehicle import build_vehicle, manchester_coach

    coach = build_vehicle(manchester_coach(creep_model=creep), constant_speed=speed)
    # LIEX4 in the compiled step loop at the same rtol 1e-8: the rates of DOP853 to 1e-6
    # relative at a third of its CPU time (docs/validation.md, "Timing")
    rate, result = nonlinear_growth_rate(coach, speed, method="auto")
    if not linear_rate:
        return rate, None, result
    modes = linear.modes(coach)
    return rate, float(modes.eigenvalues[modes.hunting()].real), result


def _nonlinear(case: CoachFindings, onset: bool) -> None:
    from scipy.optimize import brentq

    simulated = 0.0
    for creep in ("kalker_linear", "polach"):
        rate, linear_rate, result = _growth(creep, RUN_SPEED)
        simulated += float(result.t[-1])
        note = (
            f"first wheelset's lateral peaks over 0.5-1.5 s after a 1 mm/s kick at "
            f"{RUN_SPEED:g} m/s (amplitudes of micrometres), {creep}"
        )
        case.quantities[f"coach_growth_rate_nonlinear_{creep}_1_s"] = Quantity(rate, "1/s", note)
        case.quantities[f"coach_growth_rate_linear_{creep}_1_s"] = Quantity(
            linear_rate, "1/s", f"real part of the linearised hunting eigenvalue, {creep}"
        )
    if onset:

        def rate_at(speed):
            return _growth("polach", speed, linear_rate=False)[0]

        vc = brentq(rate_at, 90.0, 110.0, xtol=0.25)
        case.quantities["coach_critical_speed_nonlinear_small_amplitude_polach_ms"] = Quantity(
            vc,
            "m/s",
            "speed at which the small-amplitude nonlinear growth rate (Polach) "
            "crosses zero (Brent on runs of 1.5 s, to 0.25 m/s); the large-amplitude "
            "(limit-cycle) critical speed needs the multi-point contact of a later issue",
        )
    case.simulated_time = simulated


def coach_findings(nonlinear_onset: bool = True) -> CoachFindings:
    """The Manchester coach: static loads, linear modes, linear critical speeds, and the
    small-amplitude nonlinear growth rates (with the Polach onset if asked)."""
    case = CoachFindings()
    _static(case)
    _modes(case)
    _critical_speed(case)
    _nonlinear(case, nonlinear_onset)
    return case
