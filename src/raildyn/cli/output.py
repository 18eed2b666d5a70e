"""The output folder of a command, checked before any computation."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from raildyn.errors import ParameterError

#: Exit code of a command whose output folder cannot be used (a usage error).
EXIT_BAD_FOLDER = 2

#: The ``--scheduler`` option of the commands that run on Dask (sweep, validate).
SchedulerOption = Annotated[
    str,
    typer.Option(
        "--scheduler",
        help="processes (default, local), threads, synchronous, or a Dask scheduler "
        "address tcp://host:port.",
    ),
]


def output_folder(out: Path, option: str = "--out") -> Path:
    """Create ``out`` if needed and check that it is writable; else say why and exit 2.

    See :func:`raildyn.results.writers.prepare_folder`.
    """
    from raildyn.results.writers import prepare_folder

    try:
        return prepare_folder(out, option)
    except ParameterError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(code=EXIT_BAD_FOLDER) from None


def write_failed(exc: OSError) -> None:
    """Report a failure to write a file after the computation, and exit 1."""
    where = f" {exc.filename}" if exc.filename else ""
    typer.echo(f"error: could not write{where}: {exc.strerror or exc}", err=True)
    raise typer.Exit(code=1) from None
