"""Timing of the multibody core on a system of the reference case's size.

Model (a stand-in for the railway layer, which builds the real one on this core):
right rail, left rail (fixed to ground), wheelset, bogie frame; 28 coordinates,
8 surface parameters, 27 constraints (+1 constant speed): 63 x 63 / 64 x 64.
Each contact is a Python constraint pair of 5 equations and 4 surface
parameters: the axle point of the wheel on a curved rail surface (3 equations,
2 rail parameters) and a lock of the 2 wheel parameters (2 equations). The
creep forces are a saturating linear law ``F = -mu N (2/pi) arctan(f xi / (mu N))``
with ``f = 8 MN`` and ``N`` the contact multiplier (fixed-point coupling), which
gives the ~1 ms creep time constants of the real model. Suspension and inertia:
thesis Tables 4.1 and 4.2. Contact geometry and Polach are not in this timing.

Prints and writes ``benchmarks/results/bench_multibody.json``:
microseconds per assembly, per factor + solve, per right-hand side (compiled
kernels and, for comparison, the per-object Python path), and the wall time of
30 s simulated at 25 m/s (DOP853; Radau for a shorter span).

Run: ``python benchmarks/bench_multibody.py [--quick]``.
"""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

# One core: a 64 x 64 LU gains nothing from BLAS threads on a shared 2-core machine.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np

from raildyn.integrate.initial import consistent_velocities, static_equilibrium
from raildyn.integrate.solver import simulate
from raildyn.multibody.bodies import RigidBody
from raildyn.multibody.constraints import (
    Constraint,
    FixedToGround,
    PointOnSurface,
    PrescribedVelocity,
    RotationLock,
)
from raildyn.multibody.forces import LinearSpringDamper, gravity, point_force_to_generalized
from raildyn.multibody.kernels import g_bar_mat, rotation_h
from raildyn.multibody.system import MultibodySystem

SPEED = 25.0
RADIUS = 0.425
HALF_CONTACT = 0.57
CROWN = 0.3  # m, curvature radius of the stand-in rail surface (lateral restoring)


class SurfaceParameterLock(Constraint):
    """``s = s0`` (n equations on n owned parameters): stands in for the wheel side."""

    def __init__(self, bodies, n, name):
        self.bodies = tuple(bodies)
        self.n_equations = n
        self.n_surface_parameters = n
        self.name = name

    def blocks(self, q, s, qd, sd, t):
        n = self.n_equations
        return s.copy(), np.zeros((n, q.size)), np.eye(n), np.zeros(n), np.zeros(n)


def rail_surface(sign):
    def surface(s):
        x, u = s
        point = np.array([x, sign * u, RADIUS + u * u / (2 * CROWN)])
        d1 = np.array([[1.0, 0.0], [0.0, sign], [0.0, u / CROWN]])
        d2 = np.zeros((3, 2, 2))
        d2[2, 1, 1] = 1.0 / CROWN
        return point, d1, d2

    return surface


def build(compiled=True, constant_speed=True):
    rails = {
        sign: RigidBody(name, 60.0, [1.0, 1.0, 1.0], initial_position=[0, sign * HALF_CONTACT, 0])
        for sign, name in ((-1, "right_rail"), (1, "left_rail"))
    }
    wheelset = RigidBody("wheelset", 1200.0, [720.0, 112.0, 720.0],
                         initial_position=[0, 0, RADIUS])  # fmt: skip
    frame = RigidBody("frame", 10000.0, [20000.0, 15000.0, 20000.0],
                      initial_position=[0, 0, RADIUS + 0.6])  # fmt: skip
    bodies = [rails[-1], rails[1], wheelset, frame]
    constraints, contacts = [], []
    for sign in (-1, 1):
        side = "right" if sign < 0 else "left"
        c = PointOnSurface(wheelset, [0, sign * HALF_CONTACT, 0], rail_surface(sign), 2,
                           other=rails[sign], name=f"contact_{side}")  # fmt: skip
        contacts.append(c)
        constraints += [c, SurfaceParameterLock([wheelset], 2, f"wheel_params_{side}")]
    constraints += [FixedToGround(rails[-1]), FixedToGround(rails[1])]
    constraints.append(RotationLock(frame, [1, 0, 0], [0, 0, 1], name="frame.pitch"))
    if constant_speed:
        constraints.append(PrescribedVelocity(wheelset, SPEED))
    forces = gravity(bodies)
    table = {0: (2e5, 1e4), 1: (8e4, 6e3), 2: (5e4, 4e3)}  # thesis Table 4.1
    for sign in (-1, 1):
        for axis, (k, c) in table.items():
            point = [0.0, sign * 0.35, 0.0]
            forces.append(LinearSpringDamper(wheelset, point, frame, [0.0, sign * 0.35, 0.0],
                                             np.eye(3)[axis], k, c,
                                             name=f"susp_{sign}_{axis}"))  # fmt: skip
    system = MultibodySystem(bodies, constraints, forces, compiled_elements=compiled)
    system.add_state_force(creep_stand_in(system, wheelset, contacts), uses_multipliers=True)
    system.contacts = contacts
    return system, wheelset, frame


def creep_stand_in(system, wheelset, contacts, coefficient=8e6, friction=0.3):
    """Saturating linear creep at each contact (a stand-in for Polach), from lambda."""
    sl = system.coordinate_slice(wheelset)
    rows = [system.constraint_rows(c) for c in contacts]
    points = [c.point - np.array([0.0, 0.0, RADIUS]) for c in contacts]  # body axes

    def forces(t, q, s, qd, sd, multipliers):
        out = np.zeros(system.n_q)
        q7, qd7 = q[sl], qd[sl]
        a = rotation_h(q7[3:7])
        omega = a @ (2.0 * g_bar_mat(q7[3:7]) @ qd7[3:7])
        for r, u in zip(rows, points, strict=True):
            normal = max(-multipliers[r][2], 0.0)
            arm = a @ u
            slip = qd7[0:3] + np.cross(omega, arm)
            creep = slip[0:2] / SPEED
            magnitude = np.hypot(*creep)
            force = np.zeros(3)
            if magnitude > 0 and normal > 0:
                bound = friction * normal
                total = bound * (2 / np.pi) * np.arctan(coefficient * magnitude / bound)
                force[0:2] = -total * creep / magnitude
            out[sl] += point_force_to_generalized(q7[3:7], u, force)
        return out, None

    return forces


def initial_state(system, wheelset, frame, lateral_velocity=0.05):
    q0, s0 = system.initial_state()
    eq = static_equilibrium(system, q0, s0)
    q, s = eq["q"], eq["s"]
    qd = np.zeros(system.n_q)
    sd = np.zeros(system.n_s)
    for body in (wheelset, frame):
        qd[system.coordinate_slice(body).start] = SPEED
    ws = system.coordinate_slice(wheelset)
    qd[ws.start + 1] = lateral_velocity
    qd[ws.start + 3 : ws.stop] = (
        0.5 * g_bar_mat(q[ws.start + 3 : ws.stop]).T @ np.array([0.0, SPEED / RADIUS, 0.0])
    )
    for contact in system.contacts:  # the rail parameter x follows the wheelset
        sd[system.surface_slice(contact).start] = SPEED
    qd, sd = consistent_velocities(system, q, s, qd, sd)
    return system.pack(q, s, qd, sd)


def per_call_us(function, repeat, batches=5):
    """Best of ``batches`` batch means (us per call): the machine is shared, the minimum
    is the least disturbed figure."""
    function()
    best = np.inf
    for _ in range(batches):
        start = time.perf_counter()
        for _ in range(repeat // batches):
            function()
        best = min(best, (time.perf_counter() - start) / (repeat // batches))
    return best * 1e6


def time_core(compiled):
    """Microseconds per assembly, factor + solve and right-hand side at the initial state."""
    from scipy.linalg import lapack

    system, wheelset, frame = build(compiled)
    y0 = initial_state(system, wheelset, frame)
    q, s, qd, sd = (v.copy() for v in system.unpack(y0))
    report = system.dof_report(q, s)
    assemble = per_call_us(lambda: system.assemble(0.0, q, s, qd, sd), 2000)
    aug = system.assemble(0.0, q, s, qd, sd)[0].copy()
    rhs = system._rhs.copy()

    def factor_solve():
        lu, piv, _ = lapack.dgetrf(aug)
        lapack.dgetrs(lu, piv, rhs)

    solve = per_call_us(factor_solve, 2000)
    numpy_solve = per_call_us(lambda: np.linalg.solve(aug, rhs), 2000)
    rhs_us = per_call_us(lambda: system.rhs(0.0, y0), 2000)
    creep_fn = system.state_forces[0][0]
    lam = system.solve(0.0, q, s, qd, sd)[2]
    creep_us = per_call_us(lambda: creep_fn(0.0, q, s, qd, sd, lam), 2000)
    system.state_forces = []
    rhs_no_creep = per_call_us(lambda: system.rhs(0.0, y0), 2000)
    return {
        "dof_report": report,
        "assembly_us": assemble,
        "lapack_factor_solve_us": solve,
        "numpy_solve_us": numpy_solve,
        "rhs_us": rhs_us,
        "creep_stand_in_us": creep_us,
        "rhs_without_creep_us": rhs_no_creep,
    }


def time_run(method, span):
    """Wall time of a run from the initial state (lateral velocity 0.05 m/s)."""
    system, wheelset, frame = build(True)
    y0 = initial_state(system, wheelset, frame)
    result = simulate(system, y0, span, method=method, rtol=1e-6, atol=1e-8, output_interval=0.01)
    lateral = result.q[:, system.coordinate_slice(wheelset).start + 1]
    return {
        "simulated_s": span,
        "wall_s": result.wall_time,
        "real_time_factor": span / result.wall_time,
        "steps": result.steps,
        "rhs_evaluations": result.rhs_evaluations,
        "mean_step_ms": 1e3 * span / max(result.steps, 1),
        "projections": result.projections,
        "max_position_violation": result.max_position_violation,
        "max_lateral_displacement_mm": 1e3 * float(np.max(np.abs(lateral))),
        "fixed_point_iterations_per_solve": system.fixed_point_counts[1]
        / max(system.fixed_point_counts[0], 1),
    }


def main(quick=False):
    figures = {}
    for label, compiled in (("compiled", True), ("python_objects", False)):
        f = figures[label] = time_core(compiled)
        print(f"[{label}] {f['dof_report']}")
        print(
            f"[{label}] assembly {f['assembly_us']:.1f} us, LU factor+solve "
            f"{f['lapack_factor_solve_us']:.1f} us (numpy.linalg.solve "
            f"{f['numpy_solve_us']:.1f} us), RHS {f['rhs_us']:.1f} us "
            f"(creep stand-in {f['creep_stand_in_us']:.1f} us; RHS without it "
            f"{f['rhs_without_creep_us']:.1f} us)"
        )
    spans = {"DOP853": 3.0 if quick else 30.0, "RK45": 3.0, "Radau": 0.5 if quick else 1.0}
    figures["runs"] = {}
    for method, span in spans.items():
        r = figures["runs"][method] = time_run(method, span)
        print(
            f"[{method}] {span} s simulated in {r['wall_s']:.2f} s wall: "
            f"{r['real_time_factor']:.2f}x real time; {r['steps']} steps "
            f"({r['mean_step_ms']:.3f} ms), {r['rhs_evaluations']} RHS, "
            f"{r['projections']} projections, max|C| {r['max_position_violation']:.2e}, "
            f"max lateral {r['max_lateral_displacement_mm']:.2f} mm"
        )
    out = Path(__file__).parent / "results" / "bench_multibody.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(figures, indent=2, default=float))
    print(f"written {out}")


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
