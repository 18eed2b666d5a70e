"""The generic TFR vehicle (issue 10, item 6): the reference model rebuilt, curving checks.

* The reference wheelset-in-bogie description in the generic TFR gives the hand-written
  TFR model's state matrix (its eigenvalues and the frame's bounce, the one coordinate
  the hand-written model leaves out) and the same run.
* A free wheelset at the balance speed of a curve runs on the pure-rolling line
  ``y = -r0 l0 / (lambda R)`` with no angle of attack (Redtenbacher; Wickens 2003, ch. 5).
* A two-axle bogie with the coach's primary suspension on a large-radius curve agrees
  with linear steady-state curving theory (Boocock 1969;
  :func:`raildyn.tfr.curving_theory.bogie_steady_curving`).
* The net lateral force of the rails on a whole coach is zero at the balance speed and
  ``m a_u`` above it.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from raildyn.conventions import GRAVITY
from raildyn.errors import ParameterError
from raildyn.railway.vehicles.parameters import WheelsetInBogieParameters
from raildyn.tfr import linear
from raildyn.tfr.creep_laws import KalkerLinear, PolachFast
from raildyn.tfr.curving_theory import bogie_steady_curving, pure_rolling_shift
from raildyn.tfr.model import TFRModel
from raildyn.tfr.speed import SpeedProfile
from raildyn.tfr.tables import CHANNEL_INDEX, ContactTable, conical_table
from raildyn.tfr.track_frames import unbalanced_acceleration
from raildyn.tfr.vehicle import tfr_vehicle
from raildyn.track.alignment import Curve, Tangent, Transition
from raildyn.track.geometry import TrackGeometry
from raildyn.vehicle import description as vd
from raildyn.vehicle import manchester_coach, wheelset_in_bogie_description
from raildyn.vehicle.templates import two_axle_bogie

RADIUS = 1000.0
CANT = 0.1


def _rolling_table(roll_slope: float = 0.04, angle: float = 0.03) -> ContactTable:
    """A conical table with a contact angle and a wheelset roll ``roll_slope * y``."""
    cone = conical_table(0.054, contact_angle=angle)
    values = cone.values.copy()
    values[CHANNEL_INDEX["roll"]] = roll_slope * cone.lateral_shift
    return ContactTable(cone.lateral_shift, values, cone.nominal_radius, cone.wheel_load)


@pytest.fixture(scope="module")
def reference_pair():
    parameters = WheelsetInBogieParameters().with_changes(frame_height=0.3)
    table = _rolling_table()
    hand = TFRModel(table, parameters=parameters, creep=KalkerLinear())
    generic = tfr_vehicle(
        wheelset_in_bogie_description(parameters), tables=table, creep=KalkerLinear(),
        load_transfer=False,  # the hand-written model's static wheel loads
    )  # fmt: skip
    return hand, generic, parameters


def _sorted(values):
    return values[np.lexsort((values.imag, values.real))]


@pytest.mark.parametrize("speed", [10.0, 25.0])
def test_the_reference_description_gives_the_hand_written_eigenvalues(reference_pair, speed):
    hand, generic, parameters = reference_pair
    assert generic.coordinate_names[:3] == (
        "wheelset lateral", "wheelset yaw", "bogie_frame lateral",
    )  # fmt: skip
    expected = np.linalg.eigvals(linear.state_matrix(hand, speed))
    # The generic model also has the frame's bounce on the vertical springs:
    # m s^2 + 2 c_z s + 2 k_z = 0, uncoupled from the lateral motion.
    s = parameters.suspension.vertical
    m = parameters.bogie_frame.mass
    bounce = np.roots([m, 2.0 * s.damping, 2.0 * s.stiffness])
    expected = _sorted(np.concatenate([expected, bounce]))
    found = _sorted(np.linalg.eigvals(generic.state_matrix(speed)))
    assert np.max(np.abs(found - expected) / np.abs(expected)) < 1e-8


def test_the_reference_description_gives_the_hand_written_run():
    parameters = WheelsetInBogieParameters().with_changes(frame_height=0.3)
    table = _rolling_table(angle=0.05)
    hand = TFRModel(table, parameters=parameters, creep=PolachFast())
    generic = tfr_vehicle(
        wheelset_in_bogie_description(parameters), tables=table, creep=PolachFast(),
        load_transfer=False,  # the hand-written model's static wheel loads
    )  # fmt: skip
    speed = SpeedProfile(20.0)
    t_eval = np.linspace(0.0, 1.5, 151)
    options = {"method": "LSODA", "rtol": 1e-9, "atol": 1e-12, "t_eval": t_eval}
    x0 = np.zeros(11)
    x0[0] = 0.003
    ref = solve_ivp(lambda t, x: hand.rhs(t, x, speed), (0.0, 1.5), x0, **options)
    g0 = generic.initial_state()
    g0[0] = 0.003
    run = solve_ivp(lambda t, x: generic.rhs(t, x, speed), (0.0, 1.5), g0, **options)
    assert ref.success and run.success
    n = generic.n_dof
    for hand_row, name in ((0, "lateral"), (1, "yaw")):
        k = generic.index("wheelset", name)
        scale = np.max(np.abs(ref.y[hand_row]))
        assert np.max(np.abs(run.y[k] - ref.y[hand_row])) < 1e-6 * scale
    for hand_row, name in ((2, "lateral"), (3, "yaw"), (4, "roll")):
        k = generic.index("bogie_frame", name)
        scale = np.max(np.abs(ref.y[hand_row]))
        assert np.max(np.abs(run.y[k] - ref.y[hand_row])) < 1e-6 * scale
    assert np.allclose(run.y[2 * n], ref.y[10])


def _curve_track(radius=RADIUS, cant=CANT, hand="left") -> TrackGeometry:
    return TrackGeometry(
        (Tangent(50.0), Transition(60.0), Curve(600.0, radius, hand, cant), Transition(60.0),
         Tangent(50.0))
    )  # fmt: skip


def _balance_speed(track: TrackGeometry, s: float) -> float:
    frame = track.frame(s)
    return float(np.sqrt(GRAVITY * np.tan(abs(frame.cant_angle)) / abs(frame.curvature)))


def test_a_free_wheelset_at_the_balance_speed_runs_on_the_pure_rolling_line():
    wheelset = vd.Wheelset("wheelset", 1200.0, (720.0, 112.0, 720.0))
    free = vd.VehicleDescription("free wheelset", (wheelset,))
    table = conical_table(0.05)
    track = _curve_track()
    middle = 400.0
    speed = _balance_speed(track, middle)
    assert abs(unbalanced_acceleration(speed, 1.0 / RADIUS, track.frame(middle).cant_angle)) < 1e-12
    expected = pure_rolling_shift(0.425, 0.570, 0.05, 1.0 / RADIUS)
    assert expected == pytest.approx(-0.425 * 0.57 / (0.05 * 1000.0))
    no_spin = tfr_vehicle(free, track, tables=table, creep=KalkerLinear(), spin=False)
    q = no_spin.steady_state(speed, middle)
    assert q[0] == pytest.approx(expected, rel=1e-6)
    assert abs(q[1]) < 1e-9
    # With spin, the yaw rate V/R gives a spin creepage -1/R and a small lateral force
    # f23 / R, balanced by an angle of attack of about c C23 / (C22 R) ~ 2e-6 rad.
    with_spin = tfr_vehicle(free, track, tables=table, creep=KalkerLinear())
    q = with_spin.steady_state(speed, middle)
    assert q[0] == pytest.approx(expected, rel=1e-3)
    assert abs(q[1]) < 1e-5


def _bogie_description() -> vd.VehicleDescription:
    coach = manchester_coach(creep_model="kalker_linear")
    frame = next(b for b in coach.bodies if b.name == "bogie_1_frame")
    primary = [e for e in coach.suspension if e.name.startswith("wheelset_1.primary")]
    half_spacing = abs(primary[0].point[1])
    from raildyn.vehicle.templates import AxisSpring, BogieTemplate, SuspensionStage

    def spring(axis):
        e = next(p for p in primary if p.name == f"wheelset_1.primary.right.{axis}")
        return AxisSpring(e.stiffness, e.damping)

    ws = coach.wheelsets[0]
    template = BogieTemplate(
        frame.mass, frame.inertia, frame.position[2], ws.x - frame.position[0], ws.mass,
        ws.inertia, SuspensionStage(spring("x"), spring("y"), spring("z"), half_spacing),
        ws.wheel_profile, ws.nominal_radius, ws.back_to_back,
    )  # fmt: skip
    wheelsets, body, elements = two_axle_bogie("bogie", 0.0, template, 0.0, 1)
    return vd.VehicleDescription(
        "two-axle bogie of the coach", tuple(wheelsets), (body,), coach.track, (),
        tuple(elements),
    ).check()  # fmt: skip


@pytest.mark.parametrize("deficiency", [0.0, 0.05])
def test_a_bogie_on_a_large_radius_curve_follows_linear_curving_theory(deficiency):
    description = _bogie_description()
    table = conical_table(0.15, nominal_radius=0.46, half_contact_distance=0.75)
    radius = 3000.0
    track = _curve_track(radius=radius, cant=0.05)
    middle = 400.0
    speed = _balance_speed(track, middle) * np.sqrt(1.0 + deficiency / 0.05)
    bogie = tfr_vehicle(description, track, tables=table, creep=KalkerLinear())
    q = bogie.steady_state(speed, middle)
    # linear creep coefficients of the model's contact (Hertz axes at its wheel load)
    load = bogie.wheel_loads["wheelset_1"]
    value, _ = table.evaluate(0.0)
    scale = (load / table.wheel_load) ** (1.0 / 3.0)
    c2 = value[CHANNEL_INDEX["semi_axis_a_left"]] * value[CHANNEL_INDEX["semi_axis_b_left"]]
    c2 *= scale**2
    g = table.shear_modulus
    primary = {e.name: e for e in description.suspension}
    kx = primary["wheelset_1.primary.right.x"].stiffness
    ky = primary["wheelset_1.primary.right.y"].stiffness
    b = abs(primary["wheelset_1.primary.right.x"].point[1])
    frame = track.frame(middle)
    a_u = float(unbalanced_acceleration(speed, frame.curvature, frame.cant_angle))
    theory = bogie_steady_curving(
        f11=g * c2 * value[CHANNEL_INDEX["c11_left"]],
        f22=g * c2 * value[CHANNEL_INDEX["c22_left"]],
        f23=g * c2**1.5 * value[CHANNEL_INDEX["c23_left"]],
        conicity=0.15, nominal_radius=0.46, half_contact_distance=0.75,
        semi_wheelbase=description.wheelsets[0].x, lateral_stiffness=2.0 * ky,
        yaw_stiffness=2.0 * kx * b**2, curvature=1.0 / radius,
        wheelset_mass=description.wheelsets[0].mass, frame_mass=description.bodies[0].mass,
        unbalanced_acceleration=a_u,
    )  # fmt: skip
    for k, name in enumerate(("wheelset_1", "wheelset_2")):
        y = q[bogie.index(name, "lateral")]
        psi = q[bogie.index(name, "yaw")]
        assert y == pytest.approx(theory.wheelset_lateral[k], rel=0.01)
        assert psi == pytest.approx(theory.wheelset_yaw[k], rel=0.01)
    assert q[bogie.index("bogie_frame", "yaw")] == pytest.approx(theory.frame_yaw, rel=0.01)


@pytest.fixture(scope="module")
def coach_on_a_curve():
    table = conical_table(0.15, nominal_radius=0.46, half_contact_distance=0.75, contact_angle=0.02)
    track = TrackGeometry(
        (Tangent(40.0), Transition(80.0), Curve(400.0, 1200.0, "right", 0.15),
         Transition(80.0), Tangent(40.0))
    )  # fmt: skip
    return tfr_vehicle(manchester_coach(creep_model="kalker_linear"), track, tables=table), track


@pytest.mark.parametrize("excess", [0.0, 8.0])
def test_the_rails_carry_the_coach_s_unbalanced_lateral_force(coach_on_a_curve, excess):
    coach, track = coach_on_a_curve
    middle = 320.0
    speed = _balance_speed(track, middle) + excess
    q = coach.steady_state(speed, middle)
    state = coach.initial_state(middle)
    state[: coach.n_dof] = q
    total_y = sum(c.track_lateral_force for c in coach.contacts(state, speed))
    frame = track.frame(middle)
    a_u = float(unbalanced_acceleration(speed, frame.curvature, frame.cant_angle))
    weight = coach.total_mass * GRAVITY
    each = [abs(c.track_lateral_force) for c in coach.contacts(state, speed)]
    # Each wheelset's Y is in its own track frame; the frames of the end wheelsets are
    # turned by kappa L (L = 21.56 m between them) to each other, so the sum of the Y
    # balances the body forces up to terms of order Y (kappa L)^2 / 2.
    spread = (21.56 / 1200.0) ** 2
    if excess == 0.0:
        assert abs(total_y) < sum(each) * spread
        assert abs(total_y) < 1e-4 * weight
        # The car body hangs inside the chord between its bogie centres, kappa a^2 / 2
        # from the line of the frames (a = 9.5 m): towards the centre of a right curve.
        frames = [q[coach.index(f"bogie_{k}_frame", "lateral")] for k in (1, 2)]
        body_y = q[coach.index("car_body", "lateral")] - np.mean(frames)
        assert body_y == pytest.approx(-(9.5**2) / (2.0 * 1200.0), rel=0.01)
    else:
        # V^2/R - g h/s ~ 0.5 m/s^2 towards the centre of this right-hand curve
        assert a_u < -0.3
        assert abs(total_y - coach.total_mass * a_u) < sum(each) * spread


def test_bad_input_names_the_field():
    coach = manchester_coach()
    with pytest.raises(ParameterError, match="tables"):
        tfr_vehicle(coach, tables={"wheelset_9": conical_table(0.1)})
    with pytest.raises(ParameterError, match="track_lateral"):
        tfr_vehicle(coach, tables=conical_table(0.1), track_lateral=3.0)
    with pytest.raises(ParameterError, match="table_shift_limit"):
        tfr_vehicle(coach, table_shift_limit=-0.01)
    short = TrackGeometry.straight(10.0)
    vehicle = tfr_vehicle(coach, short, tables=conical_table(0.1))
    with pytest.raises(ParameterError, match="off the track"):
        vehicle.rhs(0.0, vehicle.initial_state(0.0), SpeedProfile(10.0))


def test_bump_stop_limited_damper_and_anti_roll_bar_act_as_their_laws():
    weight = 2000.0 * GRAVITY
    wheelset = vd.Wheelset("wheelset", 1200.0, (720.0, 112.0, 720.0))
    box = vd.Body("box", 2000.0, (800.0, 900.0, 1000.0), (0.0, 0.0, 0.5))
    elements = (
        vd.SpringDamper("carrier", "wheelset", "box", "z", 1e6, 0.0, (0, 0, 0), (0, 0, -0.5),
                        preload=weight),
        vd.BumpStop("stop", "wheelset", "box", "y", 0.01, 1e6, (0, 0, 0), (0, 0, -0.5)),
        vd.Damper("yaw_damper", "wheelset", "box", "y", 1e4, 100.0, (0, 0, 0), (0, 0, -0.5)),
        vd.AntiRollBar("bar", "wheelset", "box", 5e5),
    )  # fmt: skip
    description = vd.VehicleDescription("box", (wheelset,), (box,), suspension=elements)
    model = tfr_vehicle(description, tables=conical_table(0.1))
    assert np.allclose(model.initial_state(), 0.0)  # the preload carries the weight
    assert model.wheel_loads["wheelset"] == pytest.approx(0.5 * (1200.0 + 2000.0) * GRAVITY)
    n = model.n_dof
    state = model.initial_state()
    state[model.index("box", "lateral")] = 0.025  # 15 mm into the stop
    state[n + model.index("box", "lateral")] = 1.0  # the damper saturates at 100 N
    state[model.index("box", "roll")] = 0.01
    q, qd = state[:n], state[n : 2 * n]
    u, ud, _ = model.full_displacements(q, qd, np.zeros(1))
    forces, moments, _ = model._suspension_loads(u, ud, 0.0, 10.0)
    box_frame = 1
    stop = -1e6 * (0.025 + 0.5 * 0.01 - 0.01)  # the box's point 0.5 m below moves by h phi
    damper = -100.0 * np.tanh(1e4 * 1.0 / 100.0)
    assert forces[box_frame, 1] == pytest.approx(stop + damper)
    assert forces[0, 1] == pytest.approx(-(stop + damper))
    # roll moment on the box: the bar, the lateral forces 0.5 m below the centre of mass
    # and the preload at the rolled point (m g h phi, the inverted pendulum)
    expected = -5e5 * 0.01 + 0.5 * (stop + damper) + weight * 0.5 * 0.01
    assert moments[box_frame, 0] == pytest.approx(expected)


@pytest.mark.parametrize("law", [KalkerLinear(), PolachFast()], ids=["kalker", "polach"])
def test_the_compiled_right_hand_side_is_the_python_one(law):
    table = conical_table(0.15, nominal_radius=0.46, half_contact_distance=0.75, contact_angle=0.03)
    track = _curve_track(radius=1200.0, cant=0.15, hand="right")
    coach = tfr_vehicle(manchester_coach(), track, tables=table, creep=law)
    assert coach.compiled()
    state = coach.initial_state(100.0)  # in the entry transition: every frame term at work
    state[: 2 * coach.n_dof] += np.random.default_rng(1).normal(size=2 * coach.n_dof) * 1e-3
    speed = SpeedProfile(40.0)
    python = coach.rhs(0.0, state, speed)
    compiled = coach.fast_rhs(speed)(0.0, state)
    assert np.max(np.abs(compiled - python)) < 1e-12 * np.max(np.abs(python))


def test_the_coach_hunts_at_its_linear_eigenvalue_and_stops_cleanly_at_the_flange():
    from raildyn.results import metrics
    from raildyn.tfr.run import simulate_vehicle

    table = conical_table(0.1833, nominal_radius=0.46, half_contact_distance=0.7537)
    coach = tfr_vehicle(manchester_coach(creep_model="kalker_linear"), tables=table)
    speed = 85.0  # above the linear critical speed (74.6 m/s on this stand-in)
    modes = linear.modes(coach, speed)
    hunting = modes.hunting()
    x0 = coach.initial_state()
    x0[0] = 1e-4
    run = simulate_vehicle(coach, speed, 3.0, initial=x0, output_step=0.002, rtol=1e-8,
                           atol=1e-12)  # fmt: skip
    y = run.coordinate("wheelset_1", "lateral")
    late = (run.time > 1.0) & (np.abs(y) < 0.006)  # the hunting mode alone, still linear
    assert metrics.wavelength(run.distance[late], y[late]) == pytest.approx(
        modes.wavelength[hunting], rel=0.005
    )
    assert metrics.growth_rate(run.time[late], y[late]) == pytest.approx(
        modes.eigenvalues[hunting].real, rel=0.03
    )
    # the growing oscillation reaches the end of the table (9.5 mm): the run stops there
    assert run.failure is not None and 1.5 < run.failure.time < 3.0
    assert "contact table" in run.failure.cause
    assert np.max(np.abs(run.lateral_shift)) < 0.0095 + 1e-9
