"""Timing of the creep-force hot paths (printed and written to benchmarks/results/creep.json).

* Polach for one contact through the compiled kernel ``polach_contact_kernel`` (Kalker
  coefficients interpolated inside), called from Python as the right-hand side will, and
  inside a compiled loop (the cost without the Python call);
* the ``Polach.forces`` method (objects, checks) for comparison;
* FASTSIM on a 40 x 40 grid (``fastsim_kernel``) and through ``Fastsim.forces``;
* Hertz (``hertz_kernel``) for one contact.

Run: ``python benchmarks/bench_creep.py``. Not a test: the figures depend on the machine.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numba
import numpy as np
from _timing import per_call

from raildyn.contact.creep import Fastsim, Friction, Polach
from raildyn.contact.creep.fastsim import fastsim_kernel, kalker_flexibilities
from raildyn.contact.creep.polach import polach_contact_kernel
from raildyn.contact.creepage import Creepage
from raildyn.contact.normal import ContactEllipse, Material, hertz_kernel

LOAD, A, B = 54936.0, 5.643e-3, 4.474e-3
STEEL = Material()
G, NU = STEEL.shear_modulus, STEEL.poisson_ratio


@numba.njit(cache=True)
def _polach_loop(creepages: np.ndarray) -> float:
    total = 0.0
    for i in range(creepages.shape[0]):
        fx, fy, _ = polach_contact_kernel(
            LOAD,
            A,
            B,
            G,
            NU,
            creepages[i, 0],
            creepages[i, 1],
            creepages[i, 2],
            0.3,
            1.0,
            0.0,
            25.0,
            1.0,
            1.0,
        )
        total += fx + fy
    return total


def main() -> dict:
    rng = np.random.default_rng(1)
    creepages = rng.uniform(-0.01, 0.01, size=(100_000, 3))
    creepages[:, 2] *= 100.0  # spin in 1/m
    _polach_loop(creepages[:10])
    start = time.perf_counter()
    _polach_loop(creepages)
    polach_compiled = (time.perf_counter() - start) / creepages.shape[0]

    polach_contact_kernel(LOAD, A, B, G, NU, 1e-3, -1e-3, 0.1, 0.3, 1.0, 0.0, 25.0, 1.0, 1.0)
    polach_python = per_call(
        lambda: polach_contact_kernel(
            LOAD, A, B, G, NU, 1e-3, -1e-3, 0.1, 0.3, 1.0, 0.0, 25.0, 1.0, 1.0
        ),
        20_000,
    )
    model = Polach(friction=Friction.constant(0.3))
    ellipse = ContactEllipse(A, B)
    creepage = Creepage(1e-3, -1e-3, 0.1)
    polach_method = per_call(
        lambda: model.forces(creepage, LOAD, ellipse, STEEL, speed=25.0), 5_000
    )

    l1, l2, l3 = kalker_flexibilities(ellipse, STEEL)
    fastsim_kernel(LOAD, A, B, l1, l2, l3, 0.3, 1e-3, -1e-3, 0.1, 40, 40, True, 1 / 6)
    fastsim_40 = per_call(
        lambda: fastsim_kernel(LOAD, A, B, l1, l2, l3, 0.3, 1e-3, -1e-3, 0.1, 40, 40, True, 1 / 6),
        2_000,
    )
    fastsim_model = Fastsim("elliptic", 40, 40, Friction.constant(0.3))
    fastsim_method = per_call(lambda: fastsim_model.forces(creepage, LOAD, ellipse, STEEL), 1_000)

    hertz_kernel(LOAD, 1.2, 2.3, STEEL.contact_modulus)
    hertz = per_call(lambda: hertz_kernel(LOAD, 1.2, 2.3, STEEL.contact_modulus), 20_000)

    figures = {
        "polach_kernel_compiled_loop_us": polach_compiled * 1e6,
        "polach_kernel_from_python_us": polach_python * 1e6,
        "polach_forces_method_us": polach_method * 1e6,
        "fastsim_40x40_kernel_us": fastsim_40 * 1e6,
        "fastsim_40x40_forces_method_us": fastsim_method * 1e6,
        "hertz_kernel_from_python_us": hertz * 1e6,
        "limits_us": {"polach": 5.0, "fastsim_40x40": 1000.0},
    }
    for name, value in figures.items():
        if name != "limits_us":
            print(f"{name:36s} {value:10.3f} us")
    out = Path(__file__).resolve().parent / "results" / "creep.json"
    out.parent.mkdir(exist_ok=True)
    out.write_text(json.dumps(figures, indent=2) + "\n")
    return figures


if __name__ == "__main__":
    main()
