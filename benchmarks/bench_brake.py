"""Cost of the friction brake's regularisation speed omega_0 on the explicit integrator.

Heavy braking (25 kN m at 0.05 s from 25 m/s, friction 0.3, 2 s: lock at ~0.65 s, then
skidding) for several ``omega_0``: integrator steps, wall time, the held wheel's spin and
the brake's stiffness estimate ``T_max / (omega_0 I_y)`` (1/s). Without the brake the
same run stops at the lock (``TorqueSequence``), so its steps per simulated second before
the lock are printed too. Writes ``benchmarks/results/brake.json``.

Run: ``python benchmarks/bench_brake.py``
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

import raildyn as rd

T_MAX, SPIN_INERTIA = 25e3, 112.0


def run(model, scenario, t_end):
    start = time.perf_counter()
    results = rd.simulate(model, scenario, t_end)
    wall = time.perf_counter() - start
    return results, wall


def main() -> None:
    model = rd.vehicles.wheelset_in_bogie()
    model.static_state()
    rd.simulate(model, rd.scenarios.HeavyBraking(at=0.05), 0.1)  # compile and warm up
    figures = {}
    before, wall = run(
        model, rd.scenarios.TorqueSequence(25.0, [(0.05, 0.0), (0.05, -T_MAX)], friction=0.3), 2.0
    )
    figures["time_only_torque_to_lock"] = {
        "simulated_s": float(before.time[-1]),
        "steps": int(before.attrs["integrator_steps"]),
        "steps_per_simulated_s": before.attrs["integrator_steps"] / float(before.time[-1]),
        "wall_s": round(wall, 3),
    }
    for omega_0 in (0.05, 0.1, 0.2, 0.5):
        scenario = rd.scenarios.HeavyBraking(at=0.05, friction=0.3)
        scenario = rd.scenarios.FrictionBraking(
            25.0, scenario.points, friction=0.3, regularisation_speed=omega_0
        )
        results, wall = run(model, scenario, 2.0)
        spin = results.series("wheelset spin speed")
        figures[f"omega_0={omega_0}"] = {
            "brake_stiffness_per_s": T_MAX / (omega_0 * SPIN_INERTIA),
            "simulated_s": float(results.time[-1]),
            "steps": int(results.attrs["integrator_steps"]),
            "steps_per_simulated_s": results.attrs["integrator_steps"] / float(results.time[-1]),
            "wall_s": round(wall, 3),
            "held_spin_rads": float(np.mean(spin[results.time > 1.0])),
            "events": results.attrs["events"],
        }
    print(json.dumps(figures, indent=2))
    out = Path(__file__).parent / "results" / "brake.json"
    out.write_text(json.dumps(figures, indent=2) + "\n")


if __name__ == "__main__":
    main()
