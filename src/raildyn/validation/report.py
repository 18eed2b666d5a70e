"""Write the validation report: ``validation.json``, ``report.md`` and the figures.

``validation.json`` maps each quantity name to ``{"value", "unit", "rbd", "vampire",
"note"}``: the computed value, the reference thesis's RBD and VAMPIRE values
(:data:`raildyn.validation.reference.PUBLISHED`, ``null`` where it gives none) and a
note saying how the value was obtained (model, setting) and, where the numbers
differ, why. Every file is written atomically.
"""

from __future__ import annotations

import json
import os
import platform
import time as _time
from pathlib import Path

import numpy as np

from raildyn.results.writers import write_atomically
from raildyn.validation.cases import CaseResult, Settings
from raildyn.validation.parallel import run_cases
from raildyn.validation.reference import PUBLISHED, REFERENCE_SOURCE, REQUIRED

SKID = (
    "After the lock the brake holds the wheel at nearly zero spin and the wheelset skids: "
    "the creepage is about -1, every creep force saturates at mu N and points against the "
    "slip velocity of the contact, which is the forward velocity plus the lateral velocity. "
    "So the lateral creep force is -mu N y_dot / V (a weak damping, mu W / V = 2.4 kN s/m "
    "at mu = 0.3 and 14 m/s, against the ~7 MN lateral creep coefficient of the rolling "
    "wheelset) and depends on neither the lateral displacement nor the yaw: the lateral "
    "creep stiffness that guides a rolling wheelset (via the yaw, f22 psi) falls to zero. "
    "What is left is a sway of the wheelset and frame together (11 200 kg) on the "
    "gravitational stiffness of the contact geometry, damped by that friction: the model "
    "gives 0.21 Hz for both frictions (effective stiffness M (2 pi f)^2 = 19 kN/m; the "
    "contact-angle term Q d(tan d_L - tan d_R)/dy of the stand-in is 10 kN/m, the rest is "
    "not identified) and a decay rate close to -mu W / (2 M V) (-0.105 1/s at mu = 0.3, "
    "-0.025 1/s at mu = 0.1, measured -0.097 and -0.031). The yaw has no restoring creep "
    "moment either (equal longitudinal forces mu N on both wheels) and drifts "
    "(skid_yaw_trend_*). With the reference 5 mm kink at mu = 0.1 the lateral motion in "
    "progress at the lock runs straight on to the flange clearance in 0.38 s without "
    "turning (the thesis: 'grows without oscillating'); at mu = 0.3 the thesis calls the "
    "very-low-frequency motion unstable, here it is a slowly decaying sway with a drifting "
    "heading."
)
"""What happens after the wheel lock (the heavy-braking cases)."""

HUNTING_TURN = (
    "The turn is where the hunting growth rate at the run's creep working point vanishes, "
    "not where the torque-free one does. An axle torque T that accelerates the vehicle "
    "transmits the creep force M a (torque M a r0 = 0.948 T, the rest spins the axle up); "
    "at constant speed with that torque the linear model's hunting eigenvalue moves by "
    "about +-0.07 1/s (traction destabilises, braking stabilises), so its onset moves from "
    "22.61 m/s to 25.15 m/s under -4738 N m and to 19.10 m/s under +4738 N m "
    "(critical_speed_linear_torque_*: 25.33 and 18.89 m/s at +-5000 N m). Braking from 32 "
    "m/s the envelope therefore turns at 25.15 m/s; in traction from 20 m/s the hunting "
    "grows as soon as the torque is on (20 m/s is above 19.10 m/s) and the 20.38 m/s "
    "reported is where the estimator's 6-peak window leaves the torque step (the same "
    "estimator on the linear prediction reads 20.40 m/s: hunting_turn_*_predicted_ms). The "
    "speed change itself does almost nothing: with the same acceleration and no torque "
    "(hunting_turn_*_no_torque_ms) the turns are within 0.3 m/s of 22.61 m/s, and the WKB "
    "rate term is -0.0004 s/m (hunting_rate_term_kappa_sm): hunting has a fixed wavelength, "
    "so its amplitude does not follow the omega^-1/2 of a mass-spring oscillator. Kalker's "
    "linear law (no saturation) moves the onset by -1.0/+1.1 m/s at +-5000 N m: the "
    "kinematic part (the slip direction turns with the wheel, so the traction force has a "
    "lateral component T/r0 psi in phase with the lateral velocity); Polach's law triples "
    "it (mostly through the spin creepage, which couples the longitudinal and lateral "
    "forces at the saturated working point). The thesis's 27 m/s belongs to its LW2 "
    "profile; the frequency falls with "
    "speed as it says (V over a wavelength of about 13.9 m)."
)
"""Why the variable-speed turns lie where they do."""

#: Why computed and published numbers differ (physics, not tuning).
EXPLANATIONS = {
    "conicity": (
        "raildyn runs on public stand-in profiles (the measured Queensland Rail LW2 wheel is "
        "not public): a conical tread on the AS60 head at 1:20; the thesis's 0.054 is derived "
        "from its own 13.25 m wavelength, VAMPIRE's 0.049 from its profile tables."
    ),
    "wavelength_15ms_m": (
        "Within 4 % of Klingel's kinematic value (klingel_wavelength_m): the finite creep "
        "coefficients, the frame's inertia and suspension and the gravitational stiffness "
        "modify the kinematic oscillation. The TFR model (frequency_15ms_tfr_hz, "
        "wavelength_15ms_tfr_m) and the linear eigenvalue analysis "
        "(hunting_wavelength_linear_15ms_m) give the same 13.8 m, so the difference from "
        "Klingel is the model's dynamics, not numerics. VAMPIRE's 14 m is close; RBD's "
        "13.25 m is the kinematic value of its conicity 0.054."
    ),
    "damping_ratio_25ms": (
        "Negative: at 25 m/s the stand-in runs above its own linear critical speed "
        "(critical_speed_linear_ms, about 22.6 m/s), so the hunting grows slowly; the "
        "thesis's 25 m/s run is stable because its critical speed is about 27 m/s."
    ),
    "frequency_15ms_hz": "f = V / wavelength; the difference follows the wavelength's.",
    "frequency_25ms_hz": "f = V / wavelength; wavelength nearly independent of speed.",
    "critical_speed_linear_ms": (
        "The stand-in's own physics: the Hopf point of the hunting mode depends on the "
        "conicity and its growth with amplitude, the creep coefficients (Polach on Hertz "
        "ellipses here, Kalker's tables in VAMPIRE) and the yaw stiffness; nothing is tuned "
        "toward the thesis's 27 m/s. The TFR model on the same geometry agrees "
        "(critical_speed_linear_tfr_ms). Below the onset a weak low-speed band (about "
        "6.5-9 m/s, a frame yaw/lateral mode meeting the kinematic frequency) is unstable "
        "in both formulations."
    ),
    "critical_speed_bisection_ms": (
        "With a 2 mm disturbance the runs stay nearly linear, so bisection finds the linear "
        "onset to within the growth-rate resolution of a finite run; a lower value than the "
        "linear one means the larger amplitude is less stable (conicity rising with "
        "amplitude: a subcritical bifurcation). The thesis's 27 m/s belongs to its LW2 "
        "profile."
    ),
    "critical_speed_ramp_ms": (
        "Envelope maximum of a slowly decelerating run: where the growth rate at the "
        "current amplitude is zero. From a large-amplitude start it lies at or below the "
        "linear value (subcritical Hopf); the 'dies out' speed depends on the deceleration "
        "through the decay time of a lightly damped mode and is given in the note only."
    ),
    "traction_acceleration_ms2": (
        "The thesis's 5 % shortfall against 1.05 m/s^2 is the axle's spin inertia, not creep: "
        "rigid rolling with I_y = 112 kg m^2 counted gives 0.995 m/s^2 "
        "(rigid_rolling_acceleration_ms2), and with the stand-in's rolling radius at the "
        "contact the closed form matches the simulation to 1e-4 "
        "(rigid_rolling_acceleration_contact_radius_ms2): steady creep shifts the wheel's "
        "speed by a constant, it does not change the acceleration."
    ),
    "spin_speed_25ms_rads": "V / r at the contact (kinematic_spin_speed_25ms_rads = V / r0).",
    "braking_slip_distance_m": (
        "Defined as in the thesis: distance travelled minus r0 times the rotation, with the "
        "nominal r0 = 0.425 m. Two parts: the longitudinal creepage that transmits the brake "
        "force (braking_creep_slip_distance_m, with the rolling radius at the contact) and "
        "the difference between that radius and r0 (the stand-in's contact sits slightly off "
        "the tape circle), which counts r0 x rotation too long and subtracts. The thesis's "
        "0.10 m is the difference of two rounded distances."
    ),
    "frame_phase_lag_15ms_deg": (
        "The frame's lag depends on how far the hunting frequency lies above the frame's "
        "lateral/yaw modes on the primary suspension; the TFR model on the same parameters "
        "gives the same lag (frame_phase_lag_15ms_tfr_deg). The thesis reads 'about 180 "
        "degrees' from a plot."
    ),
    "lock_time_mu03_s": (
        "Compare the rigid-wheel estimate I_y omega0 / (T - mu M g r0) = 0.60 s "
        "(rigid_lock_time_mu03_s): once the creep force saturates at mu N the wheel "
        "decelerates at the rate of the excess torque. The thesis's 'about 1 s' is read "
        "from a plot."
    ),
    "lock_time_mu01_s": "Rigid-wheel estimate 0.32 s; the thesis says 'under 0.5 s'.",
    "skid_lateral_frequency_mu03_small_kink_hz": SKID,
    "skid_lateral_frequency_mu01_small_kink_hz": SKID,
    "skid_deceleration_mu03_ms2": (
        "Locked wheel: the whole weight slides, so the deceleration is mu g; the 0.1 % above "
        "it is the suspension's transient and the dynamic normal forces."
    ),
    "held_spin_mu03_rads": (
        "The friction brake is regularised Coulomb friction, -T_max tanh(omega / omega_0), "
        "omega_0 = 0.2 rad/s: holding the creep torque mu M g r0 needs omega = omega_0 "
        "atanh(mu M g r0 / T_max). An exact stick would need a switching (or stiff) model; "
        "0.13 rad/s is 0.05 m/s at the tread, a creepage of -0.998 instead of -1."
    ),
    "hunting_turn_braking_ms": HUNTING_TURN,
    "hunting_turn_traction_ms": HUNTING_TURN,
    "hunting_turn_braking_predicted_ms": HUNTING_TURN,
    "hunting_turn_traction_predicted_ms": HUNTING_TURN,
    "critical_speed_linear_torque_plus_ms": HUNTING_TURN,
    "critical_speed_linear_torque_minus_ms": HUNTING_TURN,
    "hunting_turn_braking_no_torque_ms": (
        "A longitudinal field T / (r0 M) on every body gives the torque runs' acceleration "
        "without their creep force; the wheel's spin-up needs a creep torque -I_y a / r0 "
        "(+-262 N m, opposite to the acceleration), whose own linear onset (22.29 m/s at "
        "+262, 22.60 m/s at -262 N m with Polach) the turns follow."
    ),
    "hunting_turn_traction_no_torque_ms": (
        "See hunting_turn_braking_no_torque_ms: the speed change alone does not move the turn."
    ),
}


def _entry(name: str, quantity, settings: Settings) -> dict:
    published = PUBLISHED.get(name)
    notes = [f"{quantity.model}, {settings.name} setting"]
    if quantity.note:
        notes.append(quantity.note)
    if published is not None:
        notes.append(f"reference: {published.source}")
    if name in EXPLANATIONS:
        notes.append(EXPLANATIONS[name])
    value = quantity.value
    if value is not None:  # a yes/no finding stays true/false, a count an integer
        if isinstance(value, bool | int | np.integer):
            value = bool(value) if isinstance(value, bool) else int(value)
        else:
            value = float(value)
    return {
        "value": value,
        "unit": quantity.unit,
        "rbd": None if published is None else published.rbd,
        "vampire": None if published is None else published.vampire,
        "note": ". ".join(notes),
    }


def validation_map(cases: list[CaseResult], settings: Settings) -> dict[str, dict]:
    """The quantity map of ``validation.json``; required names missing from the runs
    (a failed case) are present with ``value`` null and the failure in the note."""
    out: dict[str, dict] = {}
    for case in cases:
        for name, quantity in case.quantities.items():
            out[name] = _entry(name, quantity, settings)
    failures = "; ".join(f"{c.name}: {c.error}" for c in cases if c.error)
    for name in REQUIRED:
        if name not in out:
            published = PUBLISHED[name]
            out[name] = {
                "value": None, "unit": published.unit, "rbd": published.rbd,
                "vampire": published.vampire,
                "note": f"not computed ({failures or 'case not run'})",
            }  # fmt: skip
    return out


def _fmt(value) -> str:
    if value is None:
        return "-"
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def report_markdown(cases, quantities, settings: Settings, total_wall: float, out: Path,
                    workers: str = "1 process") -> str:  # fmt: skip
    """The text of ``report.md``; ``workers`` says where the cases ran."""
    lines = [
        "# raildyn validation report",
        "",
        f"Setting: **{settings.name}**. Total wall time {total_wall:.1f} s on "
        f"{platform.node() or 'this machine'} ({platform.python_implementation()} "
        f"{platform.python_version()}, cases on {workers}). Generated by `raildyn validate`.",
        "",
        f"Reference: {REFERENCE_SOURCE}; the published values are in "
        "`raildyn.validation.reference`. raildyn runs on public stand-in profiles; nothing is "
        "tuned toward the published numbers, and the notes explain the differences.",
        "",
        "## Quantities",
        "",
        "| quantity | value | unit | RBD | VAMPIRE |",
        "| --- | --- | --- | --- | --- |",
    ]
    for name, q in quantities.items():
        lines.append(
            f"| `{name}` | {_fmt(q['value'])} | {q['unit']} | {_fmt(q['rbd'])} | "
            f"{_fmt(q['vampire'])} |"
        )
    lines += ["", "## Notes on each quantity", ""]
    lines += [f"* `{name}`: {q['note']}" for name, q in quantities.items()]
    lines += [
        "",
        "## Cases, timing and real-time factor",
        "",
        "| case | wall time (s) | CPU time (s) | simulated (s) | real-time factor "
        "(simulated / wall) | status |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for c in cases:
        rtf = c.real_time_factor
        status = "ok" if not c.error else f"FAILED: {c.error}"
        lines.append(
            f"| {c.name} | {c.wall_time:.1f} | {c.cpu_time:.1f} | {c.simulated_time:.2f} | "
            f"{'-' if rtf is None else f'{rtf:.2f}'} | {status} |"
        )
    for c in cases:
        lines += ["", f"## {c.title}", ""]
        lines += [f"* {n}" for n in c.notes]
        for fig in c.figures:
            rel = Path(fig).relative_to(out) if Path(fig).is_absolute() else Path(fig)
            lines.append(f"![{rel.stem}]({rel.as_posix()})")
    return "\n".join(lines) + "\n"


def write_report(out_dir, settings: Settings, only=None, progress=None, workers: int | None = 1,
                 scheduler=None) -> dict:  # fmt: skip
    """Run the cases and write ``validation.json``, ``report.md`` and figures to ``out_dir``.

    Returns the quantity map. ``validation.json`` also carries the timing of each
    case under the key ``"_cases"`` (wall time, simulated time, real-time factor).
    ``workers`` (1: one after the other in this process; ``None``: one process per
    core) and ``scheduler``: :func:`raildyn.validation.parallel.run_cases`.
    """
    out = Path(out_dir).resolve()
    figures = out / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    start = _time.perf_counter()
    cases = run_cases(figures, settings, only=only, progress=progress, workers=workers,
                      scheduler=scheduler)  # fmt: skip
    total = _time.perf_counter() - start
    quantities = validation_map(cases, settings)
    payload = dict(quantities)
    payload["_cases"] = {
        "setting": settings.name,
        "total_wall_time_s": total,
        "cases": [
            {"name": c.name, "wall_time_s": c.wall_time, "simulated_time_s": c.simulated_time,
             "real_time_factor": c.real_time_factor, "error": c.error or None}
            for c in cases
        ],
    }  # fmt: skip
    text = json.dumps(payload, indent=2) + "\n"
    write_atomically(out / "validation.json", lambda tmp: Path(tmp).write_text(text))
    where = (
        "a Dask cluster" if scheduler not in (None, "processes", "threads", "synchronous")
        else "1 process" if workers == 1 or scheduler in ("threads", "synchronous")
        else f"{workers or os.cpu_count()} local processes"
    )  # fmt: skip
    md = report_markdown(cases, quantities, settings, total, out, where)
    write_atomically(out / "report.md", lambda tmp: Path(tmp).write_text(md))
    return payload
