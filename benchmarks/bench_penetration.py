"""Cost of the wheel/rail penetration check (issue 12) per integrator step.

Every run checks, after each accepted step, that no part of any wheel profile
passes through its rail (:class:`raildyn.railway.penetration.PenetrationCheck`,
an event evaluated twice per accepted step by the solver: at the new state and
after its projection). Figures:

* ``check_call_us``: one evaluation of the event (all wheels of the reference
  model, two), best of 5 batches;
* ``demo_*``: the demo case (15 m/s over the 5 mm kink) for ``T_END`` s with and
  without the check, wall time and steps; ``check_share_of_step`` is two
  evaluations over the mean wall time of a step;
* ``calibration_solve63_us``: a dense 63 x 63 ``numpy.linalg.solve`` timed in the
  same run, to compare figures taken on machines of different speed or load.

Run: ``python benchmarks/bench_penetration.py [T_END]`` (default 1 s). Writes
``benchmarks/results/penetration.json``.
"""

from __future__ import annotations

import sys
import time

import numpy as np
from _timing import per_call, write_results

import raildyn as rd
import raildyn.simulation as simulation
from raildyn.railway.penetration import PenetrationCheck


def calibration_solve63_us() -> float:
    rng = np.random.default_rng(0)
    a = rng.standard_normal((63, 63)) + 63.0 * np.eye(63)
    b = rng.standard_normal(63)
    return per_call(lambda: np.linalg.solve(a, b), 2000) * 1e6


def demo_run(model, t_end: float, with_check: bool) -> tuple[float, int]:
    scenario = rd.scenarios.ConstantSpeed(15.0, rd.scenarios.reference_disturbance())
    original = simulation.penetration_check
    if not with_check:
        simulation.penetration_check = lambda system: None
    try:
        start = time.perf_counter()
        results = rd.simulate(model, scenario, t_end)
        wall = time.perf_counter() - start
    finally:
        simulation.penetration_check = original
    return wall, int(results.attrs["integrator_steps"])


def main() -> None:
    t_end = float(sys.argv[1]) if len(sys.argv) > 1 else 1.0
    model = rd.vehicles.wheelset_in_bogie()
    y0 = model.initial_state(15.0)
    check = PenetrationCheck(model.system)
    check.event(0.0, y0)  # compile
    call = per_call(lambda: check.event(0.0, y0), 2000)
    demo_run(model, 0.05, True)  # warm up
    wall_off, _ = demo_run(model, t_end, False)
    wall_on, steps_on = demo_run(model, t_end, True)
    per_step = wall_on / steps_on
    figures = {
        "wheels_checked": len(check.contacts),
        "wheel_samples_per_wheel": int(check._data[0][2][2].size),
        "check_call_us": round(call * 1e6, 2),
        "check_evaluations_per_step": 2,
        "demo_t_end_s": t_end,
        "demo_wall_without_check_s": round(wall_off, 3),
        "demo_wall_with_check_s": round(wall_on, 3),
        "demo_steps": steps_on,
        "demo_wall_per_step_us": round(per_step * 1e6, 1),
        "check_share_of_step": round(2 * call / per_step, 4),
        "calibration_solve63_us": round(calibration_solve63_us(), 2),
    }
    for key, value in figures.items():
        print(f"{key:32s} {value}")
    write_results("penetration", figures)


if __name__ == "__main__":
    main()
