"""The validation cases of the reference thesis (ch. 4), run and measured.

Each case runs one scenario (or a set of them), measures the quantities the
thesis reports, draws figures like its Figs. 4.9-4.29 and records its wall time
and real-time factor. :func:`run_all` runs them in order and never stops at a
failed case: the failure is recorded and the other cases still run.

Settings (:class:`Settings`): ``full`` runs the thesis's scenarios at their
lengths, on the inertial-frame model, bisection and ramp included; ``quick``
shortens the runs, measures the traction acceleration and the braking slip on
short torque steps instead of the 31 s sequence, and finds the bisection and
ramp critical speeds on the TFR model (the linear critical speed of the
inertial-frame model is computed in both). Every quantity records which setting
and which model it came from.
"""

from __future__ import annotations

import functools
import math
import time as _time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from raildyn.errors import RaildynError

R0 = 0.425  # nominal rolling radius (m), thesis
TOTAL_MASS = 1200.0 + 10000.0  # wheelset + bogie frame (kg), Table 4.2
SPIN_INERTIA = 112.0  # wheelset Iyy (kg m^2), Table 4.2


@dataclass(frozen=True)
class Settings:
    """Lengths of the runs (s) and how the critical speeds are found."""

    name: str
    constant_speed_t_end: float
    unstable_t_end: float
    traction_braking_full_sequence: bool
    short_torque_t_end: float
    heavy_braking_t_end: float
    time_domain_model: str  # "inertial" or "tfr": model of the bisection and ramp
    bisection_t_end: float
    bisection_tolerance: float
    ramp_deceleration: float
    output_interval: float = 0.005
    variable_speed_t_end: float = 16.0
    #: The bisection's constant-speed runs (inertial model): the reference case's
    #: tolerance (error 1e-3 of the peak lateral displacement, docs/performance.md) and
    #: outputs every 10 ms (the peaks are refined by a parabola; the hunting at 1.8 Hz
    #: has 55 samples a period): the growth rates of rtol 1e-6 / 5 ms to 5e-5 1/s,
    #: 15 times below the smallest one of the bracket (docs/performance.md).
    bisection_rtol: float = 2e-5
    bisection_output_interval: float = 0.01
    #: Integrator of the other runs of :func:`raildyn.simulate` (at its default rtol 1e-6,
    #: atol 1e-9): ``"auto"`` takes LIEX4 in the compiled step loop; the validated numbers
    #: are DOP853's to within the integration tolerance (docs/validation.md, "Timing").
    method: str = "auto"


FULL = Settings("full", 8.0, 6.0, True, 0.0, 12.0, "inertial", 8.0, 0.5, 0.25)
QUICK = Settings("quick", 5.0, 3.0, False, 2.0, 6.0, "tfr", 12.0, 0.25, 0.1, 0.005, 16.0)


@dataclass
class Quantity:
    """A computed value with its unit, the model and setting it came from, and a note."""

    value: float | bool | None
    unit: str
    note: str = ""
    model: str = "inertial frame"


@dataclass
class CaseResult:
    """What one case produced."""

    name: str
    title: str
    quantities: dict[str, Quantity] = field(default_factory=dict)
    figures: list[Path] = field(default_factory=list)
    wall_time: float = 0.0
    simulated_time: float = 0.0
    error: str = ""
    notes: list[str] = field(default_factory=list)
    #: CPU time (s) of the process that ran the case, and how many numba kernels it had
    #: to compile for it (0 with a warm cache; :mod:`raildyn.validation.parallel`).
    cpu_time: float = 0.0
    kernels_compiled: int = 0

    @property
    def real_time_factor(self) -> float | None:
        """Simulated seconds per wall-clock second (-; > 1 is faster than real time),
        as in docs/performance.md; ``None`` for cases without a simulation."""
        if self.simulated_time <= 0.0 or self.wall_time <= 0.0:
            return None
        return self.simulated_time / self.wall_time


# ------------------------------------------------------------------ helpers
def _model():
    from raildyn.railway.vehicles import wheelset_in_bogie

    return wheelset_in_bogie()


def _simulate(model, scenario, t_end: float, settings: Settings, method: str | None = None):
    from raildyn.simulation import simulate

    return simulate(
        model, scenario, t_end, output_interval=settings.output_interval,
        method=method or settings.method,
    )  # fmt: skip


def _until_flange_contact(model, scenario, t_end: float, settings: Settings):
    """``(results, flange_time)``: the run, or its results up to a flange reaching the rail.

    Every run ends when a wheel's flange passes through its rail
    (:mod:`raildyn.railway.penetration`); above the critical speed that is where the
    hunting takes the wheelset. ``flange_time`` (s) is ``None`` if it does not happen.
    """
    from raildyn.errors import IntegrationError

    try:
        return _simulate(model, scenario, t_end, settings), None
    except IntegrationError as error:
        if error.results is None or "flange passes through the rail" not in str(error):
            raise
        return error.results, float(error.time)


def _plot(series: list[tuple[Any, str, str, str | None]], x: str, ylabel: str, out: Path,
          title: str, scale: float = 1.0) -> Path:  # fmt: skip
    """Lines ``(results, variable, label, contact)`` against ``distance`` or ``time``."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    from raildyn.results.plots import save_figure

    figure = Figure(figsize=(7.5, 3.4))
    axes = figure.add_subplot()
    for results, name, label, contact in series:
        xs = results.distance if x == "distance" else results.time
        axes.plot(xs, scale * results.series(name, contact), label=label, lw=1.0)
    axes.set_xlabel("distance travelled (m)" if x == "distance" else "time (s)")
    axes.set_ylabel(ylabel)
    axes.set_title(title, fontsize=9)
    axes.grid(True, alpha=0.3)
    axes.legend(fontsize=8)
    figure.tight_layout()
    return save_figure(figure, out)


@functools.cache
def _reference_table():
    """The reference pair's contact table (and its note), built once per process: the
    conicity, the TFR runs and the linear cross-check all use it."""
    from raildyn.studies import compare

    return compare.reference_table()


def _tfr_model():
    from raildyn.studies import compare

    table, note = _reference_table()
    return compare.tfr_model_for(compare.load_case("v15"), table), table, note


def _tfr_run(speed: float, kink, t_end: float, settings: Settings):
    from raildyn.railway.irregularities import LateralRamp
    from raildyn.tfr.simulate import simulate_tfr

    model, _, _ = _tfr_model()
    shape = LateralRamp(kink.amplitude, kink.at, kink.length)
    return simulate_tfr(
        model, speed, t_end, disturbance=shape, output_step=settings.output_interval
    )


def _oscillation(results, kink, speed: float) -> dict[str, float | None]:
    from raildyn.studies.compare import run_metrics

    start = (kink.at + kink.length) / speed  # the kink is behind the wheelset
    return run_metrics(results, start, equilibrium=float(kink.amplitude))


# ------------------------------------------------------------------ cases
def case_conicity(out: Path, settings: Settings) -> CaseResult:
    """Conicity of the reference pair and the Klingel wavelength it implies."""
    from raildyn.validation.checks import klingel_wavelength

    case = CaseResult("conicity", "Conicity of the reference wheel/rail pair")
    _, table, note = _tfr_model()
    conicity = table.linear_conicity()
    r0, l0 = table.nominal_radius, table.half_contact_distance()
    case.quantities["conicity"] = Quantity(
        conicity, "-", f"slope of the rolling radius difference / 2 at the centre; {note}",
        model="rigid contact geometry",
    )  # fmt: skip
    case.quantities["klingel_wavelength_m"] = Quantity(
        klingel_wavelength(r0, l0, conicity), "m",
        f"2 pi sqrt(r0 l0 / lambda), r0 = {r0:.4f} m, l0 = {l0:.4f} m", model="closed form",
    )  # fmt: skip
    return case


def _constant_speed_case(name, speed, out, settings, t_end, figure_numbers) -> CaseResult:
    from raildyn.scenarios import ConstantSpeed, reference_disturbance

    kink = reference_disturbance()
    case = CaseResult(name, f"Constant speed {speed:g} m/s after a 5 mm lateral kink")
    results, flange_time = _until_flange_contact(
        _model(), ConstantSpeed(speed, kink), t_end, settings
    )
    case.simulated_time = float(results.time[-1])
    tag = f"{int(speed)}ms"
    if flange_time is not None:
        # Hunting above the critical speed grows until the flange reaches the rail; with
        # one contact point per wheel the run ends there (the flange-contact issue).
        case.quantities[f"flange_contact_time_{tag}_s"] = Quantity(
            flange_time, "s", "the hunting reaches the flange: the run ends there"
        )
        case.notes.append(
            f"The hunting grows until the flange reaches the rail at t = {flange_time:.3f} s; "
            "the model has one contact point per wheel, so the run ends there and the "
            "quantities are of the motion before it."
        )
        t_end = min(t_end, flange_time)
    tfr = _tfr_run(speed, kink, t_end, settings)
    found = _oscillation(results, kink, speed)
    tfr_found = _oscillation(tfr, kink, speed)
    case.quantities[f"frequency_{tag}_hz"] = Quantity(found["frequency"], "Hz")
    case.quantities[f"damping_ratio_{tag}"] = Quantity(found["damping ratio"], "-")
    case.quantities[f"wavelength_{tag}_m"] = Quantity(found["wavelength"], "m")
    case.quantities[f"frame_phase_lag_{tag}_deg"] = Quantity(
        found["frame phase lag behind wheelset"], "deg"
    )
    case.quantities[f"frame_phase_lag_{tag}_tfr_deg"] = Quantity(
        tfr_found["frame phase lag behind wheelset"], "deg", model="TFR"
    )
    case.quantities[f"frequency_{tag}_tfr_hz"] = Quantity(tfr_found["frequency"], "Hz", model="TFR")
    case.quantities[f"wavelength_{tag}_tfr_m"] = Quantity(tfr_found["wavelength"], "m", model="TFR")
    case.quantities[f"spin_speed_{tag}_rads"] = Quantity(
        float(np.mean(results.series("wheelset_spin_speed"))), "rad/s", "mean over the run"
    )
    case.quantities[f"kinematic_spin_speed_{tag}_rads"] = Quantity(
        speed / R0, "rad/s", "V / r0", model="closed form"
    )
    fig = figure_numbers
    case.figures.append(_plot(
        [(results, "wheelset_lateral_displacement", "wheelset", None),
         (results, "bogie_frame_lateral_displacement", "bogie frame", None),
         (tfr, "wheelset_lateral_displacement", "wheelset, TFR", None)],
        "distance", "lateral displacement (mm)", out / f"{name}_lateral.png",
        f"{speed:g} m/s: lateral displacements (cf. Figs. {fig[0]})", 1e3,
    ))  # fmt: skip
    case.figures.append(_plot(
        [(results, "longitudinal_creep_force", "longitudinal", "right"),
         (results, "lateral_creep_force", "lateral", "right"),
         (tfr, "lateral_creep_force", "lateral, TFR", "right")],
        "time", "creep force, right wheel (kN)", out / f"{name}_creep.png",
        f"{speed:g} m/s: creep forces at the right contact (cf. Figs. {fig[1]})", 1e-3,
    ))  # fmt: skip
    if found["growth rate"] is not None:
        case.quantities[f"growth_rate_{tag}_per_s"] = Quantity(found["growth rate"], "1/s")
    return case


def case_15(out: Path, settings: Settings) -> CaseResult:
    return _constant_speed_case(
        "v15", 15.0, out, settings, settings.constant_speed_t_end, ("4.9-4.11", "4.12-4.15")
    )


def case_25(out: Path, settings: Settings) -> CaseResult:
    return _constant_speed_case(
        "v25", 25.0, out, settings, settings.constant_speed_t_end, ("4.16-4.17", "4.18")
    )


def case_30(out: Path, settings: Settings) -> CaseResult:
    return _constant_speed_case(
        "v30", 30.0, out, settings, settings.unstable_t_end, ("4.19", "4.20")
    )


def case_linear(out: Path, settings: Settings) -> CaseResult:
    """Eigenvalues of the inertial-frame model against speed; TFR cross-check."""
    from raildyn.railway.vehicles import wheelset_in_bogie
    from raildyn.studies import linear
    from raildyn.tfr import linear as tfr_linear

    case = CaseResult("linear", "Linear stability: eigenvalues against speed (root locus)")
    model = wheelset_in_bogie(constant_speed=15.0)
    vc, boundaries = linear.critical_speed(model, (2.0, 60.0), grid=59)
    tfr_model, _, _ = _tfr_model()
    tfr_vc = tfr_linear.critical_speed(tfr_model, (2.0, 60.0), grid=60, persistent=True)
    band = ", ".join(f"{v:.2f} m/s ({kind})" for v, kind in boundaries)
    case.quantities["critical_speed_linear_ms"] = Quantity(
        vc, "m/s", f"hunting eigenvalue crosses zero for good; all sign changes: {band}"
    )
    case.quantities["critical_speed_linear_tfr_ms"] = Quantity(tfr_vc, "m/s", model="TFR")
    m15 = linear.modes(model, 15.0)
    k = m15.hunting()
    case.quantities["hunting_frequency_linear_15ms_hz"] = Quantity(m15.frequency[k], "Hz")
    case.quantities["hunting_damping_linear_15ms"] = Quantity(m15.damping_ratio[k], "-")
    case.quantities["hunting_wavelength_linear_15ms_m"] = Quantity(m15.wavelength[k], "m")
    speeds = np.arange(4.0, 41.0, 2.0)
    locus = linear.root_locus(model, speeds)
    tfr_rows = [tfr_linear.modes(tfr_model, v) for v in speeds]
    tfr_freq = np.array([m.frequency[m.hunting()] for m in tfr_rows])
    tfr_zeta = np.array([m.damping_ratio[m.hunting()] for m in tfr_rows])
    tfr_locus = linear.RootLocus(speeds, np.full((speeds.size, 1), np.nan + 0j), tfr_freq,
                                 tfr_zeta, speeds / tfr_freq)  # fmt: skip
    path = out / "root_locus.png"
    linear.plot_root_locus(locus, path, tfr_locus=tfr_locus)
    case.figures.append(path)
    case.notes.append(
        "root locus data: " + ", ".join(
            f"{v:g} m/s: {f:.3f} Hz, zeta {z:.4f}"
            for v, f, z in zip(speeds, locus.hunting_frequency, locus.hunting_damping, strict=True)
        )
    )  # fmt: skip
    return case


def case_critical_speed(out: Path, settings: Settings) -> CaseResult:
    """Bisection over constant-speed runs and the ramp (slow deceleration)."""
    from raildyn.studies import critical_speed as cs

    case = CaseResult("critical_speed", "Critical speed: bisection and ramp")
    if settings.time_domain_model == "inertial":
        model = _model()
        # method "auto": the constant-speed runs take LIEX4 in the compiled step loop
        # (same bisection, same verdicts as DOP853 to 4 digits of the growth rates, 2.6
        # times less CPU, docs/engine.md); the ramp (a brake torque) stays on DOP853
        constant, _ = cs.inertial_runners(
            model, t_end=settings.bisection_t_end,
            output_interval=settings.bisection_output_interval, method="auto",
            rtol=settings.bisection_rtol,
        )  # fmt: skip
        _, ramp = cs.inertial_runners(
            model, t_end=settings.bisection_t_end, output_interval=settings.output_interval,
            method="auto",
        )  # fmt: skip
        label = "inertial frame"
        ramp_start, ramp_end = 27.0, 40.0
    else:
        model, _, _ = _tfr_model()
        constant, ramp = cs.tfr_runners(model, t_end=settings.bisection_t_end,
                                        disturbance_amplitude=0.002)  # fmt: skip
        label = "TFR"
        ramp_start, ramp_end = 25.0, 60.0
    bisection = cs.bisection_critical_speed(constant, 15.0, 30.0, settings.bisection_tolerance)
    case.quantities["critical_speed_bisection_ms"] = Quantity(
        bisection.critical_speed, "m/s",
        f"{len(bisection.runs)} runs of {settings.bisection_t_end:g} s, 2 mm disturbance; "
        f"stable at {bisection.stable_speed:.3f}, unstable at {bisection.unstable_speed:.3f} m/s",
        model=label,
    )  # fmt: skip
    trace = ramp(ramp_start, settings.ramp_deceleration, ramp_end)
    result = cs.ramp_critical_speed(trace)
    extinction = (
        "never below 10 % of the peak"
        if result.extinction_speed is None
        else f"below 10 % of the peak from {result.extinction_speed:.2f} m/s"
    )
    case.quantities["critical_speed_ramp_ms"] = Quantity(
        result.critical_speed, "m/s",
        f"from {ramp_start:g} m/s at -{settings.ramp_deceleration:g} m/s^2: envelope maximum "
        f"(peak {result.largest_amplitude * 1e3:.2f} mm); oscillation {extinction}",
        model=label,
    )  # fmt: skip
    case.simulated_time = bisection.simulated_time + trace.simulated_time
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    from raildyn.results.plots import save_figure

    figure = Figure(figsize=(7.5, 3.4))
    axes = figure.add_subplot()
    axes.plot(trace.speed, 1e3 * trace.lateral, lw=0.8)
    axes.axvline(result.critical_speed, color="r", lw=0.8, label="envelope maximum")
    axes.invert_xaxis()
    axes.set_xlabel("forward speed (m/s), decreasing")
    axes.set_ylabel("wheelset lateral (mm)")
    axes.set_title(f"ramp method ({label}), cf. Figs. 4.24-4.27", fontsize=9)
    axes.grid(True, alpha=0.3)
    axes.legend(fontsize=8)
    figure.tight_layout()
    case.figures.append(save_figure(figure, out / "ramp.png"))
    return case


def case_traction_braking(out: Path, settings: Settings) -> CaseResult:
    """Traction 5000 N m, coasting, braking 5000 N m (thesis Figs. 4.21-4.23)."""
    from raildyn.scenarios import TorqueSequence, reference_traction_braking
    from raildyn.scenarios.summaries import interval_summary
    from raildyn.validation.checks import rigid_rolling_acceleration

    case = CaseResult("traction_braking", "Traction and braking at 5000 N m")
    model = _model()
    # DOP853, not Settings.method: LIEX4 at the same rtol 1e-6 moves the fitted
    # acceleration by 8e-5 m/s^2 (0.99558 against 0.99566), beyond the 1e-4 to which it
    # matches the closed form at the contact radius (docs/validation.md, "Timing")
    run = functools.partial(_simulate, settings=settings, method="DOP853")
    if settings.traction_braking_full_sequence:
        scenario = reference_traction_braking()
        results = run(model, scenario, 32.0)
        traction = (1.0, 14.0)
        braking = (21.0, 31.0)
        runs = [results]
    else:
        t = settings.short_torque_t_end
        results = run(model, TorqueSequence(10.0, [(0.0, 5000.0)]), t)
        brake = run(model, TorqueSequence(25.0, [(0.0, -5000.0)]), t)
        traction = (0.5, t)
        braking = (0.5, t)
        runs = [results, brake]
        case.notes.append(
            f"quick: traction over {t:g} s from 10 m/s and braking over {t:g} s from 25 m/s "
            "instead of the thesis's 31 s sequence"
        )
    case.simulated_time = float(sum(r.time[-1] for r in runs))
    t, v = results.time, results.series("forward_speed")
    keep = (t >= traction[0]) & (t <= traction[1])
    acceleration = float(np.polyfit(t[keep], v[keep], 1)[0])
    case.quantities["traction_acceleration_ms2"] = Quantity(
        acceleration, "m/s^2", f"least-squares slope of the speed over {traction} s"
    )
    case.quantities["rigid_rolling_acceleration_ms2"] = Quantity(
        rigid_rolling_acceleration(5000.0, R0, TOTAL_MASS, SPIN_INERTIA), "m/s^2",
        "T / r0 / (M + I_y / r0^2), spin inertia counted", model="closed form",
    )  # fmt: skip
    contact_radius = float(v[0] / results.series("wheelset_spin_speed")[0])
    case.quantities["rigid_rolling_acceleration_contact_radius_ms2"] = Quantity(
        rigid_rolling_acceleration(5000.0, contact_radius, TOTAL_MASS, SPIN_INERTIA), "m/s^2",
        f"as rigid_rolling_acceleration_ms2 with the rolling radius at the contact, "
        f"{contact_radius:.5f} m (V0 / omega0)", model="closed form",
    )  # fmt: skip
    brake_results = runs[-1]
    summary = interval_summary(brake_results, braking[0], braking[1], R0)
    # The stand-in's rolling radius at the centred contact is not exactly r0: pure
    # rolling at the start of the run gives it as V0 / omega0.
    radius = float(
        brake_results.series("forward_speed")[0] / brake_results.series("wheelset_spin_speed")[0]
    )
    creep = interval_summary(brake_results, braking[0], braking[1], radius)
    case.quantities["braking_creep_slip_distance_m"] = Quantity(
        creep.slip_distance, "m",
        f"as braking_slip_distance_m but with the rolling radius at the contact, "
        f"{radius:.5f} m (V0 / omega0 of the initial pure rolling): the creep alone",
    )  # fmt: skip
    case.quantities["braking_slip_distance_m"] = Quantity(
        summary.slip_distance, "m",
        f"travelled {summary.distance:.3f} m - rolled {summary.rolled_distance:.3f} m "
        f"({summary.revolutions:.2f} rev, r0 = {R0} m) over {braking} s",
    )  # fmt: skip
    for res, label in zip(runs, ("traction", "braking"), strict=False):
        case.figures.append(_plot(
            [(res, "forward_speed", "forward speed (m/s)", None),
             (res, "wheelset_spin_speed", "spin speed (rad/s)", None)],
            "time", "speed", out / f"{label}_speed.png",
            f"{label}: speed and spin (cf. Figs. 4.21-4.23)",
        ))  # fmt: skip
    return case


#: Disturbances of the heavy-braking runs: a 1 mm kink (the skidding wheelset's own,
#: nearly linear, response over several seconds) and the reference 5 mm kink.
SMALL_KINK = 0.001


def _plot_lateral_yaw(runs, out: Path, title: str) -> Path:
    """Wheelset lateral displacement relative to the track and yaw against time."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    from raildyn.results.plots import save_figure

    figure = Figure(figsize=(7.5, 5.0))
    lateral, yaw = figure.add_subplot(2, 1, 1), figure.add_subplot(2, 1, 2, sharex=None)
    for results, label, lock in runs:
        centre = float(results.attrs.get("disturbance_equilibrium", 0.0))
        y = results.series("wheelset_lateral_displacement") - centre
        lateral.plot(results.time, 1e3 * y, lw=1.0, label=label)
        yaw.plot(results.time, 1e3 * results.series("wheelset_yaw_angle"), lw=1.0, label=label)
        if lock is not None:
            for axes in (lateral, yaw):
                axes.axvline(lock, color="k", lw=0.6, ls=":")
    lateral.set_ylabel("lateral rel. to track (mm)")
    yaw.set_ylabel("yaw (mrad)")
    yaw.set_xlabel("time (s); dotted: wheel lock")
    lateral.set_title(title, fontsize=9)
    for axes in (lateral, yaw):
        axes.grid(True, alpha=0.3)
        axes.legend(fontsize=8)
    figure.tight_layout()
    return save_figure(figure, out)


def _heavy_braking(name, friction, out, settings) -> CaseResult:
    from raildyn.conventions import GRAVITY
    from raildyn.scenarios import HeavyBraking, LateralKink, reference_disturbance
    from raildyn.scenarios.summaries import lateral_response, wheel_lock_summary
    from raildyn.validation.checks import adhesion_brake_torque, rigid_lock_time

    case = CaseResult(name, f"Heavy braking 25 kN m at 2 s from 25 m/s, friction {friction}")
    tag = f"mu{round(friction * 10):02d}"
    model = _model()
    runs = {}
    for label, kink in (("1 mm kink", LateralKink(SMALL_KINK, at=20.0)),
                        ("5 mm kink", reference_disturbance())):  # fmt: skip
        scenario = HeavyBraking(friction=friction, disturbance=kink)
        runs[label] = _simulate(model, scenario, settings.heavy_braking_t_end, settings)
    case.simulated_time = float(sum(r.time[-1] for r in runs.values()))
    results = runs["1 mm kink"]
    lock = wheel_lock_summary(results, 2.0)
    case.quantities[f"lock_time_{tag}_s"] = Quantity(
        None if lock is None else lock.time_to_lock, "s",
        "no wheel lock in the run" if lock is None
        else "from the brake step to the lock (omega r0 <= 0.5 % of V); friction brake "
        "-T_max tanh(omega_rel / 0.2 rad/s), reaction on the frame",
    )  # fmt: skip
    case.quantities[f"speed_at_lock_{tag}_ms"] = Quantity(
        None if lock is None else lock.speed_at_lock, "m/s", "forward speed at the lock"
    )
    case.quantities[f"rigid_lock_time_{tag}_s"] = Quantity(
        rigid_lock_time(25e3, friction, TOTAL_MASS, R0, SPIN_INERTIA, 25.0), "s",
        "I_y (V / r0) / (T - mu M g r0)", model="closed form",
    )  # fmt: skip
    if abs(friction - 0.3) < 1e-9:
        case.quantities["adhesion_brake_torque_nm"] = Quantity(
            adhesion_brake_torque(friction, TOTAL_MASS, R0), "N m", "mu M g r0",
            model="closed form",
        )  # fmt: skip
    if lock is None:
        case.notes.append("the wheel did not lock: no skid to measure")
        return case
    t, v = results.time, results.series("forward_speed")
    skid = (t >= lock.lock_time + 0.3) & (t <= t[-1] - 0.1)
    if skid.sum() > 10:
        case.quantities[f"skid_deceleration_{tag}_ms2"] = Quantity(
            -float(np.polyfit(t[skid], v[skid], 1)[0]), "m/s^2",
            f"slope of the speed after the lock; sliding friction alone gives mu g = "
            f"{friction * GRAVITY:.4f} m/s^2 (the whole weight on the rails, the locked "
            "wheel's tread sliding at the forward speed)",
        )  # fmt: skip
    held = results.series("wheelset_spin_speed")[skid]
    if held.size:
        hold = min(adhesion_brake_torque(friction, TOTAL_MASS, R0) / 25e3, 0.999)
        case.quantities[f"held_spin_{tag}_rads"] = Quantity(
            float(np.mean(held)), "rad/s",
            "spin of the held wheel: the brake's regularisation omega_0 atanh(T_hold / T_max) "
            f"with T_hold ~ mu M g r0 gives {0.2 * np.arctanh(hold):.4f} rad/s",
        )  # fmt: skip
    for label, run in runs.items():
        run_lock = wheel_lock_summary(run, 2.0)
        if run_lock is None or run.time[-1] <= run_lock.lock_time + 0.05:
            continue
        response = lateral_response(run, run_lock.lock_time)
        key = "small_kink" if label.startswith("1") else "reference_kink"
        kind = (
            f"oscillating, {response.zero_crossings} zero crossings"
            if response.oscillating
            else f"no oscillation ({response.zero_crossings} zero crossings)"
        )
        ending = response.end_event or "end of the run"
        case.quantities[f"skid_lateral_frequency_{tag}_{key}_hz"] = Quantity(
            response.frequency,
            "Hz",
            f"{label}: lateral displacement relative to the track after the lock, {kind}",
        )
        case.quantities[f"skid_lateral_growth_rate_{tag}_{key}_per_s"] = Quantity(
            response.growth_rate, "1/s",
            f"{label}: "
            + ("slope of ln|peak| of the half-cycle peaks" if response.oscillating
               else "slope of ln|y| over the second half of the skid"),
        )  # fmt: skip
        case.quantities[f"skid_largest_lateral_{tag}_{key}_m"] = Quantity(
            response.largest_lateral, "m",
            f"{label}: largest lateral displacement relative to the track after the lock; "
            f"largest yaw {response.largest_yaw * 1e3:.3f} mrad, final yaw "
            f"{response.final_yaw * 1e3:.3f} mrad",
        )  # fmt: skip
        case.quantities[f"skid_yaw_trend_{tag}_{key}_rads"] = Quantity(
            response.yaw_trend,
            "rad/s",
            f"{label}: least-squares slope of the wheelset yaw angle after the lock",
        )
        case.quantities[f"skid_end_time_{tag}_{key}_s"] = Quantity(
            float(run.time[-1]), "s",
            f"{label}: the run ended by {ending} at {run.time[-1]:.3f} s "
            f"({run.time[-1] - run_lock.lock_time:.3f} s after the lock), speed "
            f"{run.series('forward_speed')[-1]:.2f} m/s",
        )  # fmt: skip
    case.figures.append(_plot(
        [(results, "wheelset_spin_speed", "spin speed (rad/s)", None),
         (results, "forward_speed", "forward speed (m/s)", None)],
        "time", "speed", out / f"{name}_spin.png",
        f"heavy braking, friction {friction}: spin and speed (cf. Figs. 4.28-4.29)",
    ))  # fmt: skip
    locks = {label: wheel_lock_summary(run, 2.0) for label, run in runs.items()}
    case.figures.append(_plot_lateral_yaw(
        [(run, label, None if locks[label] is None else locks[label].lock_time)
         for label, run in runs.items()],
        out / f"{name}_lateral.png",
        f"heavy braking, friction {friction}: lateral motion before and after the lock "
        "(cf. Figs. 4.27-4.29)",
    ))  # fmt: skip
    return case


def case_heavy_braking_03(out: Path, settings: Settings) -> CaseResult:
    return _heavy_braking("heavy_braking_mu03", 0.3, out, settings)


def case_heavy_braking_01(out: Path, settings: Settings) -> CaseResult:
    return _heavy_braking("heavy_braking_mu01", 0.1, out, settings)


#: Disturbance of the variable-speed runs: a 2 mm lateral bump over 2 m at x = 20 m (as
#: the bisection's), small enough that the hunting stays off the flange above the onset.
VARIABLE_SPEED_BUMP = (0.002, 20.0, 2.0)
VARIABLE_SPEED_TORQUE = 5000.0  # N m, the thesis's traction/braking torque (Fig. 4.21)
VARIABLE_SPEED_AT = 2.5  # s, when the torque is applied (thesis)


def creep_torque(torque: float) -> float:
    """``F r0`` (N m) of the creep force ``F = M a`` that an axle ``torque`` (N m) transmits
    while it accelerates the vehicle at ``a = T / (r0 (M + I_y / r0^2))`` (rigid rolling):
    the rest of the torque spins the axle up. The linear model at constant speed with this
    torque has the run's creep working point."""
    return torque * TOTAL_MASS / (TOTAL_MASS + SPIN_INERTIA / R0**2)


def _variable_speed_run(initial_speed, torque, field, settings):
    """A 2 mm bump, then the torque step at 2.5 s (or a longitudinal field from 0 s)."""
    from raildyn.scenarios import LateralBump, TorqueSequence
    from raildyn.scenarios.definitions import flange_contact_event
    from raildyn.simulation import simulate

    amplitude, at, length = VARIABLE_SPEED_BUMP
    bump = LateralBump(amplitude, at=at, length=length)
    scenario = TorqueSequence(
        initial_speed, [(VARIABLE_SPEED_AT, 0.0), (VARIABLE_SPEED_AT, torque)], disturbance=bump
    )
    model = _model() if field == 0.0 else _model().rebuild(longitudinal_field=field)
    flange = flange_contact_event(scenario.configure(model), bump)
    return simulate(
        model, scenario, settings.variable_speed_t_end,
        output_interval=settings.output_interval, events=[flange], method=settings.method,
    )  # fmt: skip


def _predicted_turns(results, start, torque_before, torque_after):
    """The quasi-steady linear prediction of the run read by the run's own estimator
    (:func:`raildyn.studies.critical_speed.predicted_envelope_growth`), the hunting
    curves used and the linear onsets of the torque after the step."""
    from raildyn.results.metrics import stability_boundaries
    from raildyn.studies.critical_speed import hunting_curve, predicted_envelope_growth

    constant = wheelset_in_bogie_constant()
    t = results.time
    window = t >= start
    t, v = t[window], results.series("forward_speed")[window]
    history = np.where(t >= VARIABLE_SPEED_AT, torque_after, torque_before)
    grid = np.arange(17.0, np.ceil(v.max()) + 1.5, 1.0)  # below the onset under traction
    curves = [hunting_curve(constant, grid, torque_after)]
    if torque_before != torque_after:
        v0 = float(v[0])
        curves.append(hunting_curve(constant, [v0 - 0.5, v0, v0 + 0.5], torque_before))
    predicted = predicted_envelope_growth(t, v, history, curves)
    onsets = stability_boundaries(
        lambda speed: float(curves[0](speed).real), (grid[0], grid[-1]), grid.size, 0.005
    )
    return predicted, curves, onsets


def _variable_speed(name, title, initial_speed, torque, key, turn_kind, out, settings, field=0.0):
    """A torque step at 2.5 s (or a longitudinal field, no torque) after a lateral bump;
    where the hunting envelope turns, and where the linear model predicts it."""
    from raildyn.scenarios.summaries import envelope_growth_against_speed
    from raildyn.simulation import events_of

    case = CaseResult(name, title)
    amplitude, at, length = VARIABLE_SPEED_BUMP
    results = _variable_speed_run(initial_speed, torque, field, settings)
    case.simulated_time = float(results.time[-1])
    start = (at + length) / initial_speed
    growth = envelope_growth_against_speed(results, start)
    turns = [(v, kind) for v, kind in growth.turning_speeds if kind == turn_kind]
    ending = [f"{n} at {t:.3f} s" for n, t in events_of(results)] or ["the end time"]
    speed_end = float(results.series("forward_speed")[-1])
    vc = _onset_without_torque()
    if field == 0.0:
        working = creep_torque(torque)
        before = 0.0
        drive = f"{torque:+g} N m from {VARIABLE_SPEED_AT:g} s"
        working_note = f"creep torque F r0 = M a r0 = {working:+.0f} N m after the step"
    else:
        acceleration = field * TOTAL_MASS / (TOTAL_MASS + SPIN_INERTIA / R0**2)
        working = before = -SPIN_INERTIA * acceleration / R0
        drive = f"no torque, a longitudinal field of {field:+.4f} m/s^2 on every body"
        working_note = f"creep torque of the axle's spin-up -I_y a / r0 = {working:+.0f} N m"
    predicted, curves, onsets = _predicted_turns(results, start, before, working)
    predicted_turns = [v for v, kind in predicted.turning_speeds if kind == turn_kind]
    onset_note = ", ".join(f"{v:.2f} m/s ({k})" for v, k in onsets) or "none in 17-33 m/s"
    all_turns = ", ".join(f"{v:.2f} m/s ({k})" for v, k in growth.turning_speeds) or "none"
    case.quantities[f"hunting_turn_{key}_ms"] = Quantity(
        turns[0][0] if turns else None, "m/s",
        f"from {initial_speed:g} m/s, {drive}, after a "
        f"{amplitude * 1e3:g} mm lateral bump: speed where the local slope of ln|peak| "
        f"(6 half-cycle peaks per fit) turns {turn_kind.replace('->', ' to ')}; all sign "
        f"changes: {all_turns}; linear critical speed at constant speed without torque "
        f"{vc:.2f} m/s; run ended by {', '.join(ending)} at {speed_end:.2f} m/s",
    )  # fmt: skip
    case.quantities[f"hunting_turn_{key}_predicted_ms"] = Quantity(
        predicted_turns[0] if predicted_turns else None, "m/s",
        f"the same estimator on exp(int sigma dt) sin(int omega dt), sigma + i omega the "
        f"linear model's hunting eigenvalue at constant speed with the run's {working_note}"
        f"{' (0 N m before it)' if field == 0.0 else ''}, along the run's speed history; "
        f"linear onset with that torque: "
        f"{onset_note}",
        model="inertial frame, linear",
    )  # fmt: skip
    if growth.peak_time.size >= 2:
        half_periods = np.diff(growth.peak_time)
        freq = 0.5 / half_periods
        case.notes.append(
            f"hunting frequency {freq[0]:.3f} Hz at {growth.peak_speed[0]:.2f} m/s, "
            f"{freq[-1]:.3f} Hz at {growth.peak_speed[-1]:.2f} m/s (from the peak spacing); "
            f"largest peak {1e3 * growth.peak_amplitude.max():.3f} mm"
        )
        case.quantities[f"hunting_frequency_start_{key}_hz"] = Quantity(
            float(np.mean(freq[:4])), "Hz",
            f"mean of the first 4 half-period spacings, near {growth.peak_speed[0]:.2f} m/s",
        )  # fmt: skip
        case.quantities[f"hunting_frequency_end_{key}_hz"] = Quantity(
            float(np.mean(freq[-4:])), "Hz",
            f"mean of the last 4 half-period spacings, near {growth.peak_speed[-1]:.2f} m/s",
        )  # fmt: skip
    case.notes.append(
        "local growth rate against speed: " + ", ".join(
            f"{v:.2f} m/s: {r:+.3f} 1/s" for v, r in zip(growth.speed[::3], growth.growth_rate[::3],
                                                          strict=True)
        )
    )  # fmt: skip
    offset = curves[0](growth.speed).real - growth.growth_rate
    case.notes.append(
        f"linear growth rate at constant speed with the creep torque {working:+.0f} N m minus "
        f"the envelope's: mean {np.mean(offset):+.4f} 1/s, rms {np.sqrt(np.mean(offset**2)):.4f}"
        " 1/s"
    )
    case.figures.append(_plot_envelope(
        results, growth, vc, out / f"{name}.png", title, curves[0], predicted
    ))  # fmt: skip
    return case


@functools.cache
def _onset_without_torque() -> float | None:
    """The reference model's linear critical speed without torque in 18-30 m/s (m/s),
    as the variable-speed cases quote it: computed once per process, not once a case."""
    from raildyn.studies import linear

    return linear.critical_speed(wheelset_in_bogie_constant(), (18.0, 30.0), grid=7)[0]


def wheelset_in_bogie_constant():
    """The reference model at constant speed (the linear analysis's setting)."""
    from raildyn.railway.vehicles import wheelset_in_bogie

    return wheelset_in_bogie(constant_speed=15.0)


def _plot_envelope(results, growth, critical_speed, out: Path, title: str, curve, predicted):
    """Lateral displacement against speed; the envelope's growth rate against speed with
    the linear hunting eigenvalue's real part (with the run's creep torque) and what the
    estimator reads on the linear prediction."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    from raildyn.results.plots import save_figure

    figure = Figure(figsize=(7.5, 5.0))
    top, bottom = figure.add_subplot(2, 1, 1), figure.add_subplot(2, 1, 2)
    top.plot(results.series("forward_speed"),
             1e3 * results.series("wheelset_lateral_displacement"), lw=0.7)  # fmt: skip
    top.plot(growth.peak_speed, 1e3 * growth.peak_amplitude, "r.", ms=3, label="|peaks|")
    top.set_ylabel("wheelset lateral (mm)")
    top.set_title(title + " (cf. Figs. 4.24-4.26)", fontsize=9)
    bottom.plot(growth.speed, growth.growth_rate, "o-", ms=3, label="d ln A / dt, simulation")
    bottom.plot(predicted.speed, predicted.growth_rate, "k--", lw=1.0,
                label="estimator on the linear prediction")  # fmt: skip
    speeds = np.linspace(curve.speeds[0], curve.speeds[-1], 200)
    bottom.plot(speeds, curve(speeds).real, "g-", lw=0.8,
                label=f"linear, constant speed, {curve.torque:+.0f} N m")  # fmt: skip
    bottom.axhline(0.0, color="k", lw=0.6)
    if critical_speed is not None:
        for axes in (top, bottom):
            axes.axvline(critical_speed, color="g", lw=0.8, ls=":",
                         label="linear critical speed, no torque")  # fmt: skip
    lo, hi = np.min(growth.speed, initial=curve.speeds[-1]), np.max(growth.speed, initial=0.0)
    for axes in (top, bottom):
        axes.set_xlim(min(lo, critical_speed or lo) - 1.0, max(hi, critical_speed or hi) + 1.0)
    bottom.set_xlabel("forward speed (m/s)")
    bottom.set_ylabel("envelope growth rate (1/s)")
    for axes in (top, bottom):
        axes.grid(True, alpha=0.3)
        axes.legend(fontsize=7)
    figure.tight_layout()
    return save_figure(figure, out)


def case_hunting_turn_braking(out: Path, settings: Settings) -> CaseResult:
    return _variable_speed(
        "hunting_turn_braking", "Braking from 32 m/s at 2.5 s: where the hunting turns",
        32.0, -VARIABLE_SPEED_TORQUE, "braking", "growing->decaying", out, settings,
    )  # fmt: skip


def case_hunting_turn_traction(out: Path, settings: Settings) -> CaseResult:
    return _variable_speed(
        "hunting_turn_traction", "Traction from 20 m/s at 2.5 s: where the hunting turns",
        20.0, VARIABLE_SPEED_TORQUE, "traction", "decaying->growing", out, settings,
    )  # fmt: skip


def case_hunting_turn_no_torque(out: Path, settings: Settings) -> CaseResult:
    """The two variable-speed runs with the same acceleration and no axle torque: a
    longitudinal field ``T / (r0 M)`` on every body (the vehicle accelerates at the torque
    runs' rate; the only creep force is the axle's spin-up)."""
    field = VARIABLE_SPEED_TORQUE / (R0 * TOTAL_MASS)  # m/s^2
    acceleration = field * TOTAL_MASS / (TOTAL_MASS + SPIN_INERTIA / R0**2)
    case = CaseResult(
        "hunting_turn_no_torque", "The variable-speed runs without a torque (speed change alone)"
    )
    for sign, key, kind, speed_at_step in (
        (-1.0, "braking_no_torque", "growing->decaying", 32.0),
        (1.0, "traction_no_torque", "decaying->growing", 20.0),
    ):
        initial = round(speed_at_step - sign * acceleration * VARIABLE_SPEED_AT, 1)
        title = f"No torque, {sign * acceleration:+.3f} m/s^2 from {initial:g} m/s"
        part = _variable_speed(
            f"hunting_turn_{key}", title, initial, 0.0, key, kind, out, settings, sign * field
        )
        case.quantities.update(part.quantities)
        case.figures += part.figures
        case.notes += part.notes
        case.simulated_time += part.simulated_time
    return case


def case_critical_speed_torque(out: Path, settings: Settings) -> CaseResult:
    """Linear critical speed at constant speed against a constant axle torque, with Polach's
    and with Kalker's linear creep law; the rate term of a changing speed."""
    from raildyn.railway.vehicles import wheelset_in_bogie
    from raildyn.studies import linear

    case = CaseResult("critical_speed_torque", "Linear critical speed against the axle torque")
    torques = np.array([-1.0, -0.5, 0.0, 0.5, 1.0]) * VARIABLE_SPEED_TORQUE
    found = {}
    for law in ("polach", "kalker_linear"):
        model = wheelset_in_bogie(constant_speed=22.0, creep_model=law)
        found[law] = [linear.critical_speed(model, (15.0, 31.0), 9, torque=t)[0] for t in torques]
    polach, kalker = found["polach"], found["kalker_linear"]
    for sign, k in (("plus", -1), ("minus", 0)):
        case.quantities[f"critical_speed_linear_torque_{sign}_ms"] = Quantity(
            polach[k], "m/s",
            f"hunting eigenvalue's onset at constant speed, steady rolling with "
            f"{torques[k]:+g} N m on the axle (the prescribed speed takes the force), Polach; "
            f"Kalker linear: {kalker[k]:.2f} m/s; without torque {polach[2]:.2f} m/s "
            f"(Kalker linear {kalker[2]:.2f} m/s)",
            model="inertial frame, linear",
        )  # fmt: skip
        case.quantities[f"critical_speed_linear_kalker_torque_{sign}_ms"] = Quantity(
            kalker[k], "m/s", "as critical_speed_linear_torque_*, Kalker's linear creep law",
            model="inertial frame, linear",
        )  # fmt: skip
    case.notes.append(
        "critical speed (m/s) against torque (N m): "
        + ", ".join(
            f"{t:+g}: Polach {p:.2f}, Kalker linear {q:.2f}"
            for t, p, q in zip(torques, polach, kalker, strict=True)
        )
    )
    drift = linear.amplitude_drift(wheelset_in_bogie(constant_speed=22.6), float(polach[2]))
    case.quantities["hunting_rate_term_kappa_sm"] = Quantity(
        drift.kappa, "s/m",
        f"d ln A/dt = sigma(V) + kappa dV/dt at {drift.speed:.2f} m/s without torque (WKB with "
        f"the left eigenvector); d sigma/dV there {drift.speed_slope:.4f} 1/m, so 1 m/s^2 "
        f"moves the turn by {-drift.kappa / drift.speed_slope:+.3f} m/s",
        model="inertial frame, linear",
    )  # fmt: skip
    case.figures.append(_plot_critical_speed_torque(torques, polach, kalker, out))
    return case


def _plot_critical_speed_torque(torques, polach, kalker, out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    from raildyn.results.plots import save_figure

    figure = Figure(figsize=(5.5, 3.6))
    axes = figure.add_subplot(1, 1, 1)
    axes.plot(torques, polach, "o-", label="Polach")
    axes.plot(torques, kalker, "s--", label="Kalker linear")
    axes.set_xlabel("axle torque at constant speed (N m)")
    axes.set_ylabel("linear critical speed (m/s)")
    axes.set_title("Hunting onset against the traction/braking torque", fontsize=9)
    axes.grid(True, alpha=0.3)
    axes.legend(fontsize=8)
    figure.tight_layout()
    return save_figure(figure, out / "critical_speed_torque.png")


def case_curving(out: Path, settings: Settings) -> CaseResult:
    """Free wheelset on a canted curve: pure rolling line, balance speed
    (:mod:`raildyn.validation.curving`)."""
    from raildyn.validation.curving import curving_quantities

    case = CaseResult("curving", "Free wheelset on a canted curve: pure rolling, balance speed")
    values, case.simulated_time = curving_quantities()
    for name, (value, unit, note, model) in values.items():
        case.quantities[name] = Quantity(float(value), unit, note, model=model)
    return case


def case_coach_curving(out: Path, settings: Settings) -> CaseResult:
    """The Manchester coach on a canted curve at the balance speed and above it
    (:mod:`raildyn.validation.vehicle_curving`)."""
    from raildyn.validation.vehicle_curving import coach_curving_quantities

    case = CaseResult("coach_curving", "Manchester coach on a canted curve: lateral balance")
    values, case.simulated_time = coach_curving_quantities()
    for name, (value, unit, note, model) in values.items():
        case.quantities[name] = Quantity(float(value), unit, note, model=model)
    return case


def case_coach_tight_curve(out: Path, settings: Settings) -> CaseResult:
    """The Manchester coach with flange contact through a tight curve at low speed
    (:mod:`raildyn.validation.coach_flange_curving`)."""
    from raildyn.validation.coach_flange_curving import tight_curve_quantities

    case = CaseResult("coach_tight_curve", "Manchester coach in a 250 m curve: flange contact")
    values, case.simulated_time = tight_curve_quantities()
    for name, (value, unit, note) in values.items():
        case.quantities[name] = Quantity(value, unit, note)
    return case


CASES: dict[str, Callable[[Path, Settings], CaseResult]] = {
    "conicity": case_conicity,
    "linear": case_linear,
    "v15": case_15,
    "v25": case_25,
    "v30": case_30,
    "critical_speed": case_critical_speed,
    "traction_braking": case_traction_braking,
    "heavy_braking_mu03": case_heavy_braking_03,
    "heavy_braking_mu01": case_heavy_braking_01,
    "hunting_turn_braking": case_hunting_turn_braking,
    "hunting_turn_traction": case_hunting_turn_traction,
    "hunting_turn_no_torque": case_hunting_turn_no_torque,
    "critical_speed_torque": case_critical_speed_torque,
    "curving": case_curving,
    "coach": lambda out, settings: _coach_case(out, settings),
    "coach_curving": case_coach_curving,
    "coach_tight_curve": case_coach_tight_curve,
    "flange": lambda out, settings: case_flange(out, settings),  # defined below
    "coach_tfr": lambda out, settings: _coach_tfr_case(out, settings),
}


def _coach_tfr_case(out: Path, settings: Settings) -> CaseResult:
    """The Manchester coach in the TFR formulation (:mod:`raildyn.validation.coach_tfr`)."""
    from raildyn.validation.coach_tfr import coach_tfr_quantities

    case = CaseResult("coach_tfr", "Manchester coach, track-following model: modes, curve")
    values, case.simulated_time, case.figures = coach_tfr_quantities(out)
    for name, (value, unit, note) in values.items():
        case.quantities[name] = Quantity(value, unit, note, model="track-following")
    return case


def _coach_case(out: Path, settings: Settings) -> CaseResult:
    """The Manchester coach on straight track (:mod:`raildyn.validation.coach`)."""
    from raildyn.validation.coach import coach_findings

    found = coach_findings(nonlinear_onset=settings.name == "full")
    case = CaseResult("coach", "Manchester benchmark coach (vehicle 1) on straight track")
    case.quantities = {
        key: Quantity(q.value, q.unit, q.note, q.model) for key, q in found.quantities.items()
    }
    case.notes = list(found.notes)
    case.simulated_time = found.simulated_time
    return case


def case_flange(out: Path, settings: Settings) -> CaseResult:
    """Limit cycle, nonlinear critical speed and flange climbing with flange contact
    (the runs of :mod:`raildyn.validation.flange`)."""
    from raildyn.validation.flange import (
        amplitude,
        flange_climb,
        limit_cycle,
        limit_cycle_end,
        ramp_down,
        skid,
    )

    case = CaseResult("flange", "Flange contact: limit cycle, ramp down, flange climbing")
    t_end = max(8.0, settings.unstable_t_end + 2.0)
    results = limit_cycle(t_end, settings.output_interval)
    reached = float(results.time[-1])
    lateral = results.series("wheelset_lateral_displacement_to_track")
    past = reached >= t_end - 1e-9 and float(np.max(np.abs(lateral))) > 0.009
    case.quantities["limit_cycle_amplitude_30ms_m"] = Quantity(
        amplitude(results), "m", f"30 m/s, last 2 s of {t_end:g} s, relative to the track"
    )
    flange = np.column_stack([results.series("flange_normal_force", c) for c in ("right", "left")])
    case.quantities["flange_contact_runs_past_9mm"] = Quantity(
        bool(past), "-",
        f"the run reaches {reached:g} s with |y| up to {np.max(np.abs(lateral)) * 1e3:.2f} mm; "
        f"flange normal force up to {flange.max() / 1e3:.1f} kN",
    )  # fmt: skip
    case.quantities["contact_jumps_30ms"] = Quantity(
        int(results.attrs.get("contact_jump_count", 0)), "-",
        "jumps of the constrained (tread) point: folds of its gap basin (B/A < 0.01 or the "
        "basin merged with a neighbour), detected as events and re-seeded; "
        f"{results.attrs.get('contact_jumps') or 'none'}. On the reference pair the tread "
        "point stays on the 1:20 cone (B = 1.67 1/m throughout) and would reach the 14 mm "
        "flange-root arc only at about 29 mm of shift; tread and flange are held as a "
        "two-point contact (constraint + elastic point), so no jump is needed",
    )  # fmt: skip
    hold, deceleration = 6.0, 2.0 * settings.ramp_deceleration
    ramp, hold = ramp_down(hold, deceleration, 15.0, settings.output_interval)
    series = (ramp.time, ramp.series("forward_speed"),
              ramp.series("wheelset_lateral_displacement_to_track"), hold)  # fmt: skip
    speed, plateau = limit_cycle_end(*series, fraction=0.9)
    half, _ = limit_cycle_end(*series, fraction=0.5)
    note = (
        f"from the 30 m/s limit cycle ({plateau * 1e3:.2f} mm) at -{deceleration:g} m/s^2: "
        f"the amplitude falls below 90 % of it at this speed, below 50 % at {half} m/s "
        "(the decay lags the ramp)"
    )
    case.quantities["critical_speed_nonlinear_ms"] = Quantity(speed, "m/s", note)
    skid_time = 0.0
    for friction in (0.1, 0.3):
        run = skid(friction, settings.heavy_braking_t_end, settings.output_interval)
        skid_time += float(run.time[-1])
        force = np.column_stack([run.series("flange_normal_force", c) for c in ("right", "left")])
        loaded = np.nonzero(force.max(axis=1) > 0.0)[0]
        through = loaded.size > 0 and float(run.time[-1]) > float(run.time[loaded[0]]) + 0.5
        first = f"flange contact from {run.time[loaded[0]]:.2f} s" if loaded.size else "no flange"
        lateral = np.abs(run.series("wheelset_lateral_displacement_to_track"))
        widest = (
            f"; |y| to the track at most {lateral.max() * 1e3:.2f} mm (at "
            f"{run.time[np.argmax(lateral)]:.2f} s), below the 9.475 mm where the flange "
            "touches: the sliding friction damps the skid before it reaches the flange, the "
            "run is not stopped (no derailment, no jump) and ends at the scenario's speed floor"
            if not loaded.size
            else ""
        )
        case.quantities[f"skid_runs_past_flange_mu{round(friction * 10):02d}"] = Quantity(
            bool(through), "-",
            f"heavy braking after the 5 mm kink, friction {friction:g}: {run.attrs['events']}; "
            f"{first}, flange force up to {force.max() / 1e3:.1f} kN, run to "
            f"{run.time[-1]:.2f} s; contact jumps: {run.attrs.get('contact_jump_count', 0)}"
            f"{widest}",
        )  # fmt: skip
    # FASTSIM: its friction saturates at mu (Polach's falls with the slip speed: the
    # flange then uses 0.19 of the nominal 0.3 and lifts at Nadal's Y/Q for 0.19)
    climb = flange_climb(creep_model="fastsim")
    setting = (
        f"FASTSIM creep; {climb['wheel']} wheel, flange angle "
        f"{math.degrees(climb['flange_angle']):.2f} deg, friction {climb['friction']:g} "
        f"(the flange contact uses {climb['friction_used']:.3f} along t2 at the lift: Nadal "
        f"{climb['nadal']:.4f} for it), angle of attack {climb['alpha'] * 1e3:g} mrad, "
        f"{climb['speed']:g} m/s, lateral force growing {climb['force_rate'] / 1e3:g} kN/s at rail "
        "height, "
        f"lift at {climb['time']:.3f} s"
    )
    case.quantities["nadal_limit_yq"] = Quantity(
        climb["nadal_nominal"], "-", setting, model="Nadal"
    )
    case.quantities["wheel_lift_yq"] = Quantity(
        climb["y_over_q"] if climb["lifted"] else None, "-", setting
    )
    case.simulated_time = reached + float(ramp.time[-1]) + climb["time"] + skid_time
    return case


ON_REQUEST = frozenset({"coach_tight_curve"})
"""Cases run only when named (``--case``): the coach through the 250 m curve with flange
contact, whose run through the transition took 20 CPU minutes for its first 2.9 s on a
loaded machine and has not yet been seen to complete its 9 s."""


def default_cases(registry=None) -> list[str]:
    """The cases a run without ``--case`` makes: every case of ``registry`` (default
    :data:`CASES`) but those of :data:`ON_REQUEST`."""
    registry = CASES if registry is None else registry
    return [name for name in registry if name not in ON_REQUEST]


def run_case(name: str, out: Path, settings: Settings) -> CaseResult:
    """Run one case, timing it; a failure is recorded in ``error``, not raised."""
    start, cpu = _time.perf_counter(), _time.process_time()
    try:
        case = CASES[name](out, settings)
    except (RaildynError, ValueError, np.linalg.LinAlgError) as exc:
        case = CaseResult(name, name, error=f"{type(exc).__name__}: {exc}")
    case.wall_time = _time.perf_counter() - start
    case.cpu_time = _time.process_time() - cpu
    return case


def run_all(out: Path, settings: Settings, only=None, progress=None) -> list[CaseResult]:
    """Run every case (or those named in ``only``) in order."""
    names = default_cases() if not only else [n for n in CASES if n in set(only)]
    results = []
    for name in names:
        if progress is not None:
            progress(f"case {name} ...")
        case = run_case(name, out, settings)
        results.append(case)
        if progress is not None:
            rtf = case.real_time_factor
            progress(
                f"case {name}: {case.wall_time:.1f} s wall, {case.cpu_time:.1f} s CPU"
                + (f", real-time factor {rtf:.2f}" if rtf is not None else "")
                + (f", FAILED: {case.error}" if case.error else "")
            )
    return results
