"""The ``raildyn`` command line: thin wrappers over the library.

Each topic registers its commands in a module of its own (``profiles_cmd``,
``geometry_cmd``, ...); this module only builds the Typer application.
"""

from __future__ import annotations

import importlib

import typer

app = typer.Typer(
    name="raildyn",
    help="Railway vehicle dynamics in an inertial frame. Lengths on the command line in mm "
    "where said; SI everywhere else.",
    no_args_is_help=True,
    add_completion=False,
)


def _version(value: bool) -> None:
    if value:
        from raildyn import __version__

        typer.echo(f"raildyn {__version__}")
        raise typer.Exit()


@app.callback()
def _options(
    version: bool = typer.Option(
        False, "--version", help="Print the version and exit.", callback=_version, is_eager=True
    ),
) -> None:
    """Railway vehicle dynamics in an inertial frame. Lengths on the command line in mm where
    said; SI everywhere else."""


# Modules that add commands to ``app``; a module missing while a topic is under
# construction is skipped so that the others keep working.
COMMAND_MODULES = (
    "raildyn.cli.profiles_cmd",
    "raildyn.cli.geometry_cmd",
    "raildyn.cli.creep_cmd",
    "raildyn.cli.dynamics_cmd",
    "raildyn.cli.demo_cmd",
    "raildyn.cli.sweep_cmd",
    "raildyn.cli.compare_cmd",
    "raildyn.cli.validate_cmd",
    "raildyn.cli.animate_cmd",
    "raildyn.cli.compile_cmd",
)

for _name in COMMAND_MODULES:
    try:
        importlib.import_module(_name)
    except ModuleNotFoundError as exc:  # pragma: no cover - only while building
        if exc.name != _name:
            raise


def main() -> None:
    """Entry point of the ``raildyn`` console script."""
    app()
