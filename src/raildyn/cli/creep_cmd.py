"""``raildyn creep-curve``: creep-force curves of one model (SI units on this command)."""

from __future__ import annotations

from pathlib import Path

import typer

from raildyn.cli import app
from raildyn.cli.output import output_folder
from raildyn.errors import RaildynError

# The reference case's contact (formulas.md T-P2): Q = 54 936 N, a = 5.643 mm, b = 4.474 mm.
REFERENCE_NORMAL_FORCE = 54936.0
REFERENCE_SEMI_AXES = (5.643e-3, 4.474e-3)


@app.command("creep-curve")
def creep_curve(
    model: str = typer.Option(..., "--model", help="kalker_linear, polach or fastsim."),
    condition: str = typer.Option(
        None, "--condition", help="dry or wet: Polach 2005 parameters and friction law."
    ),
    friction: float = typer.Option(
        None,
        "--friction",
        help="Constant coefficient of friction (default 0.3 without --condition).",
    ),
    normal_force: float = typer.Option(REFERENCE_NORMAL_FORCE, "--normal-force", help="N."),
    semi_axes: tuple[float, float] = typer.Option(
        REFERENCE_SEMI_AXES, "--semi-axes", help="a (rolling) and b (m)."
    ),
    speed: float = typer.Option(25.0, "--speed", help="Rolling speed (m/s)."),
    shear_modulus: float = typer.Option(
        None, "--shear-modulus", help="G (Pa); default from E = 210 GPa and nu."
    ),
    poisson: float = typer.Option(0.3, "--poisson", help="Poisson's ratio."),
    max_creepage: float = typer.Option(0.02, "--max-creepage", help="Sweep half-range (-)."),
    out: Path = typer.Option(..., "--out", help="Output directory."),  # noqa: B008
) -> None:
    """Write creep_curve.csv (longitudinal, lateral and spin sweeps) and creep_curve.png."""
    from raildyn.contact.creep import creep_model
    from raildyn.contact.creep.curves import creep_curves, write_creep_curves
    from raildyn.contact.normal import ContactEllipse, Material

    out = output_folder(out)
    try:
        if friction is None and condition is None:
            friction = 0.3
        options = {"limit_to_friction": True} if model == "kalker_linear" else {}
        creep = creep_model(model, condition=condition, friction=friction, **options)
        if shear_modulus is None:
            material = Material(poisson_ratio=poisson)
        else:
            material = Material.from_shear_modulus(shear_modulus, poisson)
        ellipse = ContactEllipse(*semi_axes)
        curves = creep_curves(creep, normal_force, ellipse, material, speed, max_creepage)
        written = write_creep_curves(curves, out)
    except RaildynError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(code=1) from None
    for path in written:
        typer.echo(str(path))
