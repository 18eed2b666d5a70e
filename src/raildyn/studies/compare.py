"""Run one scenario in the TFR model and in the inertial-frame model, side by side.

The reference thesis (ch. 4.4-4.6, Figs. 4.9-4.27) compares its inertial-frame
program with VAMPIRE, a track-following code: lateral displacements of wheelset
and frame, creep forces at the right contact, wavelength, frequency and the
critical speed. :func:`compare` does the same for raildyn's two formulations:

* the scenario (a scenario file, :mod:`raildyn.scenarios.config`, or one of the
  built-in :data:`CASES`) is run in the inertial-frame model when that model is
  available, and in the TFR model;
* for a torque-driven scenario the TFR model, which cannot take torques, runs at
  the speed profile the inertial-frame model output (as VAMPIRE did in the thesis,
  Figs. 4.25, 4.27); without that output the rigid-rolling estimate is used and
  said so;
* the metrics of both runs (wavelength, frequency, damping, peak displacements,
  frame phase lag, creep-force amplitudes) and the TFR linear critical speed are
  written as a table, with overlaid plots and the differences explained.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from raildyn.conventions import GRAVITY
from raildyn.errors import ParameterError, RaildynError, ScenarioError
from raildyn.results import metrics
from raildyn.results.dataset import Results
from raildyn.scenarios.config import load_scenario_file, validate_scenario
from raildyn.simulation import run_scenario
from raildyn.tfr import linear
from raildyn.tfr.creep_laws import LibraryCreepLaw, creep_law
from raildyn.tfr.model import TFRModel
from raildyn.tfr.simulate import simulate_tfr
from raildyn.tfr.tables import ContactTable, conical_table, table_from_geometry

#: Conicity (-) the thesis derives from its inertial-frame wavelength (13.25 m, with
#: r0 = 0.425 m and contact points 1140 mm apart): the fallback table while the
#: reference profiles are unavailable.
REFERENCE_CONICITY = 0.054

_KINK = {"type": "kink", "amplitude": 0.005, "length": 2.0, "position": 20.0}

#: Built-in cases after the thesis: constant speed with a lateral track bump
#: (Figs. 4.9-4.20) and traction/braking with the speed as output (Figs. 4.24-4.27).
#: The thesis gives neither the shape nor the size of its disturbance; as in
#: ``examples/scenarios/reference_15ms_kink.toml``, a 5 mm lateral kink of the track
#: built up over 2 m, 20 m after the start, is assumed.
CASES: dict[str, dict[str, Any]] = {
    "v15": {
        "scenario": {"type": "constant_speed", "speed": 15.0, "disturbance": _KINK},
        "simulation": {"t_end": 8.0, "output_interval": 0.005},
    },
    "v25": {
        "scenario": {"type": "constant_speed", "speed": 25.0, "disturbance": _KINK},
        "simulation": {"t_end": 8.0, "output_interval": 0.005},
    },
    "v30": {
        "scenario": {"type": "constant_speed", "speed": 30.0, "disturbance": _KINK},
        "simulation": {"t_end": 6.0, "output_interval": 0.005},
    },
    "braking": {
        "scenario": {
            "type": "torque_sequence",
            "initial_speed": 32.0,
            "torque": [[0.0, 0.0], [2.5, -5000.0]],
            "disturbance": _KINK,
        },
        "simulation": {"t_end": 10.0, "output_interval": 0.005},
    },
    "traction": {
        "scenario": {
            "type": "torque_sequence",
            "initial_speed": 20.0,
            "torque": [[0.0, 0.0], [2.5, 5000.0]],
            "disturbance": _KINK,
        },
        "simulation": {"t_end": 10.0, "output_interval": 0.005},
    },
}

#: Why the two formulations differ (reference thesis ch. 4.4; Wickens 2003; Iwnicki 2006).
DIFFERENCES = (
    "Frame: the TFR model describes small motions relative to a frame moving along the "
    "track at the prescribed speed; the inertial-frame model integrates the absolute "
    "motion (3 translations + Euler parameters per body), so large rotations, the "
    "wheelset's spin and pitch and its longitudinal motion are exact there.",
    "Speed: an input V(t) of the TFR model; an output of the inertial-frame model when "
    "torques act (the TFR model then runs at the inertial model's speed).",
    "Contact: the TFR model interpolates pre-computed tables of the rigid contact in the "
    "lateral shift (no yaw dependence, normal forces from the static wheel load, no "
    "dynamic load transfer); the inertial-frame model solves the contact constraints at "
    "every step, with normal forces from the constraint multipliers.",
    "Creepages: the TFR model uses the linearised kinematic creepages (small yaw, wheelset "
    "spin fixed at V / r0, no spin perturbation); the inertial-frame model takes them from "
    "the exact material velocities at the contact points.",
    "Wheelset pitch is absent from the TFR model (as in VAMPIRE).",
)


@dataclass
class ModelRun:
    """One model's run of the scenario and its metrics."""

    label: str
    results: Results | None
    note: str = ""
    metrics: dict[str, float | None] = field(default_factory=dict)


@dataclass
class Comparison:
    """What :func:`compare` produced."""

    case: str
    tfr: ModelRun
    inertial: ModelRun
    critical_speed_tfr: float | None
    files: list[Path]
    notes: list[str]

    def table(self) -> list[tuple[str, str, float | None, float | None, float | None]]:
        """Rows ``(quantity, unit, inertial, TFR, difference in % of inertial)``."""
        rows = []
        for key, unit in METRIC_UNITS.items():
            a = self.inertial.metrics.get(key)
            b = self.tfr.metrics.get(key)
            diff = None
            if a is not None and b is not None and a != 0.0:
                diff = 100.0 * (b - a) / abs(a)
            rows.append((key, unit, a, b, diff))
        rows.append(("linear critical speed", "m/s", None, self.critical_speed_tfr, None))
        return rows


#: Unit of each comparison metric (SI).
METRIC_UNITS = {
    "wavelength": "m",
    "frequency": "Hz",
    "damping ratio": "-",
    "growth rate": "1/s",
    "peak wheelset lateral displacement": "m",
    "peak bogie frame lateral displacement": "m",
    "frame phase lag behind wheelset": "deg",
    "longitudinal creep force amplitude (right)": "N",
    "lateral creep force amplitude (right)": "N",
}


# ------------------------------------------------------------------ inputs
def load_case(case: str):
    """The scenario of ``case``: a built-in name of :data:`CASES` or a scenario file path."""

    if case in CASES:
        return validate_scenario(CASES[case], source=f"built-in case {case!r}")
    path = Path(case)
    if not path.exists():
        raise ScenarioError(
            f"case = {case!r}: neither a built-in case ({', '.join(CASES)}) nor a scenario file"
        )
    return load_scenario_file(path)


def reference_table(config=None) -> tuple[ContactTable, str]:
    """The contact table of the reference case and a note saying what it was made from.

    Uses the reference profiles (``raildyn.railway.reference_case``) and the rigid
    contact geometry when they are available, else the conical table of
    :data:`REFERENCE_CONICITY`.
    """
    wheel_load = 0.5 * (1200.0 + 10000.0) * GRAVITY
    try:
        from raildyn.railway import reference_case
    except ImportError as exc:
        note = (
            f"reference profiles not available ({exc}); conical table lambda = "
            f"{REFERENCE_CONICITY} (the thesis's conicity from its 13.25 m wavelength)"
        )
        return conical_table(REFERENCE_CONICITY, wheel_load=wheel_load), note
    track = reference_case.reference_track()
    wheelset = reference_case.reference_wheelset_profiles()
    table = table_from_geometry(track, wheelset, wheel_load, shift_limit=0.009)
    return table, f"table from the rigid contact geometry: {table.source}"


def tfr_model_for(config, table: ContactTable) -> TFRModel:
    """The TFR model with the scenario file's model overrides applied."""
    from raildyn.railway.vehicles.parameters import (
        RigidBodyInertia,
        SpringDamper,
        Suspension,
        WheelsetInBogieParameters,
    )

    section = config.model
    params = WheelsetInBogieParameters()
    changes: dict[str, Any] = {}
    if section.friction is not None:
        changes["friction"] = section.friction
    if section.frame_height is not None:
        changes["frame_height"] = section.frame_height
    for body in ("wheelset", "bogie_frame"):
        over = getattr(section, body)
        if over is not None:
            base = getattr(params, body)
            values = {k: v for k, v in over.model_dump().items() if v is not None}
            changes[body] = RigidBodyInertia(**{**base.__dict__, **values})
    if section.suspension is not None:
        s = params.suspension
        parts = {}
        for direction in ("longitudinal", "lateral", "vertical"):
            over = getattr(section.suspension, direction)
            base = getattr(s, direction)
            if over is not None:
                values = {k: v for k, v in over.model_dump().items() if v is not None}
                base = SpringDamper(**{**base.__dict__, **values})
            parts[direction] = base
        spacing = section.suspension.half_spacing or s.half_spacing
        changes["suspension"] = Suspension(**parts, half_spacing=spacing)
    if changes:
        params = params.with_changes(**changes)
    if section.creep_model == "kalker_linear":
        law = creep_law("kalker_linear")
    elif section.creep_model == "polach" and section.polach_condition is None:
        law = creep_law("polach")
    else:
        from raildyn.contact.creep import creep_model

        law = LibraryCreepLaw(creep_model(section.creep_model, condition=section.polach_condition))
    return TFRModel(table, params, creep=law)


def disturbance_of(config):
    """The track's lateral displacement of the scenario (both rails), or ``None``."""
    from raildyn.railway.irregularities import LateralBump, LateralRamp

    d = config.scenario.disturbance
    if d.type == "none":
        return None
    shape = LateralBump if d.type == "bump" else LateralRamp
    return shape(float(d.amplitude), float(d.position), float(d.length))


def rigid_rolling_speed(config, t_end: float) -> tuple[np.ndarray, np.ndarray]:
    """Speed samples of a torque sequence for a rigid, slip-free rolling wheelset.

    ``dV/dt = T(t) / (r0 (M + I_y / r0^2))`` with the total mass ``M`` and the
    axle's spin inertia ``I_y``; the thesis's estimate (ch. 4.5, 1.05 m/s^2 for
    5 kN m) without the spin inertia. Only a stand-in for the inertial model's
    output. The torque is the scenario's own ``torque_at(t)`` (piecewise linear,
    steps right-continuous), so that two points at one time keep their order.
    """
    scenario = config.scenario
    r0 = 0.425
    mass = 1200.0 + 10000.0 + 112.0 / r0**2
    breaks = [float(t) for t, _ in scenario.torque if 0.0 <= float(t) <= t_end]
    # Sample on a fine grid plus each breakpoint, so that a step is resolved exactly.
    t = np.unique(np.concatenate((np.linspace(0.0, t_end, 2001), breaks)))
    # On each interval [t_k, t_k+1] the torque is linear (every break is a grid point):
    # the trapezoid of the value just after t_k and the value just before t_k+1 is exact.
    after = np.array([scenario.torque_at(float(time)) for time in t[:-1]])
    before = np.array([scenario.torque_at(float(np.nextafter(time, -np.inf))) for time in t[1:]])
    increments = 0.5 * (after + before) * np.diff(t) / (r0 * mass)
    v = scenario.initial_speed + np.concatenate(([0.0], np.cumsum(increments)))
    # The TFR creepages divide by V: a stand-in profile that brakes to rest is held
    # at 1 m/s (stated in the comparison's notes by the caller).
    return t, np.maximum(v, 1.0)


# ------------------------------------------------------------------ models
def run_inertial(config) -> tuple[Results | None, str]:
    """Run the scenario in the inertial-frame model: ``(results, "")``, or what it kept
    and why it failed."""
    try:
        return run_scenario(config, write=False), ""
    except RaildynError as exc:
        return getattr(exc, "results", None), f"inertial-frame run failed: {exc}"


def _amplitude(values: np.ndarray, time: np.ndarray, after: float) -> float:
    """Half the peak-to-peak excursion (N) after time ``after`` (s)."""
    part = values[time >= after]
    if part.size == 0:
        raise ParameterError(
            "disturbance_time", after, f"no output after it (the run ends at {time[-1]:.6g} s)"
        )
    return 0.5 * float(part.max() - part.min())


def run_metrics(
    results: Results, disturbance_time: float, equilibrium: float = 0.0
) -> dict[str, float | None]:
    """The comparison metrics of one run (SI; see :data:`METRIC_UNITS`).

    ``equilibrium`` (m) is the track's lateral displacement after the disturbance
    (the amplitude of a kink), about which wheelset and frame oscillate.
    """
    t = results.time
    after = t >= disturbance_time
    y = results.series("wheelset_lateral_displacement")
    frame = results.series("bogie_frame_lateral_displacement")
    found = metrics.oscillation_metrics(
        t[after], y[after], results.distance[after], equilibrium=equilibrium
    )
    out: dict[str, float | None] = {
        "wavelength": found.wavelength,
        "frequency": found.frequency,
        "damping ratio": found.damping_ratio,
        "growth rate": found.growth_rate,
        "peak wheelset lateral displacement": float(np.abs(y).max()),
        "peak bogie frame lateral displacement": float(np.abs(frame).max()),
    }
    try:
        out["frame phase lag behind wheelset"] = metrics.phase_lag(
            t[after], y[after], frame[after], equilibrium=(equilibrium, equilibrium)
        )
    except (ParameterError, ValueError, np.linalg.LinAlgError):
        out["frame phase lag behind wheelset"] = None
    for key, name in (
        ("longitudinal creep force amplitude (right)", "longitudinal_creep_force"),
        ("lateral creep force amplitude (right)", "lateral_creep_force"),
    ):
        out[key] = _amplitude(results.series(name, "right"), t, disturbance_time)
    return out


# ------------------------------------------------------------------ output
def _overlay(runs: list[ModelRun], out_dir: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    from raildyn.results.plots import save_figure

    files = []
    styles = {"inertial-frame": "-", "TFR": "--"}
    figure = Figure(figsize=(8.0, 4.0))
    axes = figure.add_subplot()
    for run in runs:
        if run.results is None:
            continue
        d = run.results.distance
        style = styles.get(run.label, "-")
        for name, label in (
            ("wheelset_lateral_displacement", "wheelset"),
            ("bogie_frame_lateral_displacement", "bogie frame"),
        ):
            axes.plot(d, 1e3 * run.results.series(name), style, label=f"{label}, {run.label}")
    axes.set_xlabel("distance travelled (m)")
    axes.set_ylabel("lateral displacement (mm)")
    axes.grid(True, alpha=0.3)
    axes.legend(fontsize=8)
    files.append(save_figure(figure, out_dir / "lateral_displacement.png"))

    figure = Figure(figsize=(8.0, 5.0))
    top, bottom = figure.subplots(2, 1, sharex=True)
    for run in runs:
        if run.results is None:
            continue
        t = run.results.time
        style = styles.get(run.label, "-")
        top.plot(t, 1e-3 * run.results.series("longitudinal_creep_force", "right"), style,
                 label=run.label)  # fmt: skip
        bottom.plot(t, 1e-3 * run.results.series("lateral_creep_force", "right"), style,
                    label=run.label)  # fmt: skip
    top.set_ylabel("longitudinal (kN)")
    bottom.set_ylabel("lateral (kN)")
    bottom.set_xlabel("time (s)")
    top.set_title("creep forces on the right wheel", fontsize=10)
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    files.append(save_figure(figure, out_dir / "creep_forces_right.png"))

    figure = Figure(figsize=(8.0, 3.0))
    axes = figure.add_subplot()
    for run in runs:
        if run.results is not None:
            axes.plot(run.results.time, run.results.series("forward_speed"),
                      styles.get(run.label, "-"), label=run.label)  # fmt: skip
    axes.set_xlabel("time (s)")
    axes.set_ylabel("forward speed (m/s)")
    axes.grid(True, alpha=0.3)
    axes.legend(fontsize=8)
    files.append(save_figure(figure, out_dir / "speed.png"))
    return files


def _format(value: float | None) -> str:
    return "n/a" if value is None or not np.isfinite(value) else f"{value:.4g}"


def _write_tables(comparison: Comparison, out_dir: Path) -> list[Path]:
    from raildyn.results.writers import write_atomically

    rows = comparison.table()
    csv_lines = ["quantity,unit,inertial_frame,tfr,difference_percent"]
    md = [
        f"# Comparison of the TFR and inertial-frame models: case {comparison.case}",
        "",
        "| quantity | unit | inertial frame | TFR | difference (% of inertial) |",
        "| --- | --- | --- | --- | --- |",
    ]
    for name, unit, a, b, diff in rows:
        csv_lines.append(f"{name},{unit},{_format(a)},{_format(b)},{_format(diff)}")
        md.append(f"| {name} | {unit} | {_format(a)} | {_format(b)} | {_format(diff)} |")
    md += ["", "## Notes", ""] + [f"* {n}" for n in comparison.notes]
    md += ["", "## Why the formulations differ", ""] + [f"* {d}" for d in DIFFERENCES]
    payload = {
        "case": comparison.case,
        "rows": [
            {"quantity": n, "unit": u, "inertial_frame": a, "tfr": b, "difference_percent": d}
            for n, u, a, b, d in rows
        ],
        "notes": comparison.notes,
        "differences": list(DIFFERENCES),
    }
    files = []
    for name, text in (
        ("comparison.csv", "\n".join(csv_lines) + "\n"),
        ("comparison.md", "\n".join(md) + "\n"),
        ("comparison.json", json.dumps(payload, indent=2, default=float) + "\n"),
    ):
        path = out_dir / name
        write_atomically(path, lambda tmp, text=text: Path(tmp).write_text(text))
        files.append(path)
    return files


# ------------------------------------------------------------------ driver
def compare(case: str, out_dir: str | Path, critical_speed: bool = True) -> Comparison:
    """Run ``case`` in both formulations and write plots and tables to ``out_dir``.

    Parameters
    ----------
    case
        A built-in case name (:data:`CASES`) or the path of a scenario file.
    out_dir
        Folder for ``lateral_displacement.png``, ``creep_forces_right.png``,
        ``speed.png``, ``comparison.{csv,md,json}`` and the runs' netCDF files.
    critical_speed
        Also compute the TFR model's linear critical speed.

    Returns
    -------
    Comparison
        The runs, their metrics and the files written. When the inertial-frame
        run fails the TFR side is complete, and the note says why (with the
        inertial-frame results up to the failure, if any).
    """
    config = load_case(case)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    notes: list[str] = []
    table, note = reference_table(config)
    notes.append(note)
    model = tfr_model_for(config, table)
    notes.append(f"TFR creep law: {getattr(model.creep, 'name', type(model.creep).__name__)}")
    disturbance = disturbance_of(config)
    sim = config.simulation
    inertial_results, why = run_inertial(config)
    if why:
        notes.append(why)
    scenario = config.scenario
    if scenario.type == "constant_speed":
        speed: Any = float(scenario.speed)
    elif inertial_results is not None:
        speed = (inertial_results.time, inertial_results.series("forward_speed"))
        notes.append("TFR speed V(t): the inertial-frame model's output speed")
    else:
        speed = rigid_rolling_speed(config, float(sim.t_end))
        notes.append(
            "TFR speed V(t): rigid slip-free rolling estimate of the torque sequence "
            "(no inertial-frame output to take it from), floored at 1 m/s"
        )
    tfr_results = simulate_tfr(
        model,
        speed,
        float(sim.t_end),
        disturbance=disturbance,
        output_step=float(sim.output_interval),
        rtol=float(sim.rtol),
        atol=float(sim.atol),
        scenario=f"compare {case}",
    )
    if tfr_results.partial:
        notes.append(f"TFR run stopped early: {tfr_results.failure.cause}")
    start_speed = float(tfr_results.series("forward_speed")[0])
    disturbance_time = 0.0
    equilibrium = 0.0
    if disturbance is not None:
        disturbance_time = float(config.scenario.disturbance.position) / start_speed
        equilibrium = float(disturbance(float(tfr_results.distance[-1])))
    tfr_run = ModelRun(
        "TFR", tfr_results, metrics=run_metrics(tfr_results, disturbance_time, equilibrium)
    )
    inertial_run = ModelRun("inertial-frame", inertial_results, note=why)
    if inertial_results is not None:
        inertial_run.metrics = run_metrics(inertial_results, disturbance_time, equilibrium)
    vc = None
    if critical_speed:
        vc = linear.critical_speed(model, speed_range=(2.0, 60.0), grid=60, persistent=True)
        notes.append(
            "linear critical speed: TFR eigenvalues, the speed above which the hunting mode "
            "stays unstable (up to 60 m/s)"
        )
    files = []
    files.append(tfr_results.to_netcdf(out / "tfr.nc"))
    if inertial_results is not None:
        files.append(inertial_results.to_netcdf(out / "inertial.nc"))
    comparison = Comparison(str(case), tfr_run, inertial_run, vc, files, notes)
    files += _overlay([inertial_run, tfr_run], out)
    files += _write_tables(comparison, out)
    return comparison
