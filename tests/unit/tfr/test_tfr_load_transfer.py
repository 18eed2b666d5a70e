"""Wheel load transfer in the generic TFR vehicle (issue 10, item 6).

Each wheelset's wheel loads come from its quasi-static vertical and roll equilibrium
(:meth:`raildyn.tfr.vehicle.TFRVehicle.wheelset_support`):

* their sum carries the weight and centrifugal force normal to the canted track plane,
  ``m g cos phi + m V^2 / R sin phi`` (exactly for bodies sharing one track frame; for the
  coach up to the turn of the bodies' frames about the vertical);
* their difference balances the overturning moment ``sum m a_u h`` (centre-of-mass
  heights above the rail), the axle's gyroscopic moment ``I_wy Omega V / R`` and the
  inverted-pendulum moment of the rolled frame ``m_b g h phi_b``;
* on tangent track a rolled frame makes them oscillate at its roll mode about the static
  loads, their sum staying the weight.
"""

from __future__ import annotations

import numpy as np
import pytest

from raildyn.conventions import GRAVITY
from raildyn.tfr import suspension as sus
from raildyn.tfr.creep_laws import KalkerLinear
from raildyn.tfr.run import simulate_vehicle
from raildyn.tfr.speed import SpeedProfile
from raildyn.tfr.tables import conical_table
from raildyn.tfr.track_frames import unbalanced_acceleration
from raildyn.tfr.vehicle import newton, tfr_vehicle
from raildyn.track.alignment import Curve, Tangent, Transition
from raildyn.track.geometry import TrackGeometry
from raildyn.vehicle import description as vd
from raildyn.vehicle import manchester_coach
from raildyn.vehicle.templates import AxisSpring, SuspensionStage, suspension_stage

RADIUS = 1200.0
CANT = 0.15
MIDDLE = 230.0
FRAME_HEIGHT = 0.14
FRAME_MASS = 5000.0


def _track() -> TrackGeometry:
    return TrackGeometry(
        (Tangent(30.0), Transition(100.0), Curve(200.0, RADIUS, "right", CANT),
         Transition(100.0), Tangent(100.0))
    )  # fmt: skip


def _table(radius=0.46):
    return conical_table(0.15, nominal_radius=radius, half_contact_distance=0.75,
                         contact_angle=0.03)  # fmt: skip


def _bogie(track=None):
    """A wheelset of the coach under a frame of 5 t whose centre of mass is ``h`` = 0.14 m
    above the axle, on the coach's primary springs at +-1 m (the axle's height); pitch
    locked. Both bodies share one track frame."""
    coach = manchester_coach(creep_model="kalker_linear")
    primary = SuspensionStage(
        AxisSpring(31.391e6, 15e3), AxisSpring(3.884e6, 2e3), AxisSpring(1.22e6, 4e3),
        half_spacing=1.0, body_height=0.0, other_height=-FRAME_HEIGHT,
    )  # fmt: skip
    elements = suspension_stage("primary", "wheelset", "frame", primary,
                                vertical_load=FRAME_MASS * GRAVITY)  # fmt: skip
    description = vd.VehicleDescription(
        "wheelset under a frame",
        (vd.Wheelset("wheelset", 1813.0, (1120.0, 112.0, 1120.0)),),
        (vd.Body("frame", FRAME_MASS, (1722.0, 1476.0, 3067.0), (0.0, 0.0, FRAME_HEIGHT)),),
        coach.track,
        (vd.RotationLock("frame.pitch", "frame", "pitch"),),
        tuple(elements),
    ).check()
    return tfr_vehicle(description, track, tables=_table(), creep=KalkerLinear())


def _equilibrium(vehicle, speed, distance):
    """State of equilibrium at ``speed``: steady running (``V > 0``) or, at rest, the
    bodies in equilibrium on the wheelsets held centred (no creep at ``V = 0``)."""
    state = vehicle.initial_state(distance)
    n = vehicle.n_dof
    if speed > 0.0:
        state[:n] = vehicle.steady_state(speed, distance)
        return state
    free = [b.first + j for b in vehicle.bodies if not b.is_wheelset for j in range(len(b.dof))]

    def residual(x):
        state[free] = x
        acc, _ = vehicle.accelerations(state, 0.0, with_contact=False)
        return acc[free] * vehicle._inertias()[free] / (vehicle.total_mass * GRAVITY)

    state[free] = newton(residual, state[free], "equilibrium at rest")
    return state


def _normal_load(vehicle, track, speed):
    frame = track.frame(MIDDLE)
    radius = 1.0 / abs(frame.curvature)
    phi = abs(frame.cant_angle)
    return vehicle.total_mass * (GRAVITY * np.cos(phi) + speed**2 / radius * np.sin(phi))


def _speeds(track):
    frame = track.frame(MIDDLE)
    balance = float(np.sqrt(GRAVITY * np.tan(abs(frame.cant_angle)) / abs(frame.curvature)))
    return (0.0, balance, balance + 6.0)


def _static_element_forces(vehicle, state):
    """``(u, poses, axial, axes, forces)``: the frames' displacements, the track frames at
    the state's distance, the axial elements, their axes and their forces without damping
    (N) at ``state``."""
    n = vehicle.n_dof
    q, s = state[:n], float(state[2 * n])
    u, _, _ = vehicle.full_displacements(q, state[n : 2 * n], vehicle._shifts(q, s))
    poses = vehicle.frames.at(s)
    axial = vehicle.axial
    ri0, rj0, axis0 = sus._positions(axial, vehicle.centres, u, poses)
    delta = np.einsum("na,na->n", axis0, rj0 - ri0) - vehicle._design["delta0"]
    return u, poses, axial, axis0, sus.axial_forces(axial, delta, np.zeros_like(delta))


def _element_turn(vehicle, state):
    """``sum_e f_e ((R_j^T R_i a)_z - a_z)`` (N): the normal components the suspension
    forces gain or lose between bodies whose track frames are turned about the vertical
    (the frames at different distances on a canted curve)."""
    _, poses, axial, axis0, force = _static_element_forces(vehicle, state)
    on_j = np.einsum("nba,nb->na", poses.rotation[axial.frame_j], force[:, None] * axis0)
    return float(np.sum(on_j[:, 2] - force * axial.axis[:, 2]))


@pytest.mark.parametrize("which", [0, 1, 2], ids=["at_rest", "balance", "above"])
def test_the_wheel_loads_carry_the_load_normal_to_the_track_plane(which):
    track = _track()
    bogie = _bogie(track)
    speed = _speeds(track)[which]
    state = _equilibrium(bogie, speed, MIDDLE)
    total = bogie.vertical_loads(state, speed).sum()
    expected = _normal_load(bogie, track, speed)
    assert abs(total - expected) < 1e-9 * expected
    if speed > 0.0:  # the split wheel loads add up to the same
        loads = np.array([c.vertical_load for c in bogie.contacts(state, speed)])
        assert abs(loads.sum() - expected) < 1e-9 * expected


@pytest.mark.parametrize("which", [0, 1, 2], ids=["at_rest", "balance", "above"])
def test_the_coach_s_wheel_loads_carry_its_load_normal_to_the_track_plane(which):
    track = _track()
    coach = tfr_vehicle(manchester_coach(creep_model="kalker_linear"), track,
                        tables=_table())  # fmt: skip
    speed = _speeds(track)[which]
    state = _equilibrium(coach, speed, MIDDLE)
    total = coach.vertical_loads(state, speed).sum()
    expected = _normal_load(coach, track, speed)
    # The coach's frames are turned about the vertical by kappa x (up to 9.5 m between the
    # body and a bogie): a force along a of one frame has in the other the normal
    # component (R_j^T R_i a)_z, e.g. 1 - sin^2(phi) (kappa x)^2 / 2 of a vertical spring's
    # and -sin(phi) kappa x of a longitudinal one's; measured 0.25 to 0.6 N, that turn is
    # the whole difference.
    turn = _element_turn(coach, state)
    assert 0.0 < abs(turn) < 2e-6 * expected
    assert abs(total - (expected - turn)) < 1e-9 * expected


@pytest.mark.parametrize("excess", [0.0, 6.0])
def test_the_load_difference_balances_the_overturning_moment(excess):
    track = _track()
    bogie = _bogie(track)
    speed = _speeds(track)[1] + excess
    state = _equilibrium(bogie, speed, MIDDLE)
    (contact,) = bogie.contacts(state, speed)
    r0 = bogie.tables["wheelset"].nominal_radius
    right, left = contact.vertical_load  # the outer wheel is the left in a right curve
    frame = track.frame(MIDDLE)
    a_u = float(unbalanced_acceleration(speed, frame.curvature, frame.cant_angle))
    wheelset, body = bogie.bodies
    # sum m a_u h over the bodies (centres of mass r0 and r0 + h above the rail), outwards
    overturning = -a_u * (wheelset.mass * r0 + body.mass * (r0 + FRAME_HEIGHT))
    # the spinning axle turning at V / R with the track (positive: loads the outer wheel)
    gyroscopic = wheelset.inertia[1] * (speed / r0) * speed / RADIUS
    # the springs' preload (the frame's weight m_b g on level track) acts at the frame's
    # rolled points, h phi sideways: the inverted pendulum
    phi = state[bogie.index("frame", "roll")]
    pendulum = -body.mass * GRAVITY * FRAME_HEIGHT * phi
    b = 0.75
    expected = overturning + gyroscopic + pendulum
    assert (left - right) * b == pytest.approx(expected, rel=1e-5, abs=1e-3)
    if excess > 0.0:  # the frame's small roll changes the balance by under 2 %
        assert abs(pendulum) < 0.02 * expected


def test_at_rest_on_straight_track_the_loads_are_the_static_ones():
    coach = tfr_vehicle(manchester_coach(creep_model="kalker_linear"), tables=_table())
    fixed = tfr_vehicle(manchester_coach(creep_model="kalker_linear"), tables=_table(),
                        load_transfer=False)  # fmt: skip
    state = coach.initial_state()
    speed = 30.0
    for c, w in zip(coach.contacts(state, speed), coach.wheelsets, strict=True):
        static = coach.wheel_loads[w.name]
        assert np.all(np.abs(c.vertical_load - static) < 1e-12 * static)
    for c, w in zip(fixed.contacts(state, speed), fixed.wheelsets, strict=True):
        assert np.all(c.vertical_load == fixed.wheel_loads[w.name])
    profile = SpeedProfile(speed)
    transfer, static = coach.fast_rhs(profile)(0.0, state), fixed.fast_rhs(profile)(0.0, state)
    assert np.max(np.abs(transfer - static)) < 1e-12 * np.max(np.abs(static)) + 1e-12


def test_a_rolling_frame_on_tangent_track_moves_the_loads_at_its_roll_mode():
    bogie = _bogie()
    speed = 20.0
    n = bogie.n_dof
    values, vectors = np.linalg.eig(bogie.state_matrix(speed))
    roll = bogie.index("frame", "roll")
    share = np.abs(vectors[roll]) / np.linalg.norm(vectors[:n], axis=0)
    k = np.argmax(np.where(values.imag > 0.0, share, 0.0))  # the frame's roll mode
    frequency = values[k].imag / (2.0 * np.pi)
    assert share[k] > 0.9 and 4.0 < frequency < 8.0
    # Start on that mode alone: 5 mrad of frame roll (its coupled lateral motion with it).
    mode = vectors[:, k] / vectors[roll, k]
    x0 = bogie.initial_state()
    x0[: 2 * n] += 0.005 * mode.real
    run = simulate_vehicle(bogie, speed, 1.0, initial=x0, output_step=0.001, rtol=1e-10,
                           atol=1e-13)  # fmt: skip
    assert run.failure is None
    loads = run.wheel_load[:, 0, :]
    weight = bogie.total_mass * GRAVITY
    # the sum stays the weight: the roll mode does not move the frame vertically
    assert np.max(np.abs(loads.sum(axis=1) - weight)) < 1e-6 * weight
    # the difference oscillates at the mode's damped frequency: the springs' roll moment
    # 2 k_z b^2 (phi_b - phi_w) over the contact arms
    difference = loads[:, 1] - loads[:, 0]
    assert np.max(np.abs(difference)) > 0.1 * 2.0 * 1.22e6 * 0.005 / (2.0 * 0.75)
    signs = np.signbit(difference)
    crossings = run.time[1:][signs[1:] != signs[:-1]]
    measured = (crossings.size - 1) / (2.0 * (crossings[-1] - crossings[0]))
    assert measured == pytest.approx(frequency, rel=0.01)


def _element_couples(vehicle, state) -> float:
    """Roll moment (N m) of the suspension elements' force pairs: each element pushes its
    two bodies with opposite forces along ``a`` at points that need not lie on one line
    along ``a`` (the varying force at the design points, the preload at the rotated ones),
    so the pair is a couple that no body carries. The coach's secondary lateral springs,
    between the frame at 0.525 m and the body at 1.15 m, give most of it."""
    u, _, axial, _, force = _static_element_forces(vehicle, state)
    i, j = axial.frame_i, axial.frame_j
    lever = vehicle.centres[j] + axial.point_j - vehicle.centres[i] - axial.point_i
    turned = np.cross(u[j, 3:], axial.point_j) - np.cross(u[i, 3:], axial.point_i)
    a = axial.axis
    return float(
        np.sum(force * (lever[:, 1] * a[:, 2] - lever[:, 2] * a[:, 1]))
        + np.sum(axial.preload * (turned[:, 1] * a[:, 2] - turned[:, 2] * a[:, 1]))
    )


@pytest.mark.parametrize("excess", [0.0, 5.6])
def test_the_coach_s_load_difference_balances_its_overturning_moment(excess):
    track = _track()
    coach = tfr_vehicle(manchester_coach(creep_model="kalker_linear"), track, tables=_table())
    speed = _speeds(track)[1] + excess
    state = _equilibrium(coach, speed, MIDDLE)
    loads = np.array([c.vertical_load for c in coach.contacts(state, speed)])
    moment = np.sum(loads[:, 1] - loads[:, 0]) * 0.75  # outer (left) minus inner, b = 0.75 m
    frame = track.frame(MIDDLE)
    a_u = float(unbalanced_acceleration(speed, frame.curvature, frame.cant_angle))
    r0 = 0.46
    heights = [r0 if b.is_wheelset else r0 + b.centre[2] for b in coach.bodies]
    overturning = -a_u * sum(b.mass * h for b, h in zip(coach.bodies, heights, strict=True))
    gyroscopic = sum(w.inertia[1] * (speed / r0) * speed / RADIUS for w in coach.wheelsets)
    couples = _element_couples(coach, state)
    expected = overturning + gyroscopic - couples
    # The bodies' frames, turned and offset by kappa x to each other (x up to L = 10.78 m,
    # the end wheelsets), leave terms of order W b (kappa L)^2 = 26 N m (measured 5 N m).
    length = max(abs(w.offset) for w in coach.wheelsets)
    bound = coach.total_mass * GRAVITY * 0.75 * (length / RADIUS) ** 2
    assert moment == pytest.approx(expected, abs=bound)
    if excess > 0.0:  # the springs' couples are not small: 6.9 kN m of the 22.1 kN m
        assert 0.2 * overturning < couples < 0.4 * overturning
