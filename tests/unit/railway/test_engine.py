"""The compiled engine against the generic Python path, on every model it serves.

The generic Python path of :class:`raildyn.multibody.system.MultibodySystem` (every
element through its object, Anderson fixed point on the multipliers) is the
reference implementation; the compiled engine (:mod:`raildyn.railway.engine`) must
give the same accelerations, multipliers and contact quantities to round-off and
fixed-point tolerance: on the reference wheelset-in-bogie model, on two wheelsets in
one bogie frame (four contacts), and with every creep model.
"""

from __future__ import annotations

import numpy as np
import pytest

from raildyn.errors import ContactError
from raildyn.integrate.projection import project_positions, project_velocities
from raildyn.multibody.rotations import from_rotation_sequence, to_rotation_sequence
from raildyn.railway.engine import CONTACT_FIELDS, CompiledSystem
from raildyn.railway.vehicles import wheelset_in_bogie

SPEED = 15.0
RELATIVE = 1e-10


def _tight(model):
    """Both paths converge their fixed points far below the comparison tolerance."""
    model.system.fixed_point_tolerance = 1e-13
    model.system.fixed_point_iterations = 60
    if model.system.evaluator is not None:
        model.system.evaluator.tolerance = 1e-14
    return model


@pytest.fixture(scope="module")
def pair():
    compiled = _tight(wheelset_in_bogie(constant_speed=SPEED))
    generic = _tight(compiled.rebuild(compiled=False))
    assert isinstance(compiled.system.evaluator, CompiledSystem)
    assert generic.system.evaluator is None
    return compiled, generic


def _disturbed_state(model, lateral_shift, yaw, lateral_speed, yaw_rate):
    """Rolling state with a lateral shift, then a yaw and lateral/yaw velocities added."""
    y = model.initial_state(SPEED, lateral_shift=lateral_shift)
    system = model.system
    ws = model.coordinates("wheelset")
    q, s, qd, sd = (part.copy() for part in system.unpack(y))
    yaw0, pitch, roll = to_rotation_sequence(q[ws.start + 3 : ws.stop])
    q[ws.start + 3 : ws.stop] = from_rotation_sequence(yaw0 + yaw, pitch, roll)
    qd[ws.start + 1] += lateral_speed
    # theta_dot of a yaw rate: 0.5 G^T omega with omega along z (small-angle form is
    # enough here: the test compares two paths at the same state, consistent or not)
    e0, e1, e2, e3 = q[ws.start + 3 : ws.stop]
    qd[ws.start + 3 : ws.stop] += 0.5 * yaw_rate * np.array([-e3, -e2, e1, e0])
    return system.pack(q, s, qd, sd)


def _compare(compiled, generic, y, t=0.0):
    system_c, system_g = compiled.system, generic.system
    rates_c = system_c.rhs(t, y)
    rates_g = system_g.rhs(t, y)
    scale = np.max(np.abs(rates_g))
    assert np.max(np.abs(rates_c - rates_g)) <= RELATIVE * scale
    q, s, qd, sd = system_g.unpack(y)
    _, _, lam_c = system_c.solve(t, q, s, qd, sd)
    _, _, lam_g = system_g.solve(t, q, s, qd, sd)
    assert np.max(np.abs(lam_c - lam_g)) <= RELATIVE * np.max(np.abs(lam_g))
    return rates_g, lam_g


def test_rolling_state_same_accelerations_and_multipliers(pair):
    compiled, generic = pair
    y = compiled.initial_state(SPEED)
    _compare(compiled, generic, y)
    # and the normal forces carry the weight: a real comparison, not of zeros
    outputs = compiled.system.evaluator.contact_outputs(0.0, y)
    weight = (compiled.parameters.wheelset.mass + compiled.parameters.bogie_frame.mass) * 9.81
    assert outputs["normal_force"].sum() == pytest.approx(weight, rel=0.05)


@pytest.mark.parametrize(
    ("lateral_shift", "yaw", "lateral_speed", "yaw_rate"),
    [(0.003, 0.0, 0.0, 0.0), (0.002, 0.002, 0.05, 0.0), (-0.004, -0.001, -0.1, 0.05)],
)
def test_shifted_and_yawed_states(pair, lateral_shift, yaw, lateral_speed, yaw_rate):
    compiled, generic = pair
    y = _disturbed_state(compiled, lateral_shift, yaw, lateral_speed, yaw_rate)
    _compare(compiled, generic, y, t=0.3)


def test_contact_outputs_equal_the_python_creep_forces(pair):
    compiled, generic = pair
    y = _disturbed_state(compiled, 0.002, 0.002, 0.05, 0.0)
    system = generic.system
    q, s, qd, sd = system.unpack(y)
    lam = system.solve(0.0, q, s, qd, sd)[2]
    states = generic.creep_forces.states(0.0, q, s, qd, sd, lam)
    outputs = compiled.system.evaluator.contact_outputs(0.0, y)
    for k, state in enumerate(states):
        python_values = {
            "normal_force": state.normal_force,
            "a": state.semi_axes[0],
            "b": state.semi_axes[1],
            "xi_x": state.creepage[0],
            "xi_y": state.creepage[1],
            "spin": state.creepage[2],
            "v_ref": state.reference_speed,
            "fx": state.creep_force[0],
            "fy": state.creep_force[1],
            "mz": state.creep_force[2],
        }
        assert set(python_values) == set(CONTACT_FIELDS)
        for name, value in python_values.items():
            assert outputs[name][k] == pytest.approx(value, rel=1e-9, abs=1e-12), name
    # the lateral creep force is not negligible at this state (yaw 2 mrad)
    assert np.max(np.abs(outputs["fy"])) > 100.0


def test_axle_torque_path():
    compiled = _tight(wheelset_in_bogie(torque=lambda t: 4000.0 * (1.0 + t)))
    generic = _tight(compiled.rebuild(compiled=False))
    y = compiled.initial_state(SPEED)
    rates, _ = _compare(compiled, generic, y, t=0.5)
    # the torque changes the result (the comparison covers the torque terms)
    free = _tight(compiled.rebuild(torque=None))
    assert np.max(np.abs(free.system.rhs(0.5, y) - rates)) > 1e-3 * np.max(np.abs(rates))


def test_kalker_linear_model():
    compiled = _tight(wheelset_in_bogie(constant_speed=SPEED, creep_model="kalker_linear"))
    generic = _tight(compiled.rebuild(compiled=False))
    assert compiled.system.evaluator is not None
    y = _disturbed_state(compiled, 0.002, 0.001, 0.02, 0.0)
    _compare(compiled, generic, y)


def test_fastsim_model_is_compiled_and_equal():
    compiled = _tight(wheelset_in_bogie(constant_speed=SPEED, creep_model="fastsim"))
    generic = _tight(compiled.rebuild(compiled=False))
    assert isinstance(compiled.system.evaluator, CompiledSystem)
    y = _disturbed_state(compiled, 0.002, 0.001, 0.02, 0.0)
    _compare(compiled, generic, y)


def test_lagged_coupling_uses_the_generic_solve():
    model = wheelset_in_bogie(constant_speed=SPEED, multiplier_coupling="lagged")
    assert model.system._compiled_solver() is None


def test_compiled_projection_matches_the_generic_projection(pair):
    compiled, generic = pair
    y = compiled.initial_state(SPEED)
    rng = np.random.default_rng(3)
    disturbed = y + 1e-7 * rng.standard_normal(y.size)
    projected, position, velocity, done = compiled.system.evaluator.stabilise(0.0, disturbed, 1e-12)
    assert done and position > 1e-9 and velocity > 1e-9
    system = generic.system
    q, s, qd, sd = system.unpack(disturbed)
    q, s, _ = project_positions(system, q, s, 0.0, tolerance=1e-12)
    qd, sd = project_velocities(system, q, s, qd, sd, 0.0)
    reference = system.pack(q, s, qd, sd)
    n_qs = system.n_qs
    assert np.max(np.abs(projected[:n_qs] - reference[:n_qs])) < 1e-11
    assert np.max(np.abs(projected[n_qs:] - reference[n_qs:])) < 1e-9
    residual = system.constraint_residual(projected[: system.n_q], projected[system.n_q : n_qs])
    assert np.max(np.abs(residual)) <= 1e-12


def test_wheel_outside_its_profile_raises_contact_error(pair):
    compiled, _ = pair
    y = compiled.initial_state(SPEED).copy()
    system = compiled.system
    s_right = system.surface_slice(compiled.contacts[0])
    y[system.n_q + s_right.start + 1] = 1.0  # u_w = 1 m: far off the wheel profile
    with pytest.raises(ContactError, match="right"):
        system.rhs(0.0, y)


def test_polach_dry_condition_parameters():
    """Polach 2005 reduction factors (kA, kS) of the dry condition reach the kernel."""
    compiled = _tight(wheelset_in_bogie(constant_speed=SPEED, creep_condition="dry"))
    generic = _tight(compiled.rebuild(compiled=False))
    y = _disturbed_state(compiled, 0.003, 0.002, 0.05, 0.0)
    _compare(compiled, generic, y)


def test_short_run_follows_the_generic_trajectory(pair):
    """simulate() with the compiled RHS and projection gives the generic path's motion."""
    from raildyn.integrate.solver import simulate

    compiled, generic = pair
    y0 = compiled.initial_state(SPEED, lateral_shift=0.002)
    runs = [
        simulate(model.system, y0, 0.03, rtol=1e-8, atol=1e-10, output_interval=0.01)
        for model in (compiled, generic)
    ]
    fast, reference = runs
    assert fast.steps == reference.steps
    ws = compiled.coordinates("wheelset")
    lateral_fast = fast.y[:, ws.start + 1]
    lateral_reference = reference.y[:, ws.start + 1]
    assert np.max(np.abs(lateral_fast - lateral_reference)) < 1e-12
    # the wheelset does move laterally (a real comparison)
    assert np.max(np.abs(lateral_reference - lateral_reference[0])) > 1e-6
    # Per evaluation the paths differ by round-off (~1e-13 relative: the condensed
    # elimination and the full LU order the operations differently); over 37 steps of
    # 13 stages it accumulates to ~2e-10 of the largest multiplier (the prescribed-speed
    # force), so the trajectory bound is 1e-9, the single-state bound stays 1e-10.
    assert np.max(np.abs(fast.multipliers - reference.multipliers)) <= 1e-9 * np.max(
        np.abs(reference.multipliers)
    )
    assert np.max(np.abs(fast.y - reference.y)) < 1e-9


def test_straight_run_stays_centred_on_the_manifold():
    """15 m/s, no disturbance: lateral < 1e-9 m and constraint violation < 1e-9 m."""
    from raildyn.integrate.projection import constraint_violation
    from raildyn.integrate.solver import simulate

    model = wheelset_in_bogie(constant_speed=SPEED)
    result = simulate(model.system, model.initial_state(SPEED), 1.0, output_interval=0.05)
    ws = model.coordinates("wheelset")
    assert result.status == "completed"
    assert np.max(np.abs(result.y[:, ws.start + 1])) < 1e-9
    states = zip(result.t, result.y, strict=True)
    worst = max(constraint_violation(model.system, y, t)[0] for t, y in states)
    assert worst < 1e-9


def test_bad_tolerance_and_torque_raise_parameter_errors():
    from raildyn.errors import ParameterError

    model = wheelset_in_bogie(torque=lambda t: float("nan"))
    with pytest.raises(ParameterError, match="tolerance"):
        model.system.evaluator.tolerance = -1.0
    with pytest.raises(ParameterError, match="axle_torque"):
        model.system.rhs(0.0, model.initial_state(SPEED))


def _with_spin(model, y, spin):
    """``y`` with the wheelset's spin about its axle set to ``spin`` (rad/s)."""
    from raildyn.multibody.kernels import g_bar_mat

    system = model.system
    q, s, qd, sd = (part.copy() for part in system.unpack(y))
    ws = model.coordinates("wheelset")
    theta = q[ws.start + 3 : ws.stop]
    omega_bar = 2.0 * g_bar_mat(theta) @ qd[ws.start + 3 : ws.stop]
    omega_bar[1] = spin
    qd[ws.start + 3 : ws.stop] = 0.5 * g_bar_mat(theta).T @ omega_bar
    return system.pack(q, s, qd, sd)


@pytest.mark.parametrize(
    ("spin", "state"),
    [(None, "braking: rolling, the brake sliding at its limit"),
     (0.05, "locked: the brake holding within its regularisation band"),
     (0.0, "locked: zero spin")],
)  # fmt: skip
def test_friction_brake_path(spin, state):
    brake = lambda t: 25e3 if t >= 0.2 else 0.0  # noqa: E731
    compiled = _tight(wheelset_in_bogie(brake=brake))
    generic = _tight(compiled.rebuild(compiled=False))
    assert len(compiled.system.evaluator.brakes) == 1, state
    y = compiled.initial_state(SPEED)
    if spin is not None:
        y = _with_spin(compiled, y, spin)
    rates, _ = _compare(compiled, generic, y, t=0.5)
    # the brake changes the result (the comparison covers the brake terms), and at the
    # step time it is still off
    free = _tight(compiled.rebuild(brake=None))
    change = np.max(np.abs(free.system.rhs(0.5, y) - rates))
    if spin == 0.0:  # no relative rotation: tanh(0) = 0, no brake torque at all
        assert change <= 1e-12 * np.max(np.abs(rates))
    else:
        assert change > 1e-4 * np.max(np.abs(rates))
    np.testing.assert_allclose(free.system.rhs(0.1, y), compiled.system.rhs(0.1, y), rtol=1e-12)


def test_friction_brake_with_an_axle_torque_and_bad_limit():
    from raildyn.errors import ParameterError

    compiled = _tight(wheelset_in_bogie(brake=3e3, torque=lambda t: 5e3))
    generic = _tight(compiled.rebuild(compiled=False))
    y = _with_spin(compiled, compiled.initial_state(SPEED), 0.1)
    _compare(compiled, generic, y, t=0.5)
    bad = wheelset_in_bogie(brake=lambda t: -1.0)
    with pytest.raises(ParameterError, match=r"brake\.limit"):
        bad.system.rhs(0.0, bad.initial_state(SPEED))


# --- models other than the reference case --------------------------------------------


@pytest.fixture(scope="module")
def two_wheelsets():
    from raildyn.railway.vehicles.two_wheelsets import two_wheelsets_in_bogie

    compiled = two_wheelsets_in_bogie(constant_speed=25.0)
    generic = two_wheelsets_in_bogie(constant_speed=25.0, compiled=False)
    generic.static_pose = compiled.static_state()
    for model in (compiled, generic):
        _tight(model)
    return compiled, generic


def _shifted(model, y, lateral_speed):
    """``y`` with lateral velocities of opposite sign on the two wheelsets (consistent)."""
    from raildyn.integrate.initial import consistent_velocities

    system = model.system
    q, s, qd, sd = (part.copy() for part in system.unpack(y))
    held = []
    for sign, name in ((1.0, "wheelset_1"), (-1.0, "wheelset_2")):
        ws = model.coordinates(name)
        qd[ws.start + 1] += sign * lateral_speed
        held.append(ws.start + 1)
    qd, sd = consistent_velocities(system, q, s, qd, sd, fixed=held)
    return system.pack(q, s, qd, sd)


def test_two_wheelsets_in_one_frame_equal_the_generic_path(two_wheelsets):
    compiled, generic = two_wheelsets
    assert isinstance(compiled.system.evaluator, CompiledSystem)
    assert len(compiled.contacts) == 4
    y = _shifted(compiled, compiled.initial_state(25.0), 0.05)
    _compare(compiled, generic, y, t=0.2)
    # the lateral velocities change the creep forces: a real comparison
    free = compiled.system.evaluator.contact_outputs(0.2, compiled.initial_state(25.0))
    moving = compiled.system.evaluator.contact_outputs(0.2, y)
    assert np.max(np.abs(moving["fy"] - free["fy"])) > 100.0


def test_two_wheelsets_carry_the_weight(two_wheelsets):
    """At rest in static equilibrium the contact constraints carry the whole weight."""
    compiled, _ = two_wheelsets
    system = compiled.system
    q, s = compiled.static_state()
    y = system.pack(q, s, np.zeros(system.n_q), np.zeros(system.n_s))
    qd, sd = np.zeros(system.n_q), np.zeros(system.n_s)
    qdd, _, lam = system.solve(0.0, q, s, qd, sd)
    assert np.max(np.abs(qdd)) < 1e-5  # equilibrium: no acceleration
    # vertical force of the contacts on the wheelsets: -C_q^T lambda, z rows of both
    jac = system.constraint_jacobian(q, s)
    rows = np.concatenate([np.arange(*system.constraint_rows(c).indices(system.n_c))
                           for c in compiled.contacts])  # fmt: skip
    vertical = 0.0
    for name in compiled.wheelsets:
        z = compiled.coordinates(name).start + 2
        vertical += -(jac[rows, z] @ lam[rows])
    weight = sum(b.mass for n, b in compiled.bodies.items() if "rail" not in n) * 9.81
    assert vertical == pytest.approx(weight, rel=1e-6)
    outputs = system.evaluator.contact_outputs(0.0, y)
    # symmetric pose: the four wheels share the load
    np.testing.assert_allclose(outputs["normal_force"], outputs["normal_force"][0], rtol=1e-9)


def test_two_wheelsets_short_run_follows_the_generic_trajectory(two_wheelsets):
    from raildyn.integrate.solver import simulate

    compiled, generic = two_wheelsets
    y0 = _shifted(compiled, compiled.initial_state(25.0), 0.05)
    runs = [
        simulate(model.system, y0, 0.02, rtol=1e-10, atol=1e-12, output_interval=0.01)
        for model in (compiled, generic)
    ]
    # Per evaluation the paths agree to ~1e-14 relative (the block elimination and the
    # dense LU order the operations differently); the adaptive steps they choose then
    # differ, so the trajectories agree to the integration error (rtol 1e-10, atol
    # 1e-12 here), bounded below with a factor of 100.
    difference = np.abs(runs[0].y - runs[1].y)
    assert np.all(difference <= 1e-8 * np.abs(runs[1].y) + 1e-10)
    ws = compiled.coordinates("wheelset_1")
    assert np.ptp(runs[1].y[:, ws.start + 1]) > 1e-4  # the wheelsets do move


def test_an_added_force_rebuilds_the_compiled_evaluator():
    """Adding an element never silently detaches the compiled path (it is rebuilt)."""
    from raildyn.multibody.forces import PointForce

    compiled = _tight(wheelset_in_bogie(constant_speed=SPEED))
    generic = _tight(compiled.rebuild(compiled=False))
    push = lambda t: [0.0, 2000.0 * t, 0.0]  # noqa: E731
    for model in (compiled, generic):
        ws = model.bodies["wheelset"]
        model.system.add_force(PointForce(ws, [0.0, 0.0, 0.1], push, name="push"))
    y = compiled.initial_state(SPEED)
    rates, _ = _compare(compiled, generic, y, t=0.5)
    assert isinstance(compiled.system.evaluator, CompiledSystem)
    assert len(compiled.system.evaluator.loads_elements) == 1
    # the push changes the lateral acceleration of the wheelset: the force is applied
    plain = _tight(wheelset_in_bogie(constant_speed=SPEED)).system.rhs(0.5, y)
    lateral = compiled.system.n_qs + compiled.coordinates("wheelset").start + 1
    assert rates[lateral] - plain[lateral] == pytest.approx(
        1000.0 / compiled.parameters.wheelset.mass, rel=0.2
    )


def test_an_element_without_a_kernel_warns_and_runs_the_python_path():
    from raildyn.multibody.forces import ForceElement
    from raildyn.railway.engine import SlowPathWarning

    class Drag(ForceElement):
        kernel_code = None

        def __init__(self, body):
            self.bodies = (body,)
            self.name = "drag"

        def generalized_forces(self, q, qd, t):
            out = np.zeros(7)
            out[0] = -10.0 * qd[0]
            return out

    model = wheelset_in_bogie(constant_speed=SPEED)
    y = model.initial_state(SPEED)
    with pytest.warns(SlowPathWarning, match="force 'drag' \\(Drag\\)"):
        model.system.add_force(Drag(model.bodies["bogie_frame"]))
        model.system.rhs(0.0, y)
    assert model.system.evaluator is None


def test_a_redundant_constraint_is_reported_at_build_time_with_its_name():
    from raildyn.errors import ConstraintError
    from raildyn.multibody.constraints import RotationLock

    model = wheelset_in_bogie(constant_speed=SPEED)
    frame = model.bodies["bogie_frame"]
    twice = RotationLock(frame, axis=[1.0, 0.0, 0.0], reference_axis=[0.0, 0.0, 1.0],
                         name="bogie_frame.pitch_again")  # fmt: skip
    with pytest.raises(ConstraintError, match=r"singular.*pitch"):
        model.system.add_constraint(twice)
        model.system.rhs(0.0, model.initial_state(SPEED))


@pytest.mark.parametrize("speed", [15.0, 25.0])
def test_stiff_jacobian_has_the_creep_modes_of_the_full_jacobian(speed):
    """The engine's cheap ``W`` (creep slopes only) carries the fast creep modes.

    The three fastest eigenvalues of the full Jacobian (central differences of the
    right-hand side) are the creep modes (spin -1887 1/s at 15 m/s, docs/performance.md);
    the stiff Jacobian must reproduce them within a few per cent, since it leaves out
    the position terms and the normal forces' dependence.
    """
    model = wheelset_in_bogie(constant_speed=speed)
    system = model.system
    y = model.initial_state(speed, lateral_shift=0.001)
    a_z, a_v = system.stiff_jacobian(0.0, y)
    n_z = system.n_qs
    approximate = np.zeros((y.size, y.size))
    approximate[:n_z, n_z:] = np.eye(n_z)
    approximate[n_z:, :n_z], approximate[n_z:, n_z:] = a_z, a_v
    full = np.empty((y.size, y.size))
    for j in range(y.size):
        h = 1e-7 * max(1.0, abs(y[j]))
        up, down = y.copy(), y.copy()
        up[j] += h
        down[j] -= h
        full[:, j] = (system.rhs(0.0, up) - system.rhs(0.0, down)) / (2.0 * h)

    def fastest(matrix):
        values = np.linalg.eigvals(matrix)
        return np.sort(values[np.argsort(-np.abs(values))][:3].real)

    np.testing.assert_allclose(fastest(approximate), fastest(full), rtol=0.03)
    assert fastest(full)[0] < -1000.0  # really the stiff creep modes
    assert wheelset_in_bogie(constant_speed=speed, compiled=False).system.stiff_jacobian is None
