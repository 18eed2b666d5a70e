"""``raildyn geometry``: rigid contact geometry, Δr and conicity of a wheelset on a track.

The command is a thin wrapper over :func:`geometry_outputs`, which the demo
reuses. Lengths on the command line and in the CSV files are in millimetres
(the column names say so); ``summary.json`` is in SI units (keys end in ``_m``)
except the conicity map, keyed by the amplitude in mm.
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from raildyn.cli import app
from raildyn.cli.output import output_folder
from raildyn.errors import ParameterError, RaildynError

MM = 1e-3


@dataclass(frozen=True)
class GeometryCase:
    """What the geometry command computes: profiles (names or files) and track data (SI).

    ``None`` means the reference case's value (:mod:`raildyn.railway.reference_case`).
    """

    wheel: str | None = None
    rail: str | None = None
    gauge: float | None = None
    inclination: float | None = None
    back_to_back: float | None = None
    nominal_radius: float | None = None
    max_shift: float = 12e-3
    step: float = 1e-5


def build_geometry(case: GeometryCase):
    """Track, wheelset and :class:`~raildyn.contact.geometry.ContactGeometry` of a case."""
    from raildyn.contact.geometry import ContactGeometry
    from raildyn.contact.layout import Track, WheelsetProfiles
    from raildyn.profiles import library
    from raildyn.railway import reference_case as ref

    wheel = library.get_or_read(case.wheel or "reference_wheel", kind="wheel")
    rail = library.get_or_read(case.rail or "reference_rail", kind="rail")
    track = Track(
        rail=rail,
        gauge=ref.REFERENCE_GAUGE if case.gauge is None else case.gauge,
        inclination=ref.REFERENCE_INCLINATION if case.inclination is None else case.inclination,
    )
    wheelset = WheelsetProfiles.from_back_to_back(
        wheel,
        back_to_back=ref.REFERENCE_BACK_TO_BACK if case.back_to_back is None else case.back_to_back,
        nominal_radius=(
            ref.REFERENCE_NOMINAL_RADIUS if case.nominal_radius is None else case.nominal_radius
        ),
    )
    return track, wheelset, ContactGeometry(track, wheelset)


def _atomic_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically (:func:`raildyn.results.writers.atomic_path`)."""
    from raildyn.results.writers import atomic_path

    with atomic_path(path) as tmp, open(tmp, "w", newline="") as stream:
        stream.write(text)


def _csv_text(header: list[str], rows: np.ndarray) -> str:
    import io

    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    for row in rows:
        writer.writerow(["" if not np.isfinite(v) else f"{v:.10g}" for v in row])
    return buffer.getvalue()


GEOMETRY_COLUMNS = (
    ("lateral_shift_mm", lambda t: t.lateral_shift / MM),
    ("rolling_radius_difference_mm", lambda t: t.rolling_radius_difference / MM),
    ("contact_angle_difference_deg", lambda t: np.degrees(t.contact_angle_difference)),
    ("roll_mrad", lambda t: t.roll * 1e3),
    ("vertical_position_mm", lambda t: t.vertical_position / MM),
    ("rolling_radius_right_mm", lambda t: t.rolling_radius[:, 0] / MM),
    ("rolling_radius_left_mm", lambda t: t.rolling_radius[:, 1] / MM),
    ("contact_angle_right_deg", lambda t: np.degrees(t.contact_angle[:, 0])),
    ("contact_angle_left_deg", lambda t: np.degrees(t.contact_angle[:, 1])),
    ("wheel_contact_right_mm", lambda t: t.wheel_lateral[:, 0] / MM),
    ("wheel_contact_left_mm", lambda t: t.wheel_lateral[:, 1] / MM),
    ("rail_contact_right_mm", lambda t: t.rail_lateral[:, 0] / MM),
    ("rail_contact_left_mm", lambda t: t.rail_lateral[:, 1] / MM),
    ("contact_y_right_mm", lambda t: t.contact_y[:, 0] / MM),
    ("contact_y_left_mm", lambda t: t.contact_y[:, 1] / MM),
    ("second_point_gap_right_mm", lambda t: t.second_gap[:, 0] / MM),
    ("second_point_gap_left_mm", lambda t: t.second_gap[:, 1] / MM),
)


def _plots(result, out: Path) -> list[Path]:
    """Δr (like Fig. 4.8) and the contact positions on wheel and rail (like Fig. 4.7)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    table = result.table
    y = table.lateral_shift / MM
    written = []
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    ax.plot(y, table.rolling_radius_difference / MM, lw=1.2)
    for jump in result.contact_jumps:
        ax.axvline(jump / MM, color="0.7", lw=0.8, ls="--")
    ax.set_xlabel("wheelset lateral shift y (mm)")
    ax.set_ylabel("rolling radius difference Δr = r_left - r_right (mm)")
    ax.set_title("Rolling radius difference")
    ax.grid(True, lw=0.3)
    path = out / "rolling_radius_difference.png"
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    written.append(path)

    fig, (ax_w, ax_r) = plt.subplots(1, 2, figsize=(9.6, 4.2), sharey=True)
    for k, label in ((0, "right"), (1, "left")):
        ax_w.plot(table.wheel_lateral[:, k] / MM, y, ".", ms=1.5, label=label)
        ax_r.plot(table.rail_lateral[:, k] / MM, y, ".", ms=1.5, label=label)
    ax_w.set_xlabel("contact on the wheel u_w (mm from tape circle, + field side)")
    ax_r.set_xlabel("contact on the rail u_r (mm from head centre, + field side)")
    ax_w.set_ylabel("wheelset lateral shift y (mm)")
    for ax in (ax_w, ax_r):
        ax.grid(True, lw=0.3)
        ax.legend(markerscale=6)
    fig.suptitle("Contact positions")
    path = out / "contact_positions.png"
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    written.append(path)
    return written


def geometry_outputs(case: GeometryCase, out: Path) -> list[Path]:
    """Compute the contact characteristics of ``case`` and write them to ``out``.

    Writes ``geometry.csv`` (one row per shift), ``conicity.csv`` (amplitude
    against tan γe, Annex B and regression), ``summary.json`` and the PNG plots
    of Δr and of the contact positions. Returns the paths written.
    """
    from raildyn.contact.characteristics import characterise

    track, wheelset, geometry = build_geometry(case)
    result = characterise(geometry, max_shift=case.max_shift, step=case.step)
    out.mkdir(parents=True, exist_ok=True)
    table = result.table
    written = []

    columns = np.column_stack([get(table) for _, get in GEOMETRY_COLUMNS])
    path = out / "geometry.csv"
    _atomic_text(path, _csv_text([name for name, _ in GEOMETRY_COLUMNS], columns))
    written.append(path)

    rows = np.column_stack([result.amplitudes / MM, result.conicity, result.conicity_regression])
    path = out / "conicity.csv"
    header = ["amplitude_mm", "tan_gamma_e_en15302_annex_b", "tan_gamma_e_regression"]
    _atomic_text(path, _csv_text(header, rows))
    written.append(path)

    def conicity_map(values) -> dict[str, float]:
        return {f"{a / MM:g}": float(v) for a, v in zip(result.amplitudes, values, strict=True)}

    summary = {
        "wheel": wheelset.wheel.name,
        "rail": track.rail.name,
        "gauge_m": track.gauge,
        "inclination": track.inclination,
        "back_to_back_m": 2.0 * wheelset.tape_circle_offset
        - 2.0 * float(wheelset.wheel.metadata.get("flange_back_to_tape_circle", 0.070)),
        "tape_circle_offset_m": wheelset.tape_circle_offset,
        "nominal_radius_m": wheelset.nominal_radius,
        "contact_distance_m": result.contact_distance,
        "flange_contact_shift_m": result.flange_contact_shift,
        "contact_jumps_m": result.contact_jumps,
        "conicity": conicity_map(result.conicity),
        "conicity_regression": conicity_map(result.conicity_regression),
        "klingel_wavelength_m": (
            result.klingel_wavelength(3e-3) if 3e-3 in np.round(result.amplitudes, 12) else None
        ),
        "rolling_radius_difference_m": {
            f"{s:g}": float(np.interp(s * MM, table.lateral_shift, table.rolling_radius_difference))
            for s in (1, 2, 3, 4, 5)
            if s * MM <= case.max_shift
        },
        "shift_range_m": [float(table.lateral_shift[0]), float(table.lateral_shift[-1])],
        "notes": "Rigid contact geometry (raildyn.contact.geometry). Flange contact: left "
        "contact angle >= 45 deg. Conicity by EN 15302 Annex B, keys are amplitudes in mm.",
    }
    path = out / "summary.json"
    _atomic_text(path, json.dumps(summary, indent=2) + "\n")
    written.append(path)
    written.extend(_plots(result, out))
    return written


def _slope(text: str) -> float:
    """A rail inclination as '1:20', '1/20' or a decimal slope '0.05'."""
    cleaned = text.strip()
    for separator in (":", "/"):
        if separator in cleaned:
            top, bottom = cleaned.split(separator, 1)
            try:
                return float(top) / float(bottom)
            except (ValueError, ZeroDivisionError):
                raise ParameterError(
                    "--inclination", text, "expected 1:N, 1/N or a slope"
                ) from None
    try:
        return float(cleaned)
    except ValueError:
        raise ParameterError("--inclination", text, "expected 1:N, 1/N or a slope") from None


def _mm(value: float | None) -> float | None:
    return None if value is None else value * MM


@app.command("geometry")
def geometry(
    out: Annotated[Path, typer.Option("--out", help="Directory for the output files.")],
    wheel: Annotated[
        str | None,
        typer.Option(
            "--wheel", help="Wheel: built-in name or profile file (default: reference_wheel)."
        ),
    ] = None,
    rail: Annotated[
        str | None,
        typer.Option(
            "--rail", help="Rail: built-in name or profile file (default: reference_rail)."
        ),
    ] = None,
    gauge: Annotated[
        float | None, typer.Option("--gauge", help="Track gauge in mm (default: 1067).")
    ] = None,
    inclination: Annotated[
        str | None,
        typer.Option(
            "--inclination",
            help="Rail inclination as 1:20, 1/20 or 0.05; 0 if the rail profile is already "
            "inclined (default: 1:20).",
        ),
    ] = None,
    back_to_back: Annotated[
        float | None,
        typer.Option("--back-to-back", help="Wheel back-to-back distance in mm (default: 989.8)."),
    ] = None,
    nominal_radius: Annotated[
        float | None,
        typer.Option("--nominal-radius", help="Nominal rolling radius in mm (default: 425)."),
    ] = None,
    max_shift: Annotated[
        float, typer.Option("--max-shift", help="Largest lateral shift in mm.")
    ] = 12.0,
    step: Annotated[float, typer.Option("--step", help="Step of the lateral shifts in mm.")] = 0.01,
) -> None:
    """Rigid contact geometry: Δr(y), contact positions, conicity (EN 15302), flange contact.

    All lengths on the command line are in millimetres. With no profile options
    it runs the reference case (narrow gauge 1067 mm, 1:20 conical wheel on a
    60E1-like head inclined 1:20). Writes geometry.csv, conicity.csv,
    summary.json and PNG plots to --out.
    """
    out = output_folder(out)
    try:
        case = GeometryCase(
            wheel=wheel,
            rail=rail,
            gauge=_mm(gauge),
            inclination=None if inclination is None else _slope(inclination),
            back_to_back=_mm(back_to_back),
            nominal_radius=_mm(nominal_radius),
            max_shift=max_shift * MM,
            step=step * MM,
        )
        written = geometry_outputs(case, out)
    except RaildynError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(code=1) from None
    for path in written:
        typer.echo(str(path))
