"""Explicit against implicit integrators on the reference case: is ``method="auto"`` worth it?

Runs through ``raildyn.simulate`` (compiled right-hand side):

* ``braking_to_rest``: 2000 N m of brake torque from 0.25 m/s until the wheelset
  stops (the slow end of any braking to a stop; the creep stiffness grows like 1/V).
  Accuracy: the stop time against rigid rolling,
  ``t = V0 / a`` with ``a = T / (r (m + I_yy / r^2))`` (m = 11 200 kg, I_yy = 112 kg m^2,
  r = the rolling radius at the start), and the forward speed against the tightest run.
* ``hunting_15``: 15 m/s over the reference kink, 3 s. Accuracy: the wheelset's lateral
  displacement against DOP853 at rtol 1e-10, atol 1e-12.

For each method and tolerance: wall and CPU time, accepted steps, right-hand sides,
rejected trial steps, and the error. Figures go to ``benchmarks/results/integrators.json``.

Run: ``python benchmarks/bench_integrators.py [--quick]`` (quick: the hunting run 0.5 s).
"""

from __future__ import annotations

import sys
import time

import numpy as np

import raildyn as rd
import raildyn.integrate.solver as solver_module
from raildyn.simulation import events_of

sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parent))
from _timing import write_results

TOTAL_MASS = 11200.0  # kg, wheelset + bogie frame (thesis Table 4.2)
SPIN_INERTIA = 112.0  # kg m^2, wheelset about its axle (Table 4.2)
BRAKE_TORQUE = 2000.0  # N m
BRAKE_SPEED = 0.25  # m/s


class _Counts:
    """Adds up the statistics of the integrator calls of one ``raildyn.simulate`` run."""

    def __init__(self):
        self.steps = self.rhs = self.rejected = 0
        self.switches = []
        self._original = solver_module.simulate

    def __enter__(self):
        def counted(*args, **kwargs):
            result = self._original(*args, **kwargs)
            self.steps += result.steps
            self.rhs += result.rhs_evaluations
            self.rejected += result.rejected_steps
            self.switches.extend((float(t), name) for t, name in result.method_switches)
            return result

        solver_module.simulate = counted
        return self

    def __exit__(self, *exc):
        solver_module.simulate = self._original


def run(model, scenario, t_end, method, rtol, atol):
    with _Counts() as counts:
        wall, cpu = time.perf_counter(), time.process_time()
        results = rd.simulate(model, scenario, t_end, method=method, rtol=rtol, atol=atol)
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    figures = {
        "method": method, "rtol": rtol, "atol": atol, "simulated_s": float(results.time[-1]),
        "wall_s": round(wall, 3), "cpu_s": round(cpu, 3), "steps": counts.steps,
        "rhs": counts.rhs, "rejected_trial_steps": counts.rejected,
        "method_switches": counts.switches,
    }  # fmt: skip
    return results, figures


def braking_to_rest(model, cases):
    scenario = rd.scenarios.TorqueSequence(BRAKE_SPEED, [(0.0, -BRAKE_TORQUE)])
    rows, runs = [], {}
    for method, rtol, atol in cases:
        results, figures = run(model, scenario, 1.0, method, rtol, atol)
        radius = float(results.series("rolling radius", "right")[0])
        deceleration = BRAKE_TORQUE / (radius * (TOTAL_MASS + SPIN_INERTIA / radius**2))
        stops = [t for name, t in events_of(results) if name == "wheelset stopped"]
        expected = BRAKE_SPEED / deceleration
        figures["stop_time_s"] = stops[0] if stops else None
        figures["rigid_rolling_stop_time_s"] = expected
        figures["stop_time_relative_error"] = abs(stops[0] / expected - 1) if stops else None
        runs[(method, rtol)] = results
        rows.append(figures)
        print_row("braking to rest", figures, "stop_time_relative_error")
    return rows, runs


def hunting(model, cases, t_end):
    scenario = rd.scenarios.ConstantSpeed(15.0, rd.scenarios.reference_disturbance())
    reference, ref_figures = run(model, scenario, t_end, "DOP853", 1e-10, 1e-12)
    lateral_ref = reference.series("wheelset lateral displacement")
    peak = float(np.max(np.abs(lateral_ref)))
    print_row("hunting 15 m/s (reference)", ref_figures, None)
    rows = [dict(ref_figures, role="reference")]
    for method, rtol, atol in cases:
        results, figures = run(model, scenario, t_end, method, rtol, atol)
        lateral = results.series("wheelset lateral displacement")
        error = float(np.max(np.abs(lateral - lateral_ref)))
        figures.update(max_lateral_error_m=error, of_peak=error / peak)
        rows.append(figures)
        print_row("hunting 15 m/s", figures, "max_lateral_error_m")
    return rows


def print_row(case, f, error_key):
    error = "" if error_key is None else f"  error {f[error_key]:.2e}"
    print(
        f"{case:28s} {f['method']:6s} rtol {f['rtol']:.0e}: {f['simulated_s']:.3f} s simulated "
        f"in {f['wall_s']:7.2f} s wall ({f['cpu_s']:.2f} CPU), {f['steps']:6d} steps, "
        f"{f['rhs']:7d} RHS, {f['rejected_trial_steps']} rejected, "
        f"{len(f['method_switches'])} switches{error}",
        flush=True,
    )


def main() -> None:
    quick = "--quick" in sys.argv
    model = rd.vehicles.wheelset_in_bogie()
    braking_cases = [
        ("DOP853", 1e-6, 1e-9), ("auto", 1e-6, 1e-9), ("BDF", 1e-6, 1e-9), ("Radau", 1e-6, 1e-9),
    ]  # fmt: skip
    if not quick:  # equal accuracy: the implicit runs at tighter tolerances
        braking_cases += [("BDF", 1e-7, 1e-10), ("BDF", 1e-8, 1e-11)]
    braking_rows, runs = braking_to_rest(model, braking_cases)
    # forward speed of each braking run against the tightest BDF run (same output grid)
    tight = runs.get(("BDF", 1e-8)) or runs[("BDF", 1e-6)]  # reference
    speed_ref = tight.series("forward speed")
    for row in braking_rows:
        speed = runs[(row["method"], row["rtol"])].series("forward speed")
        n = min(speed.size, speed_ref.size)
        row["max_speed_difference_m_s"] = float(np.max(np.abs(speed[:n] - speed_ref[:n])))
    hunting_cases = [
        ("DOP853", 1e-6, 1e-9), ("auto", 1e-6, 1e-9), ("BDF", 1e-6, 1e-9), ("Radau", 1e-6, 1e-9),
    ]  # fmt: skip
    hunting_rows = hunting(model, hunting_cases, 0.5 if quick else 3.0)
    write_results(
        "integrators", {"quick": quick, "braking_to_rest": braking_rows, "hunting_15": hunting_rows}
    )


if __name__ == "__main__":
    main()
