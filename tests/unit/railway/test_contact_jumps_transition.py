"""The merged-depth test of a contact jump in a cant ramp (the coach's tight-curve stop).

The elastic search, and the jump check's basin with it, takes the rail straight and
level in the track's cross-section at the wheelset's centre
(:mod:`raildyn.railway.flange_contact`); the constraint holds each wheel's point on the
rail exactly at its own station. A yawed wheel's centre lies ``l0 sin(psi)`` off that
section, and in a cant ramp (cant gradient ``dphi/ds``) its rail is there ``l0 sin(psi)
h dphi/ds`` higher or lower than in the section (``h ~ l0`` the rail's distance from the
centre line). In the search's geometry the constrained point then lies that far from
the rail, although the constraint holds it at gap 0. The merged-depth margin used to
measure the basin's lowest sample against gap 0. In the coach's 40 m ramp of 50 mm at
psi = 2.3 mrad that is 1.0 um, which the margin read as a merged basin
(``MERGE_DEPTH``): a ``ContactJumpError`` at 1.16 s, with nothing to jump to.

The Manchester pair (S1002 / UIC60 1:40, back-to-back 1.360 m) is set on the same
ramp, centred, 9 m into the transition, yawed by ``psi`` relative to the track: in the
search's geometry the constrained point's own gap is the closed-form ramp error, and,
the depth read in that geometry, a proper basin keeps a negative margin.
"""

from __future__ import annotations

import numpy as np
import pytest

from raildyn.contact.layout import Track, WheelsetProfiles
from raildyn.integrate.projection import project_velocities_mass_weighted
from raildyn.multibody.bodies import RigidBody
from raildyn.multibody.forces import Gravity
from raildyn.multibody.system import MultibodySystem
from raildyn.profiles import library
from raildyn.railway.contact_jumps import MERGE_DEPTH, ContactJumpCheck, _merged_depths
from raildyn.railway.engine import compile_system
from raildyn.railway.flange_contact import ElasticWheelRailContact
from raildyn.railway.wheel_rail import WheelRailConstraint, static_contact, wheelset_contacts
from raildyn.track import Curve, Tangent, TrackGeometry, Transition

TANGENT = 20.0
"""Length (m) of the tangent before the transition."""
RAMP = 40.0
"""Transition length (m): cant 0 to 50 mm over it, as the coach's tight curve."""
CANT = 0.050
CANT_BASE = 1.5
STATION = TANGENT + 9.0
"""Station (m) of the wheelset: 9 m into the ramp, where the coach stopped."""


def _check(geometry, yaw):
    wheel, rail = library.get("MBench_S1002_v3"), library.get("MBench_UIC60_v3")
    profiles = WheelsetProfiles.from_back_to_back(wheel, back_to_back=1.360, nominal_radius=0.46)
    track = Track(rail, gauge=1.435, inclination=1.0 / 40.0)
    contacts = wheelset_contacts(profiles, track, geometry=geometry)
    q0, s0 = static_contact(contacts, 0.0, yaw=yaw, longitudinal_position=STATION)
    body = RigidBody("wheelset", 1200.0, [720.0, 112.0, 720.0],
                     initial_position=q0[0:3], initial_orientation=q0[3:7])  # fmt: skip
    constraints = tuple(
        WheelRailConstraint(
            c, body, None, initial_parameters=s0[4 * k : 4 * k + 4], name=f"{c.side.label}_contact"
        )
        for k, c in enumerate(contacts)
    )
    system = MultibodySystem([body], constraints, [Gravity(body)])
    element = ElasticWheelRailContact(system, constraints, damping=0.0)
    system.add_state_force(element)
    system.finalize()
    compile_system(system)
    qd, sd = project_velocities_mass_weighted(system, q0, s0, np.zeros(7), np.zeros(8))
    return ContactJumpCheck(system, element), system.pack(q0, s0, qd, sd)


@pytest.fixture(scope="module")
def geometry():
    curve = Curve(100.0, 250.0, "left", cant=CANT)
    return TrackGeometry((Tangent(TANGENT), Transition(RAMP), curve), cant_base=CANT_BASE)


def _search_gaps(check, y):
    """Per wheel: (the search geometry's gap at the constrained point, its basin's lowest
    sample), both vertical (m)."""
    ys = np.ascontiguousarray(y, dtype=float)[None, :]
    out = []
    for basin in check._basins:
        depth = _merged_depths(ys, *basin)[0]  # own gap - lowest sample
        gaps = basin[1][0]  # the work array the scan filled
        lowest = float(np.min(gaps[np.isfinite(gaps)]))
        out.append((lowest + depth, lowest))
    return out


L0 = 0.75
"""Half the distance (m) of the running points: a wheel centre's and its rail's lateral
distance from the centre line."""
R0 = 0.46
"""Rolling radius (m)."""


def _grade():
    """The rail's grade ``g = h dphi/ds`` (-) in the section's frame along the ramp."""
    return L0 * np.arcsin(CANT / CANT_BASE) / RAMP


def test_ramp_error_of_the_search_without_yaw_is_the_grade_drop(geometry):
    """At zero yaw the wheel centres lie on the section, but each rail is graded by ``g``
    there: the wheel touches it ``r0 g`` ahead, and over the level rail of the search it
    stands ``r0 (1 - cos g) ~ r0 g^2 / 2`` (90 nm) clear."""
    check, y = _check(geometry, 0.0)
    for own, _ in _search_gaps(check, y):
        assert own == pytest.approx(0.5 * R0 * _grade() ** 2, rel=0.05)
    assert np.all(check.margins(y) < -0.9)


@pytest.mark.parametrize("yaw", [-0.003, 0.003])
def test_ramp_error_of_the_search_is_l0_psi_g_and_no_jump(geometry, yaw):
    """Yawed, each wheel's centre lies ``l0 sin(psi)`` off the section, where its rail is
    ``l0 psi g`` (1.4 um) higher or lower: the size of the merged-depth threshold, read
    from gap 0 a false merge; read in the search's own geometry, a proper basin."""
    check, y = _check(geometry, yaw)
    zero = [own for own, _ in _search_gaps(*_check(geometry, 0.0))]
    predicted = L0 * abs(yaw) * _grade()
    for (own, lowest), base in zip(_search_gaps(check, y), zero, strict=True):
        assert abs(own - base) == pytest.approx(predicted, rel=0.05)
        assert abs(own) > MERGE_DEPTH  # the threshold's size: read from gap 0, a false merge
        assert own - lowest < 0.05 * MERGE_DEPTH  # one geometry: the point is its basin's bottom
    assert np.all(check.margins(y) < -0.9)  # centred, far from a fold: nothing is due


def test_on_a_tangent_or_a_constant_cant_the_search_holds_the_constraints_gap():
    """No ramp, no error: the yawed wheelset on a tangent and on the canted curve."""
    for elements in ((Tangent(200.0),), (Curve(200.0, 250.0, "left", cant=CANT),)):
        check, y = _check(TrackGeometry(elements, cant_base=CANT_BASE), 0.003)
        for own, _ in _search_gaps(check, y):
            assert abs(own) < 1e-3 * MERGE_DEPTH
