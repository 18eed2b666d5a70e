"""Force elements, the system's bookkeeping and bad input."""

import numpy as np
import pytest

from raildyn.errors import ConstraintError, IntegrationError, ParameterError
from raildyn.integrate.solver import simulate
from raildyn.multibody.bodies import RigidBody
from raildyn.multibody.constraints import FixedToGround, PrescribedVelocity, RotationLock
from raildyn.multibody.forces import (
    AxisTorque,
    Gravity,
    LinearSpringDamper,
    PointForce,
    point_force_to_generalized,
)
from raildyn.multibody.kernels import g_bar_mat, point_position
from raildyn.multibody.rotations import from_axis_angle
from raildyn.multibody.system import MultibodySystem


def unit(theta):
    return np.asarray(theta, float) / np.linalg.norm(theta)


def test_point_force_generalized_force_is_the_virtual_work():
    """Q . dq = F . dr for tangent variations of theta (Shabana eq. 7.144)."""
    rng = np.random.default_rng(4)
    theta = unit(rng.normal(size=4))
    point, force = rng.normal(size=3), rng.normal(size=3)
    gen = point_force_to_generalized(theta, point, force)
    for _ in range(5):
        omega_bar = rng.normal(size=3)
        d_theta = 0.5 * g_bar_mat(theta).T @ omega_bar  # tangent to the unit sphere
        d_r = rng.normal(size=3)
        h = 1e-6
        q_plus = np.concatenate((d_r * h, unit(theta + h * d_theta)))
        q_minus = np.concatenate((-d_r * h, unit(theta - h * d_theta)))
        displacement = point_position(q_plus, point) - point_position(q_minus, point)
        virtual_work = force @ displacement / (2 * h)
        assert gen @ np.concatenate((d_r, d_theta)) == pytest.approx(virtual_work, rel=1e-8)


def test_moment_on_a_body_gives_the_euler_equation():
    """A pure moment M about body z on a body at rest: omega_bar_dot = J^-1 M."""
    body = RigidBody("b", 3.0, [2.0, 3.0, 4.0])
    moment = np.array([0.0, 0.0, 8.0])
    system = MultibodySystem(
        [body], forces=[PointForce(body, [0, 0, 0], [0.0, 0.0, 0.0], moment=moment)]
    )
    q0, s0 = system.initial_state()
    qdd, _, _ = system.solve(0.0, q0, s0, np.zeros(7), s0)
    omega_bar_dot = 2.0 * g_bar_mat(q0[3:7]) @ qdd[3:7]
    np.testing.assert_allclose(omega_bar_dot, [0.0, 0.0, 2.0], atol=1e-14)


def test_axis_torque_acts_on_body_and_reaction_on_the_other():
    """Traction torque T about the wheelset axle y: wheelset gets +T/I_yy, the frame
    (locked in pitch? no: free here) gets -T/I_yy of its own; total angular momentum
    rate is zero."""
    wheel = RigidBody("wheelset", 1200.0, [720.0, 112.0, 720.0])
    frame = RigidBody("frame", 10000.0, [20000.0, 15000.0, 20000.0])
    torque = AxisTorque(wheel, [0, 1, 0], lambda t: 5000.0, reaction_body=frame)
    system = MultibodySystem([wheel, frame], forces=[torque])
    q0, s0 = system.initial_state()
    qdd, _, _ = system.solve(0.0, q0, s0, np.zeros(14), s0)
    w_wheel = 2.0 * g_bar_mat(q0[3:7]) @ qdd[3:7]
    w_frame = 2.0 * g_bar_mat(q0[10:14]) @ qdd[10:14]
    np.testing.assert_allclose(w_wheel, [0, 5000.0 / 112.0, 0], atol=1e-12)
    np.testing.assert_allclose(w_frame, [0, -5000.0 / 15000.0, 0], atol=1e-12)


def test_spring_damper_compiled_path_matches_python_objects():
    rng = np.random.default_rng(1)
    a = RigidBody("a", 2.0, [1.0, 1.5, 2.0], initial_position=[0, 0.35, 0])
    b = RigidBody("b", 5.0, [3.0, 2.0, 4.0], initial_position=[0.1, 0.0, 0.5])
    springs = [
        LinearSpringDamper(a, [0, 0.1, 0], b, [0, 0.35, -0.2], axis, k, c)
        for axis, k, c in (([1, 0, 0], 2e5, 1e4), ([0, 1, 0], 8e4, 6e3), ([0, 0, 1], 5e4, 4e3))
    ]
    ground_spring = LinearSpringDamper(a, [0.2, 0, 0], None, [0, 0, -1], [0, 0, 1], 1e3, 10.0)
    forces = [*springs, ground_spring, Gravity(a), Gravity(b)]
    system = MultibodySystem([a, b], forces=forces)
    q = np.concatenate(
        (rng.normal(size=3), unit(rng.normal(size=4)), rng.normal(size=3), unit(rng.normal(size=4)))
    )
    qd = rng.normal(size=14)
    _, rhs = system.assemble(0.0, q, np.zeros(0), qd, np.zeros(0))
    expected = np.concatenate((a.quadratic_velocity(q[3:7], qd[3:7]),
                               b.quadratic_velocity(q[10:14], qd[10:14])))  # fmt: skip
    for f in forces:
        cols = np.concatenate([np.arange(7 * system.body_index(x), 7 * system.body_index(x) + 7)
                               for x in f.bodies])  # fmt: skip
        expected[cols] += f.generalized_forces(q[cols], qd[cols], 0.0)
    np.testing.assert_allclose(rhs[:14], expected, rtol=1e-12, atol=1e-9)


def test_mass_on_vertical_spring_oscillates_at_sqrt_k_over_m():
    """m = 1200 kg on the reference's vertical spring pair 2 x 5e4 N/m: f = sqrt(k/m)/2pi.
    Static deflection m g / k from the equilibrium solver."""
    from raildyn.conventions import GRAVITY
    from raildyn.integrate.initial import static_equilibrium

    body = RigidBody("m", 1200.0, [720.0, 112.0, 720.0])
    springs = [LinearSpringDamper(body, [0, y, 0], None, [0, y, 0], [0, 0, 1], 5e4)
               for y in (-0.35, 0.35)]  # fmt: skip
    lateral = [LinearSpringDamper(body, [0, 0, 0], None, [0, 0, 0], axis, 1e5)
               for axis in ([1, 0, 0], [0, 1, 0])]  # fmt: skip
    yaw = RotationLock(body, [1, 0, 0], [0, 1, 0], name="yaw")
    pitch = RotationLock(body, [1, 0, 0], [0, 0, 1], name="pitch")
    system = MultibodySystem([body], [yaw, pitch], [*springs, *lateral, Gravity(body)])
    q0, s0 = system.initial_state()
    eq = static_equilibrium(system, q0, s0)
    assert eq["q"][2] == pytest.approx(-1200.0 * GRAVITY / 1e5, rel=1e-9)
    omega = np.sqrt(1e5 / 1200.0)
    y0 = system.pack(eq["q"], s0, np.concatenate(([0, 0, 0.01], np.zeros(4))), s0)
    result = simulate(system, y0, 2 * np.pi / omega, rtol=1e-10, atol=1e-12,
                      output_interval=2 * np.pi / omega / 8)  # fmt: skip
    z = result.q[:, 2] - eq["q"][2]
    np.testing.assert_allclose(z, 0.01 / omega * np.sin(omega * result.t), atol=1e-10)


def test_dof_report_of_the_reference_case_layout():
    """4 bodies, 8 surface parameters, 27 constraints: 63 x 63, 9 DOF; with the speed
    constraint 64 x 64, 8 DOF (thesis sec. 4.2). Contacts are stand-ins of 5 equations
    and 4 surface parameters each."""
    from raildyn.multibody.constraints import Constraint

    class ContactStandIn(Constraint):
        n_equations = 5
        n_surface_parameters = 4

        def __init__(self, wheelset, rail, name):
            self.bodies = (wheelset, rail)
            self.name = name

        def blocks(self, q, s, qd, sd, t):
            raise NotImplementedError

    right_rail = RigidBody("right_rail", 100.0, [1, 1, 1])
    left_rail = RigidBody("left_rail", 100.0, [1, 1, 1])
    wheelset = RigidBody("wheelset", 1200.0, [720.0, 112.0, 720.0])
    frame = RigidBody("frame", 10000.0, [20000.0, 15000.0, 20000.0])
    constraints = [
        ContactStandIn(wheelset, right_rail, "contact1"),
        ContactStandIn(wheelset, left_rail, "contact2"),
        FixedToGround(right_rail),
        FixedToGround(left_rail),
        RotationLock(frame, [1, 0, 0], [0, 0, 1], name="frame.pitch"),
    ]
    system = MultibodySystem([right_rail, left_rail, wheelset, frame], constraints)
    assert system.dof_report() == {
        "bodies": 4, "coordinates": 28, "surface_parameters": 8, "constraints": 27,
        "dof": 9, "augmented_size": 63,
    }  # fmt: skip
    system.add_constraint(PrescribedVelocity(wheelset, 25.0))
    report = system.dof_report()
    assert (report["dof"], report["augmented_size"], report["constraints"]) == (8, 64, 28)
    assert system.constraint_rows(constraints[1]) == slice(9, 14)
    assert system.surface_slice(constraints[1]) == slice(4, 8)


@pytest.mark.parametrize(
    ("build", "field"),
    [
        (lambda: RigidBody("wheelset", -1200.0, [720, 112, 720]), "wheelset.mass"),
        (lambda: RigidBody("wheelset", 1200.0, [720, -112, 720]), "wheelset.inertia"),
        (lambda: RigidBody("w", 1.0, [[1, 2, 0], [2, 1, 0], [0, 0, 1]]), "w.inertia"),
        (lambda: RigidBody("w", 1.0, [[1, 0.1, 0], [0, 1, 0], [0, 0, 1]]), "w.inertia"),
        (lambda: RigidBody("w", 1.0, [1.0, 1.0, 5.0]), "w.inertia"),
        (
            lambda: LinearSpringDamper(RigidBody("w", 1.0, [1, 1, 1]), [0, 0, 0], None,
                                       [0, 0, 0], [0, 0, 1], -5e4, name="susp.z"),
            "susp.z.stiffness",
        ),
        (
            lambda: LinearSpringDamper(RigidBody("w", 1.0, [1, 1, 1]), [0, 0, 0], None,
                                       [0, 0, 0], [0, 0, 1], 5e4, -1.0, name="susp.z"),
            "susp.z.damping",
        ),
    ],
)  # fmt: skip
def test_bad_parameters_raise_naming_the_field(build, field):
    with pytest.raises(ParameterError) as info:
        build()
    assert info.value.name == field
    assert field in str(info.value)


def test_failed_integration_names_time_and_cause_and_keeps_results():
    """A spring whose torque function blows up at t = 0.25 s: IntegrationError at that
    time with the output up to it."""
    body = RigidBody("b", 1.0, [1.0, 1.0, 1.0])

    def torque(t):
        if t > 0.25:
            raise ConstraintError("torque table ends at 0.25 s")
        return 1.0

    system = MultibodySystem([body], forces=[AxisTorque(body, [0, 0, 1], torque)])
    q0, s0 = system.initial_state()
    y0 = system.pack(q0, s0, np.zeros(7), s0)
    with pytest.raises(IntegrationError) as info:
        simulate(system, y0, 1.0, output_interval=0.01, max_step=0.01)
    err = info.value
    assert 0.2 <= err.time <= 0.25
    assert "torque table ends" in err.cause
    assert err.results is not None and err.results.status == "failed"
    assert err.results.t[-1] <= 0.25 and err.results.t.size >= 20


def test_singular_augmented_matrix_names_the_row():
    body = RigidBody("b", 1.0, [1.0, 1.0, 1.0])
    lock = RotationLock(body, [1, 0, 0], [0, 0, 1], name="lock1")
    twin = RotationLock(body, [1, 0, 0], [0, 0, 1], name="lock2")  # the same equation twice
    system = MultibodySystem([body], [lock, twin])
    q0, s0 = system.initial_state()
    with pytest.raises(ConstraintError, match="singular"):
        system.solve(0.0, q0, s0, np.zeros(7), s0)


def test_bad_integration_arguments():
    body = RigidBody("b", 1.0, [1.0, 1.0, 1.0])
    system = MultibodySystem([body])
    q0, s0 = system.initial_state()
    y0 = system.pack(q0, s0, np.zeros(7), s0)
    with pytest.raises(ParameterError, match="method"):
        simulate(system, y0, 1.0, method="Euler")
    with pytest.raises(ParameterError, match="t_end"):
        simulate(system, y0, -1.0)
    with pytest.raises(ParameterError, match="y0"):
        simulate(system, y0[:-1], 1.0)


def test_rotated_ground_orientation_is_held():
    body = RigidBody("rail", 50.0, [1, 1, 1], initial_orientation=from_axis_angle([1, 0, 0], 0.05))
    system = MultibodySystem([body], [FixedToGround(body)], [Gravity(body)])
    q0, s0 = system.initial_state()
    qdd, _, lam = system.solve(0.0, q0, s0, np.zeros(7), s0)
    np.testing.assert_allclose(qdd, 0.0, atol=1e-12)
    # the ground reaction carries the weight: -C_q^T lambda = -Q  ->  lambda_z = -m g
    assert lam[1 + 2] == pytest.approx(-50.0 * 9.81, rel=1e-12)


def test_compiled_assembly_equals_the_object_path():
    """The batched kernel and the per-object Python path give the same augmented system."""
    rng = np.random.default_rng(7)

    def build(compiled):
        a = RigidBody("a", 2.0, [1.0, 1.5, 2.0], initial_position=[0, 0.35, 0])
        b = RigidBody("b", 5.0, [3.0, 2.0, 4.0], initial_position=[0.1, 0.0, 0.5])
        constraints = [
            RotationLock(b, [1, 0, 0], [0, 0, 1], name="pitch"),
            RotationLock(a, [0, 1, 0], [1, 0, 0], other=b, name="rel"),
            PrescribedVelocity(a, 25.0),
        ]
        forces = [
            Gravity(a),
            Gravity(b),
            LinearSpringDamper(a, [0, 0.1, 0], b, [0, 0.35, -0.2], [0, 0, 1], 5e4, 4e3),
            AxisTorque(a, [0, 1, 0], 100.0, reaction_body=b),
        ]
        return MultibodySystem([a, b], constraints, forces, compiled_elements=compiled)

    fast, slow = build(True), build(False)
    q = np.concatenate(
        (rng.normal(size=3), unit(rng.normal(size=4)), rng.normal(size=3), unit(rng.normal(size=4)))
    )
    qd = rng.normal(size=14)
    aug_fast, rhs_fast = (x.copy() for x in fast.assemble(0.3, q, np.zeros(0), qd, np.zeros(0)))
    aug_slow, rhs_slow = slow.assemble(0.3, q, np.zeros(0), qd, np.zeros(0))
    np.testing.assert_allclose(aug_fast, aug_slow, rtol=1e-13, atol=1e-12)
    np.testing.assert_allclose(rhs_fast, rhs_slow, rtol=1e-12, atol=1e-9)
