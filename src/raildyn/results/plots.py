"""Figures of results (matplotlib, Agg backend: no display needed).

matplotlib is imported inside the functions, so that importing raildyn does
not pay for it.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

from raildyn.errors import ParameterError
from raildyn.results.variables import CONTACTS, DISTANCE, TIME
from raildyn.results.writers import write_atomically

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

    from raildyn.results.dataset import Results

_X_AXES = {"time": TIME, "distance": DISTANCE}


def _new_figure(width: float = 7.0, height: float = 3.5) -> Figure:
    # A bare Figure with an Agg canvas: no pyplot state, no GUI backend.
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(figure)
    return figure


def save_figure(figure: Figure, out: str | os.PathLike) -> Path:
    """Save ``figure`` to ``out`` atomically; the format follows the suffix (png, pdf, svg)."""
    suffix = Path(out).suffix.lower().lstrip(".")
    if suffix not in {"png", "pdf", "svg"}:
        raise ParameterError("out", str(out), "must end in .png, .pdf or .svg")
    return write_atomically(out, lambda tmp: figure.savefig(tmp, format=suffix, dpi=150))


def _axis_label(long_name: str, unit: str) -> str:
    return f"{long_name} ({unit})" if unit != "1" else long_name


def plot_variable(
    results: Results,
    name: str,
    x: str = "time",
    out: str | os.PathLike | None = None,
    contact: str | None = None,
) -> Figure:
    """Line plot of variable ``name`` against ``x`` (``"time"`` or ``"distance"``).

    Per-contact variables get one line per contact (or only ``contact``).
    A partial run is marked with a vertical line at the failure time.
    """
    if x not in _X_AXES:
        raise ParameterError("x", x, "must be 'time' or 'distance'")
    var = results.variable(name)
    abscissa = results.time if x == "time" else results.distance
    figure = _new_figure()
    axes = figure.add_subplot()
    if var.per_contact:
        contacts = CONTACTS if contact is None else (contact,)
        for label in contacts:
            axes.plot(abscissa, results.series(var.name, label), label=f"{label} contact")
        axes.legend()
    else:
        axes.plot(abscissa, results.series(var.name, contact))
    failure = results.failure
    if failure is not None:
        import numpy as np

        at = (
            failure.time
            if x == "time"
            else float(np.interp(failure.time, results.time, results.distance))
        )
        axes.axvline(at, color="red", linestyle="--", label="integration failed")
        axes.set_title(f"stopped at t = {failure.time:.4g} s: {failure.cause}"[:90], fontsize=9)
    axes.set_xlabel(_axis_label(_X_AXES[x].long_name, _X_AXES[x].unit))
    axes.set_ylabel(_axis_label(var.long_name, var.unit))
    axes.grid(True, alpha=0.3)
    if out is not None:
        save_figure(figure, out)
    return figure


def plot_overview(results: Results, out: str | os.PathLike | None = None) -> Figure:
    """Four panels: speed, lateral displacements, yaw angles, normal forces (against distance)."""
    figure = _new_figure(8.0, 8.0)
    panels = (
        ("forward_speed",),
        ("wheelset_lateral_displacement", "bogie_frame_lateral_displacement"),
        ("wheelset_yaw_angle", "bogie_frame_yaw_angle"),
        ("normal_force",),
    )
    grid = figure.subplots(len(panels), 1, sharex=True)
    for axes, names in zip(grid, panels, strict=True):
        for name in names:
            if name not in results:
                continue
            var = results.variable(name)
            if var.per_contact:
                for label in CONTACTS:
                    axes.plot(
                        results.distance,
                        results.series(name, label),
                        label=f"{var.long_name}, {label}",
                    )
            else:
                axes.plot(results.distance, results.series(name), label=var.long_name)
            axes.set_ylabel(var.unit)
        if axes.lines:
            axes.legend(fontsize=7)
        axes.grid(True, alpha=0.3)
    grid[-1].set_xlabel(_axis_label(DISTANCE.long_name, DISTANCE.unit))
    if out is not None:
        save_figure(figure, out)
    return figure
