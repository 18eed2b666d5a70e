"""The elastic (flange) contact on curved, canted track.

The reference wheelset (reference profiles and track, rails as ground) in flange
contact, its state laid out in the track frame at a station of a track geometry
(:func:`raildyn.railway.wheel_rail.static_contact` at a lateral shift past the rigid
jump to the flange, 9.48 mm, so that the treads are the constraints' exact contacts and
the left flange overlaps; velocities along the track, spin and the curve's yaw rate):

* compiled engine and Python reference path agree to 1e-10 on a canted curve with gauge
  widening;
* (a) a curve of very large radius gives the tangent's contact forces to ``O(1/R)``:
  the differences fall tenfold from ``R = 1e4`` to ``1e5`` m;
* (c) the same track-relative state at two stations of a canted curve 30 degrees of
  heading apart gives the same contact forces in the track frame (the rotated problem);
* (b) quasi-static on a canted curve: the wheelset pushed onto its flange by a steady
  force, no friction: force and moment equilibrium of the tread (multipliers) and
  flange (elastic) contacts with the applied load to 1e-6, and the flange force against
  the statics' closed form in the canted track plane, as the tangent case of
  ``test_flange_quasi_static.py``;
* the element refuses only a graded track, naming the field.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from raildyn.contact.creep import creep_model as make_creep_model
from raildyn.contact.normal import Material
from raildyn.conventions import GRAVITY
from raildyn.errors import ParameterError
from raildyn.integrate.initial import static_equilibrium
from raildyn.multibody.bodies import RigidBody
from raildyn.multibody.forces import Gravity, PointForce
from raildyn.multibody.rotations import g_matrix, rotation_matrix
from raildyn.multibody.system import MultibodySystem
from raildyn.railway.contact_forces import WheelRailCreepForces
from raildyn.railway.engine import CompiledSystem, compile_system
from raildyn.railway.flange_contact import ELASTIC_FIELDS, ElasticWheelRailContact
from raildyn.railway.reference_case import (
    REFERENCE_NOMINAL_RADIUS,
    reference_track,
    reference_wheelset_profiles,
)
from raildyn.railway.wheel_rail import WheelRailConstraint, static_contact, wheelset_contacts
from raildyn.track import Curve, Gradient, Tangent, TrackGeometry

MASS = 1200.0
"""Wheelset mass (kg), as in the reference case."""
SHIFT = 0.0095
"""Lateral shift (m) in the track frame, plus half the gauge widening: just past the rigid
jump to the flange (9.475 mm; the flange's overlap grows about 1 mm per mm beyond it)."""
YAW = 0.003
"""Yaw (rad) relative to the track."""
SPEED = 20.0
"""Forward speed (m/s) along the track."""
LATERAL_SPEED = 0.02
"""Lateral speed (m/s) towards the left rail: the flange closing in."""
STATION = 60.0
"""Station (m) of the wheelset."""
RELATIVE = 1e-10
FRAME_FREE = [f for f in ELASTIC_FIELDS if f not in ("x", "y", "z")]
"""The element's output columns that do not depend on the inertial frame."""


def _seated_wheelset(geometry, station):
    """``(wheelset, constraints, contacts)``: the reference wheelset in its static contact
    at ``station`` (m) on ``geometry`` (``None``: straight along x)."""
    contacts = wheelset_contacts(
        reference_wheelset_profiles(), reference_track(), geometry=geometry
    )
    q0, s0 = static_contact(contacts, 0.0, longitudinal_position=station)
    wheelset = RigidBody("wheelset", MASS, [720.0, 112.0, 720.0],
                         initial_position=q0[0:3], initial_orientation=q0[3:7])  # fmt: skip
    constraints = tuple(
        WheelRailConstraint(c, wheelset, None, initial_parameters=s0[4 * k : 4 * k + 4],
                            name=f"{c.side.label}_contact")
        for k, c in enumerate(contacts)
    )  # fmt: skip
    return wheelset, constraints, contacts


def _model(geometry, creep=True, compiled=True):
    """The wheelset on ``geometry`` (``None``: straight along x): system, contacts."""
    wheelset, constraints, contacts = _seated_wheelset(geometry, STATION)
    system = MultibodySystem([wheelset], constraints, [Gravity(wheelset)])
    creep_forces = None
    if creep:
        creep_forces = WheelRailCreepForces(
            system, constraints, make_creep_model("kalker_linear"), None, Material()
        )
        system.add_state_force(creep_forces, uses_multipliers=True)
    element = ElasticWheelRailContact(system, constraints, creep_forces)
    system.add_state_force(element)
    system.finalize()
    if compiled:
        compile_system(system)
    return system, contacts, element


def _frame(geometry, station):
    """``(A_t, curvature, P)`` at ``station`` (straight along x without geometry)."""
    if geometry is None:
        return np.eye(3), 0.0, np.array([station, 0.0, 0.0])
    frame = geometry.frame(station)
    return frame.rotation, frame.curvature, frame.position


def _state(system, contacts, geometry, station):
    """The flanging state at ``station`` (module docstring), packed."""
    rotation, curvature, _ = _frame(geometry, station)
    widening = 0.0 if geometry is None else geometry.frame(station).gauge_widening
    shift = SHIFT + 0.5 * widening
    q_w, surface = static_contact(contacts, shift, yaw=YAW, longitudinal_position=station)
    qd = np.zeros(7)
    qd[0:3] = rotation @ [SPEED, LATERAL_SPEED, 0.0]
    omega = rotation_matrix(q_w[3:7]) @ [0.0, SPEED / REFERENCE_NOMINAL_RADIUS, 0.0]
    omega = omega + np.array([0.0, 0.0, SPEED * curvature])  # turning with the track
    qd[3:7] = 0.5 * g_matrix(q_w[3:7]).T @ omega
    return system.pack(q_w, surface, qd, np.zeros(system.n_s))


def _track_values(system, geometry, station, y):
    """The element's outputs at ``y``: frame-free columns and the points in the track frame."""
    out = system.evaluator.elastic_outputs(0.0, y)
    rotation, _, position = _frame(geometry, station)
    points = np.column_stack((out["x"], out["y"], out["z"])) - position
    local = points @ rotation  # rows: A_t^T (p - P)
    values = np.column_stack([out[f] for f in FRAME_FREE])
    return values, local, out


def _canted():
    curve = Curve(700.0, 400.0, "left", cant=0.12, gauge_widening=0.01)
    return TrackGeometry((Tangent(10.0), curve))


# --------------------------------------------------------------------------- compiled
def test_compiled_equals_python_on_a_canted_curve():
    geometry = _canted()
    system, contacts, element = _model(geometry)
    evaluator = system.evaluator
    assert isinstance(evaluator, CompiledSystem)
    y = _state(system, contacts, geometry, STATION)
    compiled = evaluator.rhs(0.0, y)
    values = evaluator.elastic_values.copy()
    assert values[1, 0] > 1e3 and values[0, 0] == 0.0  # the left flange only
    system.evaluator = None
    try:
        python = system.rhs(0.0, y)
        reference = element.values.copy()
    finally:
        system.evaluator = evaluator
    scale = np.abs(reference).max(axis=0) + 1e-300
    assert np.max(np.abs(values - reference) / scale) < RELATIVE
    assert np.max(np.abs(compiled - python)) < RELATIVE * np.max(np.abs(python))


# --------------------------------------------------------------------------- (a), (c)
def test_large_radius_curve_gives_the_tangent_forces_to_order_one_over_r():
    system, contacts, _ = _model(None)
    tangent, tangent_points, out = _track_values(
        system, None, STATION, _state(system, contacts, None, STATION)
    )
    assert out["normal_force"][1] > 1e3
    scale = np.abs(tangent).max(axis=0) + 1e-300
    differences = []
    for radius in (1e4, 1e5):
        geometry = TrackGeometry((Curve(200.0, radius, "left"),))
        system, contacts, _ = _model(geometry)
        y = _state(system, contacts, geometry, STATION)
        curved, points, _ = _track_values(system, geometry, STATION, y)
        differences.append(np.max(np.abs(curved - tangent) / scale))
        assert np.max(np.abs(points[1] - tangent_points[1])) < 1e-6 * 1e4 / radius  # the flange
    # the largest: xi_x, by the inner rail's shorter path (kappa l0 = 7.5e-6 against the
    # tangent's 0.0275 at R = 1e5 m); the normal force only through the pose's O(1/R)
    assert differences[1] < 1e-3
    assert 9.0 < differences[0] / differences[1] < 11.0  # O(1/R)


def test_rotated_problem_gives_the_same_forces_in_the_track_frame():
    """Two stations of the canted curve, 30 degrees of heading apart."""
    geometry = _canted()
    system, contacts, _ = _model(geometry)
    second = STATION + 400.0 * math.pi / 6.0
    headings = [geometry.frame(s).heading for s in (STATION, second)]
    assert headings[1] - headings[0] == pytest.approx(math.pi / 6.0, rel=1e-9)
    first, first_points, out = _track_values(
        system, geometry, STATION, _state(system, contacts, geometry, STATION)
    )
    assert out["normal_force"][1] > 1e3 and abs(out["fy"][1]) > 1.0
    turned, turned_points, _ = _track_values(
        system, geometry, second, _state(system, contacts, geometry, second)
    )
    scale = np.abs(first).max(axis=0) + 1e-300
    assert np.max(np.abs(turned - first) / scale) < 1e-8
    assert np.max(np.abs(turned_points[1] - first_points[1])) < 1e-10  # the flange point


# --------------------------------------------------------------------------- (b)
AXLE_LOAD = 100e3
"""Vertical load (N) on the axle at its centre, downwards."""
RADIUS = 300.0
"""Radius (m) of the right-hand canted curve of the quasi-static test."""
CANT = 0.15
"""Its cant (m): the outer, left, rail raised."""
FIXED_POSED = (0, 1, 5, 6)  # x, y, pitch (e2), yaw (e3): the pose is then the constraints'
FIXED_FREE = (0, 5, 6)  # x and pitch neutral (rolling), x and yaw balanced by symmetry
QS_RELATIVE = 1e-6


def _full_turn():
    """The right-hand curve and the station where its heading is -2 pi: the track frame
    there is the cant's roll about x alone, the inertial coordinates those of the tangent
    test (pitch and yaw fixed), and the wheelset symmetric about the radial plane."""
    curve = Curve(2100.0, RADIUS, "right", cant=CANT)
    geometry = TrackGeometry((Tangent(10.0), curve))
    station = brentq(lambda s: geometry.frame(s).heading + 2.0 * math.pi, 1500.0, 2100.0,
                     xtol=1e-12)  # fmt: skip
    return geometry, station


def _pushed(lateral):
    geometry, station = _full_turn()
    wheelset, constraints, contacts = _seated_wheelset(geometry, station)
    force = np.array([0.0, lateral, -AXLE_LOAD])  # horizontal push towards the outer rail
    applied = PointForce(wheelset, [0.0, 0.0, 0.0], force, name="push")
    system = MultibodySystem([wheelset], constraints, [Gravity(wheelset), applied])
    element = ElasticWheelRailContact(system, constraints)  # no creep forces: no friction
    system.add_state_force(element)
    system.finalize()
    return system, constraints, contacts, element, force, geometry, station


def _posed(system, contacts, station, shift):
    q, s = static_contact(contacts, shift, longitudinal_position=station)
    return static_equilibrium(system, q, s, fixed=FIXED_POSED, tolerance=1e-11)


def _equilibrium(system, contacts, station, start=0.009, step=1e-4):
    """Continuation in the shift, then Newton with ``y`` free (as the tangent test)."""
    low = start

    def unbalanced(shift):
        return _posed(system, contacts, station, shift)["force_residual"][1]

    assert unbalanced(low) > 0.0
    high = low + step
    while unbalanced(high) > 0.0:
        low, high = high, high + step
        assert high < 0.012, "no balance before the flange tip"
    shift = brentq(unbalanced, low, high, xtol=1e-10, rtol=1e-14)
    posed = _posed(system, contacts, station, shift)
    return static_equilibrium(system, posed["q"], posed["s"], fixed=FIXED_FREE, tolerance=1e-11)


@pytest.fixture(scope="module", params=[40e3, 60e3], ids=["40kN", "60kN"])
def pushed(request):
    system, constraints, contacts, element, force, geometry, station = _pushed(request.param)
    result = _equilibrium(system, contacts, station)
    q, s = result["q"], result["s"]
    system.assemble(0.0, q, s, np.zeros(system.n_q), np.zeros(system.n_s))  # element values
    rotation = geometry.frame(geometry.locate(q[0:3], guess=station)[0]).rotation
    return system, constraints, element, force, result, rotation


def _contact_forces(pushed):
    """``[(point, force on the wheelset)]``: right tread, left tread, left flange."""
    system, constraints, element, _, result, rotation = pushed
    q, s, lam = result["q"], result["s"], result["multipliers"]
    by_constraint = system.multipliers_by_constraint(lam)
    forces = []
    for constraint in constraints:
        local_q = q[system.coordinate_slice(constraint.bodies[0])]
        kin = constraint.kinematics(local_q, s[system.surface_slice(constraint)], np.zeros(7))
        multipliers = by_constraint[constraint.name]
        forces.append((np.asarray(kin.point), -multipliers[0:3], np.asarray(kin.normal)))
    flange = dict(zip(ELASTIC_FIELDS, element.values[1], strict=True))
    force = rotation @ [0.0, flange["force_y"], flange["force_z"]]  # no friction: along n
    angle = flange["contact_angle"]
    normal = rotation @ [0.0, -math.sin(angle), math.cos(angle)]  # sigma = +1, the left
    forces.append((np.array([flange["x"], flange["y"], flange["z"]]), force, normal))
    return forces


def test_canted_curve_wheelset_on_its_flange_in_equilibrium(pushed):
    system, _, element, force, result, rotation = pushed
    q = result["q"]
    assert np.max(np.abs(system.constraint_residual(q, result["s"]))) < 1e-12
    flange = element.values[1]
    assert flange[0] > 0.3 * abs(force[1])  # the flange takes a share of the push
    assert math.degrees(flange[12]) == pytest.approx(70.0, abs=0.5)
    assert element.values[0, 0] == 0.0
    assert abs(rotation[2, 1] - CANT / 1.5) < 1e-9  # the cant: sin(phi) = h / s
    centre = q[0:3]
    weight = np.array([0.0, 0.0, -MASS * GRAVITY])
    contacts = _contact_forces(pushed)
    total = force + weight + sum(f for _, f, _ in contacts)
    moment = sum(np.cross(p - centre, f) for p, f, _ in contacts)
    scale = max(np.linalg.norm(f) for _, f, _ in contacts)
    arm_scale = max(np.linalg.norm(np.cross(p - centre, f)) for p, f, _ in contacts)
    assert np.linalg.norm(total) < QS_RELATIVE * scale
    assert np.linalg.norm(moment) < QS_RELATIVE * arm_scale
    for _, f, n in contacts:  # frictionless: along the surface normal
        assert np.linalg.norm(f - (f @ n) * n) < QS_RELATIVE * np.linalg.norm(f)


def test_canted_curve_flange_force_is_the_statics_closed_form(pushed):
    """The three normal forces from the statics in the canted track's lateral-vertical
    plane (the tangent test's free-body diagram, rotated by the cant): the element's
    flange force and the treads' multipliers must match."""
    _, _, element, force, result, rotation = pushed
    centre = result["q"][0:3]
    contacts = _contact_forces(pushed)
    matrix = np.empty((3, 3))
    for k, (point, _, normal) in enumerate(contacts):
        n, arm = rotation.T @ normal, rotation.T @ (point - centre)
        assert abs(n[0]) < 1e-6  # in the cross-section
        matrix[:, k] = (n[1], n[2], arm[1] * n[2] - arm[2] * n[1])
    load = rotation.T @ (force + np.array([0.0, 0.0, -MASS * GRAVITY]))
    normals = np.linalg.solve(matrix, -np.array([load[1], load[2], 0.0]))
    assert normals[2] == pytest.approx(element.values[1, 0], rel=QS_RELATIVE)
    for k in range(2):
        _, f, n = contacts[k]
        assert normals[k] == pytest.approx(f @ n, rel=QS_RELATIVE)


# --------------------------------------------------------------------------- inputs
def test_graded_track_is_refused_naming_the_field():
    from raildyn.railway.vehicles.free_wheelset import free_wheelset

    geometry = TrackGeometry((Curve(length=200.0, radius=1000.0),),
                             vertical=(Gradient(200.0, 0.01),))  # fmt: skip
    with pytest.raises(ParameterError, match=r"geometry\.vertical"):
        free_wheelset(geometry=geometry, flange_contact=True, compiled=False)
