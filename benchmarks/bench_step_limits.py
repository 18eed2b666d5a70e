"""What sets the step and the cost of the reference case (25 m/s, lateral bump, LIEX4).

Figures (printed; written to ``benchmarks/results/step_limits.json`` unless ``--quick``):

* ``error_shares``: share of each state component in the squared weighted error norm of
  the accepted steps (the Python loop of LIEX4, which takes the compiled loop's steps),
  and the part of the velocities' and positions' weighted error in the range of
  ``[C_q, C_s]^T`` (what the projection removes);
* ``class_weights``: runs with the ``atol`` of a component class (positions ``q``,
  Euler parameters ``e``, surface parameters ``s`` and their rates ``qd``, ``ed``,
  ``sd``) multiplied by a factor: steps, right-hand sides, CPU and ``error_of_peak``
  against the tight DOP853 reference of :mod:`bench_dynamics`;
* ``kernels_us``: CPU microseconds of the engine kernels the compiled loop calls
  (right-hand side, projection, output multipliers, creep ``W``).

Run: ``python benchmarks/bench_step_limits.py [--quick] [--reference-cache DIR]``.
The sections of ``docs/performance.md`` ("What limits the reference case's speed") were
measured with these functions, run one at a time on a loaded machine.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_dynamics as bd
from _timing import calibration_solve63_us, kernel_cpu_us, write_results

from raildyn.integrate import extrapolation
from raildyn.integrate.solver import simulate
from raildyn.railway import compiled_loop
from raildyn.railway import engine as eng
from raildyn.railway.penetration import penetration_check

SPEED = 25.0


def component_names(system) -> list[str]:
    """``body.x`` ... ``contact.s3`` and their ``_dot``: the state's components."""
    names = [
        f"{b.name}.{c}" for b in system.bodies for c in ("x", "y", "z", "e0", "e1", "e2", "e3")
    ]
    for c in system.constraints:
        ss = system.surface_slice(c)
        names += [f"{c.name}.s{i}" for i in range(ss.stop - ss.start)]
    return names + [name + "_dot" for name in names]


def classes(system) -> dict[str, np.ndarray]:
    """Masks of the component classes ``q, e, s, qd, ed, sd``."""
    n_z = system.n_q + system.n_s
    half = {k: np.zeros(n_z, bool) for k in ("q", "e", "s")}
    for b in range(len(system.bodies)):
        half["q"][7 * b : 7 * b + 3] = True
        half["e"][7 * b + 3 : 7 * b + 7] = True
    half["s"][system.n_q :] = True
    none = np.zeros(n_z, bool)
    out = {k: np.concatenate([m, none]) for k, m in half.items()}
    out |= {k + "d": np.concatenate([none, m]) for k, m in half.items()}
    return out


def error_shares(duration: float, rtol: float = 2e-5) -> dict:
    """Shares of the accepted steps' weighted error (Python loop, same steps as compiled)."""
    model = bd.model_at(SPEED)
    system = model.system
    names = component_names(system)
    records = []
    original = extrapolation.error_norm

    def spy(error, y_old, y_new, rtol, atol):
        norm = original(error, y_old, y_new, rtol, atol)
        scale = atol + rtol * np.maximum(np.abs(y_old), np.abs(y_new))
        records.append((np.array(error), scale, np.array(y_old), norm))
        return norm

    extrapolation.error_norm = spy
    try:
        simulate(system, model.initial_state(SPEED), duration, method="LIEX4", rtol=rtol,
                 atol=rtol / 100, output_interval=0.01,
                 events=[penetration_check(system).event],
                 solver_options={"compiled_loop": False})  # fmt: skip
    finally:
        extrapolation.error_norm = original
    accepted = [r for r in records if r[3] <= 1.0]
    weighted = np.sum([(e / s) ** 2 for e, s, _, _ in accepted], axis=0)
    share = weighted / weighted.sum()
    n_z = system.n_q + system.n_s
    split = np.zeros((2, 2))  # [positions, velocities] x [constraint range, rest]
    for e, s, y, _ in accepted[::10]:
        jac = np.asarray(system.constraint_jacobian(y[: system.n_q], y[system.n_q : n_z]))
        to_range = jac.T @ np.linalg.pinv(jac @ jac.T) @ jac
        for row, part in enumerate((slice(0, n_z), slice(n_z, 2 * n_z))):
            normal = to_range @ e[part]
            split[row] += [np.sum((normal / s[part]) ** 2),
                           np.sum(((e[part] - normal) / s[part]) ** 2)]  # fmt: skip
    order = np.argsort(-share)
    return {
        "accepted_steps": len(accepted),
        "attempts": len(records),
        "largest": {names[i]: float(share[i]) for i in order[:8]},
        "by_class": {k: float(share[m].sum()) for k, m in classes(system).items()},
        "constraint_range_share_positions": float(split[0, 0] / split[0].sum()),
        "constraint_range_share_velocities": float(split[1, 0] / split[1].sum()),
    }


def _writable_atol():
    """The compiled loop's ``atol`` as a writable copy (a read-only one is another numba
    signature, a recompilation of the loop)."""
    init = compiled_loop.CompiledStepper.__init__

    def patched(self, *args, **kwargs):
        init(self, *args, **kwargs)
        self.atol = np.array(self.atol, dtype=float)

    compiled_loop.CompiledStepper.__init__ = patched


def class_weights(cases, duration: float, horizon: float) -> list[dict]:
    """``error_of_peak``, steps, RHS and CPU for ``[(rtol, {class: factor})]``."""
    model = bd.model_at(SPEED)
    masks = classes(model.system)
    rows = []
    for rtol, factors in cases:
        atol = np.full(masks["q"].size, rtol / 100)
        for name, factor in factors.items():
            atol[masks[name]] *= factor
        bd.run(model, SPEED, 0.05, method="LIEX4", rtol=rtol, atol=atol)
        figures, t, lateral = bd.run(model, SPEED, duration, method="LIEX4", rtol=rtol, atol=atol)
        t_ref, lat_ref = bd.tight_reference(model, SPEED, horizon, "wheelset")
        common = t <= t_ref[-1]
        peak = float(np.max(np.abs(lat_ref)))
        error = np.max(np.abs(lateral[common] - np.interp(t[common], t_ref, lat_ref))) / peak
        row = {"rtol": rtol, "factors": factors, "steps": figures["steps"],
               "rhs_evaluations": figures["rhs_evaluations"], "cpu_s": figures["cpu_s"],
               "error_of_peak": float(error)}  # fmt: skip
        print(f"  {row}")
        rows.append(row)
    return rows


def kernels_us() -> dict:
    """CPU us per call of the engine kernels on 25 states of a running trajectory."""
    model = bd.model_at(SPEED)
    system, evaluator = model.system, model.system.evaluator
    run = simulate(system, model.initial_state(SPEED), 3.0, method="LIEX4", rtol=2e-5,
                   atol=2e-7, output_interval=0.1)  # fmt: skip
    states = [(float(t), y.copy()) for t, y in zip(run.t[5:], run.y[5:], strict=True)]
    args = evaluator._arguments(0.0)
    x, contacts = evaluator.x, evaluator.contact_values
    n = states[0][1].size
    rng = np.random.default_rng(1)
    scale = np.r_[np.full(n // 2, 3e-7), np.full(n // 2, 3e-5)]  # a step's violation
    off = [(t, y + scale * rng.standard_normal(n)) for t, y in states]
    out, jacobian, projected = np.empty(n), np.empty((n, n)), np.empty(n)
    s_args = (args[0], args[1], args[4], args[5], args[6], args[7], args[9], args[10], args[11],
              args[12])  # fmt: skip
    kernels = {
        "rhs_system": lambda t, y: eng.rhs_system(t, y, *args, x, contacts, out),
        "solve_system": lambda t, y: eng.solve_system(t, y, *args, x, contacts),
        "creep_jacobian": lambda t, y: eng.creep_jacobian(t, y, *args, x, contacts, jacobian),
        "stabilise_check": lambda t, y: eng.stabilise_system(t, y, *s_args, 1e-10, 20, projected),
    }
    result = {}
    for name, kernel in kernels.items():
        result[name] = kernel_cpu_us(kernel, states, repeats=20)
    result["stabilise_projecting"] = kernel_cpu_us(
        lambda t, y: eng.stabilise_system(t, y, *s_args, 1e-10, 20, projected), off
    )
    return result


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="shorter runs, nothing written")
    parser.add_argument("--reference-cache", default=None, help="as bench_dynamics.py")
    args = parser.parse_args(argv)
    bd.REFERENCE_CACHE = args.reference_cache
    scale = 0.1 if args.quick else 1.0
    _writable_atol()
    figures = {"calibration_solve63_us": calibration_solve63_us()}
    print(f"calibration: dense 63 x 63 numpy solve {figures['calibration_solve63_us']:.1f} us")
    figures["kernels_us"] = kernels_us()
    print("kernels (CPU us):", {k: round(v, 1) for k, v in figures["kernels_us"].items()})
    figures["error_shares"] = error_shares(4.0 * scale)
    print("error shares:", figures["error_shares"])
    out = {"s": 1e6, "sd": 1e6}
    cases = [(2e-5, {}), (2e-5, out), (2e-5, {"qd": 10, "ed": 10, **out}),
             (1e-5, {"qd": 10, "ed": 10, **out})]  # fmt: skip
    print("class weights:")
    figures["class_weights"] = class_weights(cases, 30.0 * scale, 10.0 * scale)
    if not args.quick:
        write_results("step_limits", figures)


if __name__ == "__main__":
    main()
