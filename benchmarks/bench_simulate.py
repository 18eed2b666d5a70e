"""Time ``raildyn.simulate`` on the reference case; print and save the figures.

Runs: the demo case (15 m/s over the 5 mm kink at 20 m) and heavy braking (25 kN m
from 25 m/s, mu = 0.3, until the wheel locks). For each: wall time, wall time per
simulated second, integrator steps, and the share of the wall time spent deriving
the output variables (contact states at every output time). Figures go to
``benchmarks/results/simulate.json``.

Run: ``python benchmarks/bench_simulate.py [T_END]`` (default 2 s of the demo case).
"""

from __future__ import annotations

import json
import platform
import sys
import time
from pathlib import Path

import raildyn as rd
from raildyn.railway.vehicles.outputs import derived_outputs


def timed_run(model, scenario, t_end, output_interval=0.01):
    start = time.perf_counter()
    results = rd.simulate(model, scenario, t_end, output_interval=output_interval)
    wall = time.perf_counter() - start
    simulated = float(results.time[-1])
    return results, {
        "scenario": scenario.describe(),
        "simulated_s": simulated,
        "output_interval_s": output_interval,
        "wall_s": round(wall, 3),
        "wall_per_simulated_s": round(wall / simulated, 3),
        "integrator_steps": int(results.attrs["integrator_steps"]),
        "integration_wall_s": round(float(results.attrs["wall_time_s"]), 3),
    }


def main() -> None:
    t_end = float(sys.argv[1]) if len(sys.argv) > 1 else 2.0
    build_start = time.perf_counter()
    model = rd.vehicles.wheelset_in_bogie()
    model.static_state()
    build = time.perf_counter() - build_start
    demo = rd.scenarios.ConstantSpeed(15.0, rd.scenarios.reference_disturbance())
    _, demo_figures = timed_run(model, demo, t_end)
    braking = rd.scenarios.HeavyBraking(friction=0.3)
    _, braking_figures = timed_run(model, braking, 3.0)
    # cost of the derived outputs alone: the integrator's states of a 1 s run
    from raildyn.integrate.solver import simulate as integrate

    configured = demo.configure(model)
    y0 = configured.initial_state(15.0)
    raw = integrate(configured.system, y0, 1.0, output_interval=0.01)
    start = time.perf_counter()
    derived_outputs(configured, raw.t, raw.y, raw.multipliers)
    per_output = (time.perf_counter() - start) / raw.t.size
    figures = {
        "python": platform.python_version(),
        "machine": platform.machine(),
        "model_build_and_static_equilibrium_s": round(build, 3),
        "demo_15ms_kink": demo_figures,
        "heavy_braking_mu_0.3": braking_figures,
        "derived_outputs_per_output_time_ms": round(1e3 * per_output, 3),
    }
    print(json.dumps(figures, indent=2))
    out = Path(__file__).parent / "results" / "simulate.json"
    out.parent.mkdir(exist_ok=True)
    out.write_text(json.dumps(figures, indent=2) + "\n")
    print(f"written {out}")


if __name__ == "__main__":
    main()
