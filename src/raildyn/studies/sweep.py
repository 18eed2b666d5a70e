"""Parameter sweeps on Dask: many independent runs, on this machine or on a cluster.

A sweep over speeds (or any model parameter) is a set of independent simulations,
the natural unit of parallel work. Each run is a Dask task that builds its own
model from plain arguments (models hold compiled kernels and are not sent between
processes) and returns a small dictionary of measured numbers.

Where the tasks run (``scheduler``):

* ``None`` (default) or ``"processes"``: local worker processes, one per core;
* ``"threads"`` or ``"synchronous"``: in this process (for tests and debugging);
* an address such as ``"tcp://10.0.0.5:8786"``, or a ``distributed.Client``: the
  Dask cluster behind it (its workers need raildyn installed).
"""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from raildyn import limits
from raildyn.errors import ParameterError, RaildynError
from raildyn.scenarios.definitions import ConstantSpeed, LateralKink
from raildyn.simulation import simulate

LOCAL_SCHEDULERS = ("processes", "threads", "synchronous")


@dataclass(frozen=True)
class SweepPoint:
    """What one constant-speed run of a sweep measured (SI units).

    Attributes
    ----------
    speed
        Forward speed (m/s).
    verdict
        ``"stable"``, ``"unstable"``, ``"limit cycle"``, ``"undetermined"`` or
        ``"failed"`` (see :func:`raildyn.results.metrics.stability_verdict`).
    frequency, wavelength, growth_rate, damping_ratio
        Hunting frequency (Hz), wavelength (m), envelope growth rate (1/s) and
        damping ratio (-) of the wheelset's lateral displacement after the
        disturbance; ``None`` where the run did not show enough oscillation.
    peak_lateral_displacement
        Largest wheelset lateral excursion from the disturbed alignment (m).
    simulated_time, wall_time
        Simulated (s) and wall-clock (s) time of the run.
    note
        Evidence of the verdict, or why the run failed.
    """

    speed: float
    verdict: str
    frequency: float | None
    wavelength: float | None
    growth_rate: float | None
    damping_ratio: float | None
    peak_lateral_displacement: float | None
    simulated_time: float
    wall_time: float
    note: str


def constant_speed_point(
    speed: float,
    t_end: float,
    disturbance: LateralKink,
    model_options: dict[str, Any] | None = None,
    output_interval: float = 0.01,
) -> dict[str, Any]:
    """One run of a sweep: the model at ``speed`` over ``disturbance``, measured.

    Builds the model in the worker from ``model_options`` (keywords of
    :func:`raildyn.railway.vehicles.wheelset_in_bogie`).
    """
    from raildyn.railway.vehicles import wheelset_in_bogie
    from raildyn.results.metrics import oscillation_metrics

    start = time.perf_counter()
    model = wheelset_in_bogie(**(model_options or {}))
    scenario = ConstantSpeed(speed=speed, disturbance=disturbance)
    try:
        results = simulate(model, scenario, t_end, output_interval=output_interval)
    except RaildynError as exc:
        results = getattr(exc, "results", None)
        if results is None:
            return asdict(_failed(speed, time.perf_counter() - start, str(exc)))
    passed = results.distance >= disturbance.at + disturbance.length
    t = results.time[passed]
    y = results.series("wheelset_lateral_displacement")[passed]
    if t.size < 3:
        return asdict(_failed(speed, time.perf_counter() - start, "run ended before the kink"))
    found = oscillation_metrics(
        t, y, results.distance[passed], equilibrium=float(disturbance.amplitude)
    )
    note = found.verdict.evidence
    if results.partial:
        note = f"stopped at {results.failure.time:.3g} s ({results.failure.cause}); {note}"
    point = SweepPoint(
        speed=float(speed),
        verdict=found.verdict.verdict,
        frequency=found.frequency,
        wavelength=found.wavelength,
        growth_rate=found.growth_rate,
        damping_ratio=found.damping_ratio,
        peak_lateral_displacement=float(np.max(np.abs(y - disturbance.amplitude))),
        simulated_time=float(results.time[-1]),
        wall_time=time.perf_counter() - start,
        note=note,
    )
    return asdict(point)


def _failed(speed: float, wall: float, why: str) -> SweepPoint:
    return SweepPoint(float(speed), "failed", None, None, None, None, None, 0.0, wall, why)


def speed_sweep(
    speeds: Sequence[float],
    t_end: float = 8.0,
    disturbance: LateralKink | None = None,
    model_options: dict[str, Any] | None = None,
    scheduler: Any = None,
    workers: int | None = None,
) -> list[SweepPoint]:
    """Constant-speed runs at each of ``speeds`` (m/s), in parallel on Dask.

    Parameters
    ----------
    speeds
        Forward speeds (m/s), each > 0.
    t_end
        Simulated time of each run (s).
    disturbance
        Lateral kink of the alignment; default 5 mm over 2 m at x = 20 m.
    model_options
        Keywords of :func:`raildyn.railway.vehicles.wheelset_in_bogie` (e.g.
        ``{"friction": 0.2}``), the same for every run.
    scheduler
        See the module docstring: ``None``/``"processes"``, ``"threads"``,
        ``"synchronous"``, a scheduler address or a ``distributed.Client``.
    workers
        Local worker processes (default: the machine's cores).

    Returns
    -------
    list of :class:`SweepPoint`, in the order of ``speeds``.
    """
    import dask

    speeds = [_speed(k, v) for k, v in enumerate(speeds)]
    if model_options and "friction" in model_options:  # before any task starts
        limits.FRICTION.check("friction", model_options["friction"])
    if not speeds:
        raise ParameterError("speeds", speeds, "must name at least one speed")
    disturbance = disturbance or LateralKink(0.005, at=20.0)
    tasks = [
        dask.delayed(constant_speed_point)(v, t_end, disturbance, model_options) for v in speeds
    ]
    if scheduler is None or scheduler in LOCAL_SCHEDULERS:
        local = scheduler or "processes"
        options = {"num_workers": workers or os.cpu_count() or 1} if local == "processes" else {}
        found = dask.compute(*tasks, scheduler=local, **options)
    else:
        found = _on_cluster(tasks, scheduler)
    return [SweepPoint(**point) for point in found]


def _on_cluster(tasks, scheduler) -> list[dict]:
    """Compute the tasks on a ``distributed`` cluster (an address or a Client)."""
    from dask.distributed import Client

    if isinstance(scheduler, Client):
        return scheduler.gather(scheduler.compute(tasks))
    if not isinstance(scheduler, str) or "://" not in scheduler:
        raise ParameterError(
            "scheduler",
            scheduler,
            f"must be one of {LOCAL_SCHEDULERS}, a scheduler address (tcp://host:port) "
            "or a distributed.Client",
        )
    with Client(scheduler) as client:
        return client.gather(client.compute(tasks))


def _speed(index: int, value) -> float:
    return limits.SPEED.check(f"speeds[{index}]", value)


SWEEP_COLUMNS = (
    ("speed", "speed_m_s"),
    ("verdict", "verdict"),
    ("frequency", "frequency_Hz"),
    ("wavelength", "wavelength_m"),
    ("growth_rate", "growth_rate_1_s"),
    ("damping_ratio", "damping_ratio_nondim"),
    ("peak_lateral_displacement", "peak_lateral_displacement_m"),
    ("simulated_time", "simulated_time_s"),
    ("wall_time", "wall_time_s"),
    ("note", "note"),
)
"""Fields of :class:`SweepPoint` and their CSV column names (units in the names)."""


def write_sweep(points: Sequence[SweepPoint], folder) -> list:
    """Write ``sweep.csv``, ``sweep.json`` and ``sweep.png`` (growth rate vs speed) atomically."""
    import csv
    import json
    from pathlib import Path

    from raildyn.results.plots import _new_figure, save_figure
    from raildyn.results.writers import write_atomically

    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)

    def table(path):
        with open(path, "w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow([column for _, column in SWEEP_COLUMNS])
            for p in points:
                writer.writerow(
                    ["" if getattr(p, f) is None else getattr(p, f) for f, _ in SWEEP_COLUMNS]
                )

    written = [
        write_atomically(out / "sweep.csv", table),
        write_atomically(
            out / "sweep.json",
            lambda path: path.write_text(json.dumps([asdict(p) for p in points], indent=2) + "\n"),
        ),
    ]
    figure = _new_figure()
    axes = figure.add_subplot()
    measured = [p for p in points if p.growth_rate is not None]
    axes.plot([p.speed for p in measured], [p.growth_rate for p in measured], "o-")
    axes.axhline(0.0, color="0.5", linewidth=0.8)
    axes.set_xlabel("speed (m/s)")
    axes.set_ylabel("growth rate of the hunting (1/s)")
    axes.grid(alpha=0.3)
    written.append(save_figure(figure, out / "sweep.png"))
    return written
