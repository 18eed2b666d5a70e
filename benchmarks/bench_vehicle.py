"""The Manchester coach (issue 10): RHS cost and a nonlinear run on straight track.

The coach (:func:`raildyn.vehicle.manchester_coach`: car body, two bogie frames, four
wheelsets, two rail bodies, 8 wheel/rail contacts; 63 coordinates, 32 surface
parameters, 156 x 156 augmented matrix) at constant speed, the leading wheelset given a lateral
velocity of 0.5 mm/s at the start (a lateral shift cannot start it: the S1002 / UIC60 1:40
contact point moves 0.8 mm on the wheel for 0.2 mm of shift and jumps near 0.5 mm, beyond
what the one-point contact constraint follows). Prints and writes to
``benchmarks/results/vehicle.json``:

* ``calibration_solve63_us``: a dense 63 x 63 numpy solve in the same run;
* ``rhs_us``: one right-hand side of the compiled engine (best of 5 batches), and the
  reference wheelset in bogie (2 contacts) beside it, with the cost per contact;
* ``coach_straight``: ``real_time_factor`` (simulated / wall), ``cpu_real_time_factor``
  (simulated / CPU), ``simulated_s``, the integrator and its RHS count, the peak and the
  last second's lateral amplitude of the leading wheelset. (Growth rates against the
  linearisation need tighter tolerances than a timing run: ``raildyn validate --case
  coach``, :mod:`raildyn.studies.vehicle_runs`.)

* ``coach_curve``: the coach on the large-radius canted curve of ``raildyn validate --case
  coach_curving`` (R 5000 m left, 50 mm cant on the 1:20 coned stand-in's 1067 mm gauge,
  entered from a tangent over a 100 m transition,
  :func:`raildyn.validation.vehicle_curving.coach_entry_geometry`,
  :func:`raildyn.validation.vehicle_curving.coach_on_the_coned_stand_in`, Polach creep, no
  flange contact, the penetration check on) at its balance speed (46.6 m/s) with ERRI B176
  low irregularities (seed :data:`SEED`), :data:`CURVE_DURATION` s from the validation's
  start (the coach is in the curve from about 3 s):
  ``real_time_factor``, ``cpu_real_time_factor``, ``simulated_s`` of ``method="auto"`` (the
  compiled LIEX4 loop) at rtol :data:`CURVE_RTOL`; steps, right-hand sides, CPU per step,
  the shares of the CPU (right-hand sides, projection, outputs, the rest of the stepping)
  from the kernels' times, and ``error_of_peak``: the largest difference of the leading
  wheelset's lateral shift on the track against DOP853 at rtol 1e-10, over the peak of
  that shift; ``coach_curve_methods`` the same for other methods and tolerances.

Run: ``python benchmarks/bench_vehicle.py [SPEED [DURATION [METHOD]]]`` (defaults 30 m/s,
3 s, DOP853 at rtol 1e-4: 4 times faster here than LIEX4 at the same rtol, for the straight
run), ``--curve-only`` for the curve runs alone, ``--reference-cache DIR`` to keep the
tight reference between runs.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _timing import calibration_solve63_us, kernel_cpu_us, per_call, write_results

from raildyn.integrate.solver import simulate
from raildyn.railway import engine as eng
from raildyn.railway.penetration import penetration_check
from raildyn.railway.vehicles.wheelset_in_bogie import wheelset_in_bogie
from raildyn.studies.vehicle_runs import kicked_state
from raildyn.vehicle import build_vehicle, manchester_coach

LATERAL_VELOCITY = 0.0005
SEED = 1
"""Seed of the coach curve's synthetic irregularities."""
CURVE_DURATION = 6.0
"""Simulated seconds of the coach curve run (tangent, transition and 3 s of the curve)."""
CURVE_RTOL = 2e-5
"""rtol of the coach curve run (atol rtol / 100): the reference case's setting."""
CURVE_START = 20.0
"""Station (m) of the coach's origin at the start (the validation's ``COACH_START``)."""
OUTPUT_INTERVAL = 0.01
"""Output interval (s) of the curve runs (their multipliers stored)."""
#: Folder of the tight reference run between benchmark runs; ``None``: recomputed.
REFERENCE_CACHE = None


def rhs_cost(model, y) -> float:
    model.system.rhs(0.0, y)  # compile / warm
    return per_call(lambda: model.system.rhs(0.0, y), repeats=200) * 1e6


def run(coach, speed, duration, method, rtol):
    y0 = kicked_state(coach, speed, LATERAL_VELOCITY)
    check = penetration_check(coach.system)
    wall, cpu = time.perf_counter(), time.process_time()
    result = simulate(
        coach.system,
        y0,
        duration,
        method=method,
        rtol=rtol,
        atol=rtol / 100,
        output_interval=0.005,
        events=[check.event],
    )
    cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
    lateral = result.y[:, coach.coordinates("wheelset_1").start + 1]
    simulated = float(result.t[-1])
    last = result.t >= simulated - 1.0
    return {
        "real_time_factor": simulated / wall,
        "cpu_real_time_factor": simulated / cpu,
        "simulated_s": simulated,
        "speed_ms": speed,
        "method": f"{method} rtol {rtol:g}",
        "status": str(result.status),
        "steps": int(result.steps),
        "rhs_evaluations": int(result.rhs_evaluations),
        "initial_lateral_velocity_ms": LATERAL_VELOCITY,
        "wheelset_1_lateral_amplitude_last_second_m": float(np.ptp(lateral[last]) / 2.0),
        "wheelset_1_lateral_peak_m": float(np.max(np.abs(lateral))),
    }


def curve_coach():
    """``(vehicle, speed)``: the coach on the validation's curve with irregularities."""
    from raildyn.track.irregularities import TrackIrregularity
    from raildyn.validation import vehicle_curving as vc

    geometry = vc.coach_entry_geometry()
    track = TrackIrregularity.synthetic(400.0, "low", seed=SEED)
    coach = build_vehicle(vc.coach_on_the_coned_stand_in(), geometry=geometry,
                          start=CURVE_START, samples=track.rails())  # fmt: skip
    return coach, vc.balance_speed(vc.COACH_RADIUS, vc.COACH_CANT, vc.COACH_CANT_BASE)


def leading_shift(coach, result) -> np.ndarray:
    """Lateral shift (m) of the leading wheelset on the track at every output."""
    from raildyn.vehicle.curving import wheelset_track_states

    return np.array([wheelset_track_states(coach, y)["shift"][0] for y in result.y])


def curve_run(coach, speed, duration, method, rtol, solver_options=None):
    """One run on the curve: ``(figures, t, shift of the leading wheelset)``."""
    y0 = coach.initial_state(speed)
    options = {} if solver_options is None else solver_options
    check = penetration_check(coach.system)  # a flange reaching the rail stops the run
    wall, cpu = time.perf_counter(), time.process_time()
    result = simulate(coach.system, y0, duration, method=method, rtol=rtol, atol=rtol / 100,
                      output_interval=OUTPUT_INTERVAL, solver_options=options,
                      events=[check.event])  # fmt: skip
    cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
    simulated = float(result.t[-1])
    figures = {
        "real_time_factor": simulated / wall,
        "cpu_real_time_factor": simulated / cpu,
        "simulated_s": simulated,
        "cpu_s": cpu,
        "speed_ms": speed,
        "method": f"{method} rtol {rtol:g}",
        "final_method": str(result.final_method),
        "status": str(result.status),
        "steps": int(result.steps),
        "rhs_evaluations": int(result.rhs_evaluations),
        "projections": int(result.projections),
        "cpu_per_step_us": 1e6 * cpu / max(int(result.steps), 1),
        "outputs": int(result.t.size),
    }
    return figures, result.t, leading_shift(coach, result)


def tight_reference(coach, speed, duration):
    """DOP853 at rtol 1e-10 (atol 1e-12): ``(t, shift)``, kept in ``REFERENCE_CACHE``."""
    path = None
    if REFERENCE_CACHE is not None:
        path = Path(REFERENCE_CACHE) / f"coach_curve_seed{SEED}_{duration:g}s.npz"
        if path.exists():
            kept = np.load(path)
            return kept["t"], kept["shift"]
    y0 = coach.initial_state(speed)
    check = penetration_check(coach.system)
    result = simulate(coach.system, y0, duration, method="DOP853", rtol=1e-10, atol=1e-12,
                      output_interval=OUTPUT_INTERVAL, events=[check.event])  # fmt: skip
    t, shift = result.t, leading_shift(coach, result)
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        np.savez(path, t=t, shift=shift)
    return t, shift


def error_of_peak(t, shift, reference) -> float:
    """Largest difference from the reference shift over the reference's peak."""
    t_ref, shift_ref = reference
    common = t <= t_ref[-1] + 1e-12
    error = np.abs(shift[common] - np.interp(t[common], t_ref, shift_ref))
    return float(np.max(error) / np.max(np.abs(shift_ref)))


def kernel_costs(coach, speed) -> dict:
    """CPU us of the engine kernels the compiled loop calls, on states of a curve run."""
    system, evaluator = coach.system, coach.system.evaluator
    run_ = simulate(system, coach.initial_state(speed), 1.0, method="LIEX4", rtol=CURVE_RTOL,
                    atol=CURVE_RTOL / 100, output_interval=0.05)  # fmt: skip
    states = [(float(t), y.copy()) for t, y in zip(run_.t[2:], run_.y[2:], strict=True)]
    args = evaluator._arguments(0.0)
    x, contacts = evaluator.x, evaluator.contact_values
    n = states[0][1].size
    out, jacobian, projected = np.empty(n), np.empty((n, n)), np.empty(n)
    s_args = (args[0], args[1], args[4], args[5], args[6], args[7], args[9], args[10], args[11],
              args[12])  # fmt: skip
    rng = np.random.default_rng(1)
    scale = np.r_[np.full(n // 2, 3e-7), np.full(n // 2, 3e-5)]  # a step's violation
    off = [(t, y + scale * rng.standard_normal(n)) for t, y in states]
    kernels = {
        "rhs_system": (lambda t, y: eng.rhs_system(t, y, *args, x, contacts, out), states),
        "solve_system": (lambda t, y: eng.solve_system(t, y, *args, x, contacts), states),
        "creep_jacobian": (
            lambda t, y: eng.creep_jacobian(t, y, *args, x, contacts, jacobian),
            states,
        ),
        "stabilise_check": (
            lambda t, y: eng.stabilise_system(t, y, *s_args, 1e-10, 20, projected),
            states,
        ),
        "stabilise_projecting": (
            lambda t, y: eng.stabilise_system(t, y, *s_args, 1e-10, 20, projected),
            off,
        ),
    }
    costs = {name: kernel_cpu_us(kernel, st, repeats=5) for name, (kernel, st) in kernels.items()}
    costs["interface_unknowns"] = int(evaluator.structure[4].size)
    return costs


def cpu_shares(figures, costs) -> dict:
    """Shares of a run's CPU: right-hand sides, projections, outputs, the rest (by difference)."""
    cpu = figures["cpu_s"]
    rhs = figures["rhs_evaluations"] * costs["rhs_system"] * 1e-6
    projection = figures["steps"] * costs["stabilise_projecting"] * 1e-6
    outputs = figures["outputs"] * (costs["stabilise_projecting"] + costs["solve_system"]) * 1e-6
    return {
        "rhs": rhs / cpu,
        "projection": projection / cpu,
        "outputs": outputs / cpu,
        "stepping_and_rest": 1.0 - (rhs + projection + outputs) / cpu,
    }


def coach_curve(figures, methods=(("auto", CURVE_RTOL), ("LIEX4", 5e-5), ("DOP853", 1e-4))):
    """The ``coach_curve`` figures (and ``coach_curve_methods``) into ``figures``."""
    coach, speed = curve_coach()
    reference = tight_reference(coach, speed, CURVE_DURATION)
    costs = kernel_costs(coach, speed)
    rows = {}
    for method, rtol in methods:
        curve_run(coach, speed, 0.05, method, rtol)  # load the method's kernels
        row, t, shift = curve_run(coach, speed, CURVE_DURATION, method, rtol)
        row["error_of_peak"] = error_of_peak(t, shift, reference)
        row["reference_peak_shift_m"] = float(np.max(np.abs(reference[1])))
        row["cpu_shares"] = cpu_shares(row, costs)
        rows[f"{method} rtol {rtol:g}"] = row
        print(f"coach_curve {method} rtol {rtol:g}: CPU RTF {row['cpu_real_time_factor']:.2f}, "
              f"{row['steps']} steps, {row['rhs_evaluations']} RHS, "
              f"{row['cpu_per_step_us']:.0f} us a step, error {row['error_of_peak']:.1e} of "
              f"the peak; shares {row['cpu_shares']}")  # fmt: skip
    first = f"{methods[0][0]} rtol {methods[0][1]:g}"
    figures["coach_curve"] = {**rows[first], "kernels_us": costs,
                              "rhs_us_per_contact": costs["rhs_system"] / 8}  # fmt: skip
    figures["coach_curve_methods"] = rows
    print(f"coach_curve kernels (CPU us): {costs}")


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    global REFERENCE_CACHE
    if "--reference-cache" in argv:
        at = argv.index("--reference-cache")
        REFERENCE_CACHE = argv[at + 1]
        argv = argv[:at] + argv[at + 2 :]
    curve_only = "--curve-only" in argv
    argv = [a for a in argv if a != "--curve-only"]
    speed = float(argv[0]) if argv else 30.0
    duration = float(argv[1]) if len(argv) > 1 else 3.0
    method = argv[2] if len(argv) > 2 else "DOP853"
    figures = {"calibration_solve63_us": calibration_solve63_us()}
    print(f"calibration: dense 63 x 63 numpy solve {figures['calibration_solve63_us']:.1f} us")
    coach = build_vehicle(manchester_coach(), constant_speed=speed)
    reference = wheelset_in_bogie(constant_speed=speed)
    coach_us = rhs_cost(coach, kicked_state(coach, speed, LATERAL_VELOCITY))
    reference_us = rhs_cost(reference, reference.initial_state(speed, 0.002))
    figures["rhs_us"] = {
        "coach": coach_us,
        "reference_wheelset_in_bogie": reference_us,
        "coach_per_contact": coach_us / 8,
        "reference_per_contact": reference_us / 2,
    }
    print(
        f"RHS: coach {coach_us:.1f} us ({coach_us / 8:.1f} us a contact), reference "
        f"{reference_us:.1f} us ({reference_us / 2:.1f} us a contact)"
    )
    if not curve_only:
        figures["coach_straight"] = run(coach, speed, duration, method, 1e-4)
        for key, value in figures["coach_straight"].items():
            print(f"coach_straight.{key}: {value}")
    coach_curve(figures)
    write_results("vehicle", figures)


if __name__ == "__main__":
    main()
