"""Creep curves: the forces of one model over sweeps of each creepage, as CSV and PNG.

Three sweeps over ``-max_creepage .. +max_creepage`` (``points`` values):
longitudinal (``xi_x``, others 0), lateral (``xi_y``) and spin with
``phi = creepage / a`` (1/m), so that ``phi a``, the spin part of Polach's
corrected creepage, spans the same range as the other two sweeps.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from raildyn.contact.creepage import Creepage
from raildyn.contact.normal import ContactEllipse, Material
from raildyn.errors import ContactError

#: Names of the creepage sweeps of :func:`creep_curves`.
SWEEPS = ("longitudinal", "lateral", "spin")


@dataclass(frozen=True)
class CreepCurves:
    """Forces (N) on the wheel along the three sweeps.

    Attributes
    ----------
    creepage
        Swept creepage values (-), shared by the sweeps.
    spin
        Spin creepage of the spin sweep (1/m), ``creepage / a``.
    forces
        ``{sweep: (Fx, Fy)}`` arrays in N for each name of :data:`SWEEPS`.
    normal_force
        N (N), for normalising plots.
    friction
        Coefficient of friction at zero slip velocity (-).
    model_name
        Name of the model.
    """

    creepage: np.ndarray
    spin: np.ndarray
    forces: dict
    normal_force: float
    friction: float
    model_name: str


def creep_curves(
    model,
    normal_force: float,
    ellipse: ContactEllipse,
    material: Material,
    speed: float = 25.0,
    max_creepage: float = 0.02,
    points: int = 201,
) -> CreepCurves:
    """Evaluate ``model.forces`` along the three sweeps (module docstring).

    ``speed`` (m/s) is the reference speed for slip-velocity-dependent friction.
    """
    if not (np.isfinite(max_creepage) and max_creepage > 0.0):
        raise ContactError(f"max_creepage = {max_creepage!r}: must be > 0")
    if points < 3:
        raise ContactError(f"points = {points!r}: need at least 3")
    creepage = np.linspace(-max_creepage, max_creepage, points)
    spin = creepage / ellipse.a
    forces = {}
    for sweep in SWEEPS:
        fx = np.empty(points)
        fy = np.empty(points)
        for i, value in enumerate(creepage):
            c = {
                "longitudinal": Creepage(value, 0.0, 0.0),
                "lateral": Creepage(0.0, value, 0.0),
                "spin": Creepage(0.0, 0.0, spin[i]),
            }[sweep]
            f = model.forces(c, normal_force, ellipse, material, speed=speed)
            fx[i], fy[i] = f.longitudinal, f.lateral
        forces[sweep] = (fx, fy)
    friction = getattr(model, "friction", None)
    mu = float(friction.static) if friction is not None else float("nan")
    return CreepCurves(creepage, spin, forces, float(normal_force), mu, model.name)


def write_creep_curves(curves: CreepCurves, out_dir: Path) -> list[Path]:
    """Write ``creep_curve.csv`` and ``creep_curve.png`` into ``out_dir``; return the paths.

    CSV columns: ``creepage``, ``spin/(1/m)`` and ``<sweep>_Fx/N``, ``<sweep>_Fy/N`` for
    the longitudinal, lateral and spin sweeps.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    csv_path = out_dir / "creep_curve.csv"
    header = ["creepage", "spin/(1/m)"]
    columns = [curves.creepage, curves.spin]
    for sweep in SWEEPS:
        header += [f"{sweep}_Fx/N", f"{sweep}_Fy/N"]
        columns += list(curves.forces[sweep])
    rows = np.column_stack(columns)
    with csv_path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        for row in rows:
            writer.writerow([f"{v:.10g}" for v in row])
    return [csv_path, _plot(curves, out_dir / "creep_curve.png")]


def _plot(curves: CreepCurves, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(13, 4), constrained_layout=True)
    panels = (
        ("longitudinal", curves.creepage, 0, "longitudinal creepage xi_x (-)", "Fx (kN)"),
        ("lateral", curves.creepage, 1, "lateral creepage xi_y (-)", "Fy (kN)"),
        ("spin", curves.spin, 1, "spin creepage phi (1/m)", "Fy (kN)"),
    )
    for axis, (sweep, x, component, xlabel, ylabel) in zip(axes, panels, strict=True):
        axis.plot(x, curves.forces[sweep][component] / 1e3)
        if np.isfinite(curves.friction):
            bound = curves.friction * curves.normal_force / 1e3
            axis.axhline(bound, color="grey", lw=0.8, ls="--")
            axis.axhline(-bound, color="grey", lw=0.8, ls="--")
        axis.set_xlabel(xlabel)
        axis.set_ylabel(ylabel)
        axis.set_title(f"{sweep} sweep")
        axis.grid(True, lw=0.3)
    fig.suptitle(f"{curves.model_name}: N = {curves.normal_force / 1e3:.1f} kN (dashed: mu0 N)")
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
