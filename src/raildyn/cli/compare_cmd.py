"""``raildyn compare``: one scenario in the TFR and the inertial-frame model, side by side."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from raildyn.cli import app
from raildyn.cli.output import output_folder
from raildyn.errors import RaildynError


@app.command("compare")
def compare_command(
    case: Annotated[
        str,
        typer.Argument(help="Built-in case (v15, v25, v30, braking, traction) or a scenario file."),
    ],
    out: Annotated[Path, typer.Option("--out", help="Output folder.")] = Path("compare"),
    no_critical_speed: Annotated[
        bool, typer.Option("--no-critical-speed", help="Skip the TFR linear critical speed.")
    ] = False,
) -> None:
    """Run CASE in both models; write overlaid plots and a table of wavelength, frequency,
    damping, creep-force amplitudes and critical speed (as the thesis's Figs. 4.9-4.27)."""
    from raildyn.studies.compare import compare

    out = output_folder(out)
    try:
        result = compare(case, out, critical_speed=not no_critical_speed)
    except RaildynError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(code=2) from None
    for name, unit, a, b, diff in result.table():
        cells = ["n/a" if v is None else f"{v:.4g}" for v in (a, b, diff)]
        typer.echo(f"{name:45s} {unit:4s} inertial {cells[0]:>10s}  TFR {cells[1]:>10s}  "
                   f"diff {cells[2]:>7s} %")  # fmt: skip
    for note in result.notes:
        typer.echo(f"note: {note}")
    typer.echo(f"wrote {len(result.files)} files to {out}")
