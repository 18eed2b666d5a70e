"""``raildyn validate --out DIR``: every reference case, report.md and validation.json."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from raildyn.cli import app
from raildyn.cli.output import SchedulerOption, output_folder


@app.command("validate")
def validate(
    out: Annotated[
        Path, typer.Option("--out", help="Folder for report.md, validation.json, figures/")
    ] = Path("validation"),
    quick: Annotated[
        bool, typer.Option("--quick", help="Shorter runs; bisection and ramp on the TFR model")
    ] = False,
    case: Annotated[
        list[str] | None, typer.Option("--case", help="Run only these cases (repeatable)")
    ] = None,
    workers: Annotated[
        int, typer.Option("--workers", help="Local processes running the cases (0: one per core)")
    ] = 0,
    serial: Annotated[
        bool, typer.Option("--serial", help="Run the cases one after the other in this process")
    ] = False,
    scheduler: SchedulerOption = "processes",
) -> None:
    """Run the validation cases of the reference thesis and write the report.

    The cases run in parallel, one Dask task each (raildyn.validation.parallel).
    """
    from raildyn.validation.cases import CASES, FULL, QUICK
    from raildyn.validation.report import write_report

    unknown = [c for c in case or [] if c not in CASES]
    if unknown:
        raise typer.BadParameter(f"unknown case(s) {unknown}; choose from {list(CASES)}")
    if workers < 0:
        raise typer.BadParameter(f"--workers {workers}: must be >= 0 (0: one per core)")
    out = output_folder(out)
    payload = write_report(
        out, QUICK if quick else FULL, only=case or None, progress=typer.echo,
        workers=1 if serial else workers or None, scheduler=scheduler,
    )  # fmt: skip
    total = payload["_cases"]["total_wall_time_s"]
    typer.echo(f"wrote {out / 'report.md'} and {out / 'validation.json'} ({total:.1f} s)")
    failed = [c["name"] for c in payload["_cases"]["cases"] if c["error"]]
    if failed:
        typer.echo(f"failed cases: {', '.join(failed)}", err=True)
        raise typer.Exit(1)
