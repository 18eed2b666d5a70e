"""``raildyn demo``: the reference case end to end.

The wheelset in its bogie frame (thesis ch. 4) at a constant 15 m/s over a 5 mm
lateral kink of the track at x = 20 m: results (netCDF, CSV), plots of the
lateral motion and contact forces, and, as before, the reference profiles and
the rigid contact geometry of the pair.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from raildyn.cli import app
from raildyn.cli.compile_cmd import ensure_compiled
from raildyn.cli.output import output_folder, write_failed
from raildyn.errors import IntegrationError, RaildynError

#: Default simulated time (s). 10 s (150 m, about eleven hunting wavelengths) took
#: 10 s of wall time in all (model, run, files, plots) with the compiled right-hand
#: side, up to 30 s on a loaded machine or on the first run (compilation);
#: benchmarks/bench_simulate.py has the figures.
DEFAULT_T_END = 10.0

DEMO_SPEED = 15.0
"""Forward speed (m/s) of the demo run (the thesis's first case)."""

#: The demo's animation: few frames at a small resolution, so that it takes seconds.
DEMO_ANIMATION = {"fps": 5.0, "max_frames": 30, "dpi": 50}

DEMO_PLOTS = (
    "wheelset lateral displacement",
    "bogie frame lateral displacement",
    "wheelset yaw angle",
    "lateral creep force",
    "longitudinal creep force",
    "normal force",
)


def demo_outputs(out: Path) -> list[Path]:
    """Write the reference case's profile plots and contact geometry to ``out``."""
    from raildyn.cli.geometry_cmd import GeometryCase, geometry_outputs
    from raildyn.profiles import library
    from raildyn.profiles.plotting import plot_profile

    profiles_dir = out / "profiles"
    profiles_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name in ("reference_wheel", "reference_rail"):
        written.extend(plot_profile(library.get(name), profiles_dir))
    written.extend(geometry_outputs(GeometryCase(), out / "geometry"))
    return written


def demo_run(out: Path, t_end: float = DEFAULT_T_END, progress=None):
    """Simulate the reference case at 15 m/s with its kink; write results and plots.

    Returns ``(results, written paths)``.
    """
    from raildyn.railway.vehicles import wheelset_in_bogie
    from raildyn.results.plots import plot_overview
    from raildyn.scenarios import ConstantSpeed, reference_disturbance
    from raildyn.simulation import simulate, write_plots

    folder = out / "dynamics"
    scenario = ConstantSpeed(DEMO_SPEED, reference_disturbance())
    try:
        results = simulate(wheelset_in_bogie(), scenario, t_end, progress=progress, out=folder)
    except IntegrationError as exc:
        results = exc.results
        if results is None:
            raise
    written = [folder / "results.nc", folder / "results.csv", folder / "results.metadata.json"]
    written += write_plots(results, folder, DEMO_PLOTS, x="distance")
    if len(results) > 1:
        import matplotlib.pyplot as plt

        plt.close(plot_overview(results, folder / "overview.png"))
        written.append(folder / "overview.png")
    return results, written


@app.command("demo")
def demo(
    out: Annotated[Path, typer.Option("--out", help="Directory for the demo's files.")] = Path(
        "raildyn-demo"
    ),
    t_end: Annotated[
        float,
        typer.Option(
            "--t-end",
            help=f"Simulated time (s). The default {DEFAULT_T_END:g} s (150 m) takes 10 to 30 s "
            "of wall time (longer on the first run, which compiles the kernels).",
        ),
    ] = DEFAULT_T_END,
    progress: Annotated[
        bool, typer.Option("--progress/--no-progress", help="Show a progress bar.")
    ] = True,
    no_animation: Annotated[
        bool,
        typer.Option("--no-animation", help="Skip dynamics/animation.gif (30 frames, seconds)."),
    ] = False,
) -> None:
    """Run the reference case (thesis ch. 4) at 15 m/s over a 5 mm lateral kink at 20 m.

    Writes dynamics/results.nc and .csv, plots of the lateral motion and the contact
    forces against distance, an animation of the wheelset on its rails, the
    reference profiles and their contact geometry.
    """
    from raildyn.cli.dynamics_cmd import EXIT_INTERRUPTED, progress_bar
    from raildyn.simulation import INTERRUPTED

    out = output_folder(out)
    try:
        ensure_compiled()
        with progress_bar(progress) as callback:
            results, written = demo_run(out, t_end, progress=callback)
        if not no_animation and len(results) > 1:
            gif = out / "dynamics" / "animation.gif"
            written.append(results.animate(gif, progress=progress, **DEMO_ANIMATION))
        written += demo_outputs(out)
    except RaildynError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(code=1) from None
    except OSError as exc:
        write_failed(exc)
    for path in written:
        typer.echo(str(path))
    typer.echo(repr(results))
    if results.partial:
        typer.echo(f"stopped early: {results.failure.cause}", err=True)
        code = EXIT_INTERRUPTED if results.failure.cause == INTERRUPTED else 1
        raise typer.Exit(code=code)
