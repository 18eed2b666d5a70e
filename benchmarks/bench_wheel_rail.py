"""Timing of the wheel/rail contact constraint (printed and written to
benchmarks/results/wheel_rail.json).

* both contacts' ``C, C_q, C_s, Q_d`` through one Python call of
  :func:`contact_pair_kernel` into preallocated arrays;
* the same inside a compiled loop (the kernel's own cost, without the Python call);
* two :class:`WheelRailConstraint` objects through the multibody ``blocks`` interface
  (argument checks, fresh arrays), the path of the generic system assembly.

Profiles: the reference case's stand-ins, a rolling wheelset at 30 m/s with a lateral bump.
Run: ``python benchmarks/bench_wheel_rail.py``. Not a test: the figures depend on the machine.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numba
import numpy as np
from _timing import per_call

from raildyn.multibody.bodies import RigidBody
from raildyn.multibody.kernels import g_mat
from raildyn.railway.irregularities import LateralBump
from raildyn.railway.reference_case import reference_track, reference_wheelset_profiles
from raildyn.railway.wheel_rail import (
    WheelRailConstraint,
    contact_pair_kernel,
    static_contact,
    wheelset_contacts,
)


@numba.njit(cache=True)
def _pair_loop(repeats, args, outputs) -> float:
    total = 0.0
    for _ in range(repeats):
        contact_pair_kernel(*args, *outputs)
        total += outputs[0][0]
    return total


def main() -> dict:
    track, wheelset = reference_track(), reference_wheelset_profiles()
    bump = LateralBump(0.003, 0.0, 10.0)
    contacts = wheelset_contacts(wheelset, track, {1: bump, 2: bump})
    # Centred on the displaced rails.
    q_w, s = static_contact(contacts, float(bump(3.0)), longitudinal_position=3.0)
    speed = 30.0
    q_w_dot = np.concatenate(
        ([speed, 0.01, 0.0], 0.5 * g_mat(q_w[3:7]).T @ [0.0, speed / 0.425, 0.001])
    )
    rails = np.array([c.rail.body_coordinates() for c in contacts])
    rails_dot = np.zeros((2, 7))
    s_dot = np.array([0.0, 0.001, speed, 0.001, 0.0, 0.001, speed, 0.001])

    right, left = contacts
    numbers = np.array(
        [
            right.wheel.nominal_radius,
            left.wheel.nominal_radius,
            right.wheel.tape_circle_offset,
            left.wheel.tape_circle_offset,
        ]
    )
    args = (
        q_w, rails[0], rails[1], s, q_w_dot, rails_dot[0], rails_dot[1], s_dot,
        right._wheel_breaks, right._wheel_coefficients,
        left._wheel_breaks, left._wheel_coefficients, numbers,
        right._rail_breaks, right._rail_coefficients,
        left._rail_breaks, left._rail_coefficients,
        right._irregularity, left._irregularity,
    )  # fmt: skip
    outputs = (np.empty(10), np.empty((10, 7)), np.empty((10, 7)), np.empty((10, 4)), np.empty(10))
    contact_pair_kernel(*args, *outputs)
    pair_us = 1e6 * per_call(lambda: contact_pair_kernel(*args, *outputs), 20000)

    _pair_loop(1, args, outputs)
    loops = 200000
    start = time.perf_counter()
    _pair_loop(loops, args, outputs)
    kernel_us = 1e6 * (time.perf_counter() - start) / loops

    body = RigidBody("wheelset", 1200.0, [720.0, 112.0, 720.0])
    rail_bodies = [RigidBody(f"rail{k}", 100.0, [1.0, 10.0, 10.0]) for k in range(2)]
    constraints = [
        WheelRailConstraint(c, body, r) for c, r in zip(contacts, rail_bodies, strict=True)
    ]
    local = [
        (np.concatenate((q_w, rails[k])), s[4 * k : 4 * k + 4],
         np.concatenate((q_w_dot, rails_dot[k])), s_dot[4 * k : 4 * k + 4])
        for k in range(2)
    ]  # fmt: skip

    def both_blocks():
        for constraint, (q, ss, qd, sd) in zip(constraints, local, strict=True):
            constraint.blocks(q, ss, qd, sd, 0.0)

    blocks_us = 1e6 * per_call(both_blocks, 5000)

    results = {
        "profiles": "reference case (1:20 tread on 1:20 rail), lateral bump, 30 m/s",
        "pair_evaluate_us": round(pair_us, 2),
        "pair_kernel_in_compiled_loop_us": round(kernel_us, 3),
        "two_constraint_blocks_us": round(blocks_us, 2),
    }
    for key, value in results.items():
        print(f"{key:36s} {value}")
    out = Path(__file__).parent / "results" / "wheel_rail.json"
    out.parent.mkdir(exist_ok=True)
    out.write_text(json.dumps(results, indent=2) + "\n")
    return results


if __name__ == "__main__":
    main()
