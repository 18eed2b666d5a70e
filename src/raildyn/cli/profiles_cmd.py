"""``raildyn profile ...``: look at wheel and rail profiles."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from raildyn.cli import app
from raildyn.cli.output import output_folder
from raildyn.errors import RaildynError

profile_app = typer.Typer(help="Wheel and rail profiles (built-in names or files).")
app.add_typer(profile_app, name="profile")


@profile_app.command("list")
def list_profiles() -> None:
    """List the built-in profiles with their kind and provenance."""
    from raildyn.profiles import library

    for name in library.names():
        profile = library.get(name)
        typer.echo(f"{name:18s} {profile.kind.value:5s} {profile.provenance[:90]}")


@profile_app.command("show")
def show(
    name_or_file: Annotated[str, typer.Argument(help="Built-in profile name or a file.")],
    out: Annotated[Path, typer.Option("--out", help="Directory for the PNG files.")] = Path("."),
    kind: Annotated[str | None, typer.Option("--kind", help="wheel or rail (plain files).")] = None,
    inclination: Annotated[
        float, typer.Option("--inclination", help="Incline by this slope first (e.g. 0.05).")
    ] = 0.0,
    units: Annotated[
        str | None, typer.Option("--units", help="mm (default) or m: lengths of a plain file.")
    ] = None,
) -> None:
    """Plot a profile and its first three derivatives (PNG), like Figs. 4.3-4.6 of the thesis."""
    from raildyn.profiles import library
    from raildyn.profiles.plotting import plot_profile
    from raildyn.profiles.transforms import incline

    out = output_folder(out)
    try:
        options = {"kind": kind} if kind else {}
        if units:
            options["units"] = units
        profile = library.get_or_read(name_or_file, **options)
        if inclination:
            profile = incline(profile, inclination)
        written = plot_profile(profile, out)
    except RaildynError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(code=1) from None
    for path in written:
        typer.echo(str(path))
