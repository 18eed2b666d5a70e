"""The compiled engine on the analytical test systems, against the Python object path.

Free rigid body (energy and angular momentum), a pendulum through a surface parameter
on an analytic arc
(:mod:`raildyn.multibody.surfaces`): the engine must give the Python path's
accelerations and multipliers to 1e-10 relative, and the physics (periods,
invariants) must come out of the compiled runs. The compound pendulum's comparison is
in ``tests/unit/integrate/test_integrate_dynamics.py`` beside its other tests.
"""

from __future__ import annotations

import numpy as np
import pytest

from raildyn.conventions import GRAVITY
from raildyn.integrate.events import Event
from raildyn.integrate.initial import consistent_initial_state
from raildyn.integrate.solver import simulate
from raildyn.multibody.bodies import RigidBody
from raildyn.multibody.constraints import PointOnSurface
from raildyn.multibody.forces import Gravity
from raildyn.multibody.kernels import g_bar_mat
from raildyn.multibody.rotations import rotation_matrix
from raildyn.multibody.surfaces import Arc, Plane, Torus
from raildyn.multibody.system import MultibodySystem
from raildyn.railway.engine import CompiledSystem, compile_system


def _pair(build):
    """The same system twice: compiled, and on the Python path."""
    compiled, generic = build(), build()
    compile_system(compiled)
    assert isinstance(compiled.evaluator, CompiledSystem)
    assert generic.evaluator is None
    return compiled, generic


def _equal(compiled, generic, y, t=0.0):
    a, b = compiled.rhs(t, y), generic.rhs(t, y)
    assert np.max(np.abs(a - b)) <= 1e-10 * np.max(np.abs(b))
    q, s, qd, sd = generic.unpack(y)
    lam_c, lam_g = compiled.solve(t, q, s, qd, sd)[2], generic.solve(t, q, s, qd, sd)[2]
    assert np.max(np.abs(lam_c - lam_g)) <= 1e-10 * max(np.max(np.abs(lam_g)), 1e-300)


def _spinning_top():
    return MultibodySystem([RigidBody("top", 1.5, [1.0, 2.0, 3.0])])


def test_free_body_compiled_conserves_energy_and_momentum():
    compiled, generic = _pair(_spinning_top)
    theta0 = np.array([1.0, 0.0, 0.0, 0.0])
    theta_dot = 0.5 * g_bar_mat(theta0).T @ np.array([1e-3, 2.0, 1e-3])
    y0 = compiled.pack(np.r_[0, 0, 0, theta0], np.zeros(0), np.r_[0.1, 0, 0, theta_dot],
                       np.zeros(0))  # fmt: skip
    _equal(compiled, generic, y0)
    result = simulate(compiled, y0, 10.0, rtol=1e-12, atol=1e-12, output_interval=0.05)
    body = compiled.bodies[0]
    energy = [compiled.kinetic_energy(q, v) for q, v in zip(result.q, result.qd, strict=True)]
    momentum = np.array(
        [body.angular_momentum(q, v) for q, v in zip(result.q, result.qd, strict=True)]
    )
    assert min(rotation_matrix(th)[1, 1] for th in result.q[:, 3:7]) < -0.9  # it tumbled
    assert np.max(np.abs(np.array(energy) / energy[0] - 1.0)) < 1e-8
    assert np.max(np.linalg.norm(momentum - momentum[0], axis=1)) < 1e-8 * np.linalg.norm(
        momentum[0]
    )


RHO, PHI0 = 1.2, 0.01


def _arc_pendulum():
    body = RigidBody("bob", 0.7, [0.01, 0.01, 0.01])
    arc = Arc(RHO)
    on_arc = PointOnSurface(body, [0, 0, 0], arc, 1, initial_parameters=[PHI0], name="on_arc")
    body.initial_position = arc([PHI0])[0]
    return MultibodySystem([body], [on_arc], [Gravity(body)])


def test_pendulum_on_an_arc_compiled_has_the_simple_pendulum_period():
    compiled, generic = _pair(_arc_pendulum)
    q0, s0 = compiled.initial_state()
    y0 = consistent_initial_state(compiled, q0, s0, np.zeros(7), np.zeros(1))
    _equal(compiled, generic, y0)
    crossing = Event(lambda t, y: y[0], direction=+1, name="crossing")
    period = 2 * np.pi * np.sqrt(RHO / GRAVITY)
    result = simulate(compiled, y0, 2.6 * period, rtol=1e-11, atol=1e-12, events=[crossing],
                      output_interval=0.1)  # fmt: skip
    times = [t for name, t in result.events if name == "crossing"]
    assert abs(np.mean(np.diff(times)) / period - 1.0) < 1e-4
    lam = result.multipliers_of(compiled.constraints[-1])
    expected = 0.7 * (GRAVITY * np.cos(result.s[:, 0]) + RHO * result.sd[:, 0] ** 2)
    np.testing.assert_allclose(np.linalg.norm(lam, axis=1), expected, rtol=1e-8)


@pytest.mark.parametrize(
    ("surface", "s"),
    [(Arc(0.7, [0.1, 0.2, 0.3]), [0.4]), (Plane([0, 0, 1], [1, 0, 0], [0, 0.6, 0.8]), [0.3, -0.2]),
     (Torus(0.8, 0.3), [0.5, 1.1])],
)  # fmt: skip
def test_analytic_surfaces_derivatives_by_central_differences(surface, s):
    s = np.asarray(s, float)
    _, x_s, x_ss = surface(s)
    h = 1e-6
    for a in range(s.size):
        step = np.zeros(s.size)
        step[a] = h
        xp, xsp, _ = surface(s + step)
        xm, xsm, _ = surface(s - step)
        np.testing.assert_allclose((xp - xm) / (2 * h), x_s[:, a], atol=1e-8)
        np.testing.assert_allclose((xsp - xsm) / (2 * h), x_ss[:, :, a], atol=1e-8)


def test_point_on_a_plane_with_a_body_compiled_equals_python_path():
    """A point of one body on a torus of another (both free): the two-body form."""

    def build():
        carrier = RigidBody("carrier", 3.0, [0.4, 0.5, 0.6], initial_position=[0, 0, 0])
        bob = RigidBody("bob", 1.0, [0.1, 0.1, 0.1], initial_position=[1.1, 0.0, 0.0])
        on = PointOnSurface(bob, [0, 0, 0], Torus(0.8, 0.3), 2, other=carrier,
                            initial_parameters=[0.0, 0.0])  # fmt: skip
        return MultibodySystem([carrier, bob], [on], [Gravity(bob)])

    compiled, generic = _pair(build)
    q0, s0 = compiled.initial_state()
    rng = np.random.default_rng(1)
    y0 = compiled.pack(q0, s0, 0.1 * rng.standard_normal(14), 0.1 * rng.standard_normal(2))
    _equal(compiled, generic, y0, t=0.1)
