"""``raildyn demo``: the reference case end to end (provisional).

Until the dynamics land, the demo writes what the foundation can show of the
reference case: the profile plots of the reference wheel and rail and the
outputs of ``raildyn geometry`` for the reference pair and track (through the
same library function, :func:`raildyn.cli.geometry_cmd.geometry_outputs`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from raildyn.cli import app
from raildyn.errors import RaildynError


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


@app.command("demo")
def demo(
    out: Annotated[Path, typer.Option("--out", help="Directory for the demo's files.")] = Path(
        "raildyn-demo"
    ),
) -> None:
    """Run the reference case (thesis ch. 4) and write its plots and tables.

    Provisional: the profiles and the rigid contact geometry (Δr, conicity,
    flange contact) of the reference wheelset on narrow gauge.
    """
    try:
        written = demo_outputs(out)
    except RaildynError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(code=1) from None
    for path in written:
        typer.echo(str(path))
