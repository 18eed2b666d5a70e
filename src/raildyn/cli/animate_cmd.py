"""``raildyn animate RESULTS.nc --out FILE``: the wheelset on its rails, as a GIF or an MP4.

A thin wrapper over :func:`raildyn.results.animation.animate`; the results file is
one written by ``raildyn demo``, ``raildyn run`` or :func:`raildyn.simulate`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from raildyn.cli import app
from raildyn.errors import RaildynError


def read_results(path: Path):
    """The :class:`raildyn.results.Results` in the netCDF file ``path``, or a RaildynError."""
    from raildyn.errors import ParameterError
    from raildyn.results import Results

    if not path.is_file():
        raise ParameterError("RESULTS", str(path), "no such file")
    try:
        return Results.from_netcdf(path)
    except (OSError, ValueError, KeyError) as exc:
        if isinstance(exc, RaildynError):
            raise
        reason = f"is not a raildyn results file ({exc})"
        raise ParameterError("RESULTS", str(path), reason) from None


@app.command("animate")
def animate(
    results_file: Annotated[
        Path, typer.Argument(metavar="RESULTS.nc", help="Results (netCDF) of a raildyn run.")
    ],
    out: Annotated[
        Path, typer.Option("--out", help="Animation file: .gif (no extra tools) or .mp4 (ffmpeg).")
    ],
    fps: Annotated[float, typer.Option("--fps", help="Frames per second of the file.")] = 10.0,
    playback: Annotated[
        float, typer.Option("--playback", help="Simulated seconds per second of animation.")
    ] = 1.0,
    max_frames: Annotated[
        int | None, typer.Option("--max-frames", help="At most this many frames (evenly spread).")
    ] = None,
    exaggerate: Annotated[
        float,
        typer.Option(
            "--exaggerate",
            help="Factor on the lateral motion in the cross-section and plan view "
            "(the contact views stay to scale).",
        ),
    ] = 1.0,
    dpi: Annotated[int, typer.Option("--dpi", help="Resolution of the 12 x 6.4 in frames.")] = 80,
    progress: Annotated[
        bool, typer.Option("--progress/--no-progress", help="Show a progress bar.")
    ] = True,
) -> None:
    """Animate a run: cross-section of the wheelset on both rails (real profiles, contact
    points, normal and creep forces), plan view, speed and lateral displacement with a
    time cursor. Long runs are subsampled to --fps frames per second of animation."""
    try:
        results = read_results(results_file)
        written = results.animate(
            out, fps=fps, playback=playback, max_frames=max_frames, exaggeration=exaggerate,
            dpi=dpi, progress=progress,
        )  # fmt: skip
    except RaildynError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(code=1) from None
    typer.echo(str(written))
