"""``raildyn sweep``: constant-speed runs over a range of speeds, in parallel on Dask."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from raildyn.cli import app
from raildyn.cli.output import SchedulerOption, output_folder
from raildyn.errors import RaildynError


@app.command("sweep")
def sweep(
    speeds: Annotated[list[float], typer.Argument(help="Speeds (m/s), e.g. 15 20 25.")],
    out: Annotated[Path, typer.Option("--out", help="Output folder.")] = Path("raildyn-sweep"),
    t_end: Annotated[float, typer.Option("--t-end", help="Simulated time per run (s).")] = 8.0,
    kink: Annotated[
        float, typer.Option("--kink", help="Lateral kink amplitude (mm) at x = 20 m.")
    ] = 5.0,
    friction: Annotated[float, typer.Option("--friction", help="Friction coefficient.")] = 0.3,
    scheduler: SchedulerOption = "processes",
    workers: Annotated[int, typer.Option("--workers", help="Local processes.")] = 0,
) -> None:
    """Hunting stability against speed of the reference case (one Dask task per speed)."""
    from raildyn.scenarios.definitions import LateralKink
    from raildyn.studies.sweep import speed_sweep

    out = output_folder(out)
    try:
        points = speed_sweep(
            speeds,
            t_end=t_end,
            disturbance=LateralKink(kink * 1e-3, at=20.0),
            model_options={"friction": friction},
            scheduler=scheduler,
            workers=workers or None,
        )
        written = _write_or_keep(points, out)
    except RaildynError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from None
    for p in points:
        rate = "n/a" if p.growth_rate is None else f"{p.growth_rate:+.4f} 1/s"
        typer.echo(f"{p.speed:6.2f} m/s  {p.verdict:12s} growth {rate}")
    typer.echo(f"wrote {len(written)} files to {out}")


def _write_or_keep(points, out: Path) -> list[Path]:
    """``write_sweep`` into ``out``; if that fails, into a temporary folder, and say where."""
    import tempfile

    from raildyn.studies.sweep import write_sweep

    try:
        return write_sweep(points, out)
    except OSError as exc:
        kept = Path(tempfile.mkdtemp(prefix="raildyn-sweep-"))
        written = write_sweep(points, kept)
        typer.echo(f"error: could not write to {out} ({exc}); results kept in {kept}", err=True)
        return written
