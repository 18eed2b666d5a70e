"""The contact constraint on the built-in profiles (S1002 / 60E1, the reference-case stand-ins)."""

import numpy as np
import pytest

from raildyn.contact.geometry import ContactGeometry
from raildyn.contact.layout import Track, WheelsetProfiles
from raildyn.multibody.bodies import RigidBody
from raildyn.multibody.finite_difference import check_constraint
from raildyn.multibody.kernels import g_mat
from raildyn.profiles import library
from raildyn.railway.irregularities import LateralBump
from raildyn.railway.reference_case import reference_track, reference_wheelset_profiles
from raildyn.railway.wheel_rail import WheelRailConstraint, static_contact, wheelset_contacts

WHEELSET = RigidBody("wheelset", 1200.0, [720.0, 112.0, 720.0])
RAIL = RigidBody("rail", 100.0, [1.0, 10.0, 10.0])


def standard_gauge():
    track = Track(library.get("60E1"), gauge=1.435, inclination=1 / 40)
    wheelset = WheelsetProfiles.from_back_to_back(library.get("S1002"), 1.360, 0.46)
    return track, wheelset


def reference_case():
    return reference_track(), reference_wheelset_profiles()


@pytest.mark.parametrize("case", [standard_gauge, reference_case], ids=["S1002-60E1", "reference"])
@pytest.mark.parametrize("lateral_shift", [-0.004, 0.0025])
def test_library_profiles_contact_and_derivatives(case, lateral_shift):
    track, wheelset = case()
    bump = LateralBump(0.003, -2.0, 4.0)
    contacts = wheelset_contacts(wheelset, track, {side: bump for side in (1, 2)})
    yaw = 0.002
    result = ContactGeometry(track, wheelset).solve(lateral_shift - 0.003, yaw=yaw)
    guess = np.array(
        [
            [p.wheel_angle, p.wheel_lateral, p.rail_longitudinal, p.rail_lateral]
            for p in (result.right.point, result.left.point)
        ]
    ).ravel()
    # The rigid search knows no irregularity: re-solve the ten equations on the
    # bumped rails (d(0) = 3 mm, d'(0) = 0 at the crest) starting from its answer.
    q_w, s = static_contact(
        contacts, lateral_shift, yaw=yaw, guess=(result.vertical_position, result.roll, guess)
    )
    rng = np.random.default_rng(11)
    speed = 30.0
    for k, contact in enumerate(contacts):
        q = np.concatenate((q_w, contact.rail.body_coordinates()))
        surface = s[4 * k : 4 * k + 4]
        np.testing.assert_allclose(
            contact.evaluate(q[0:7], q[7:14], surface).residual, 0, atol=1e-12
        )
        omega = np.array([0.0, speed / wheelset.nominal_radius, 0.01])
        qd = np.zeros(14)
        qd[0:3] = [speed, 0.05, 0.0]
        qd[3:7] = 0.5 * g_mat(q_w[3:7]).T @ omega
        qd[7:14] = rng.normal(0, 0.01, 7)
        sd = np.array([0.3, 0.01, speed, 0.01])
        errors = check_constraint(WheelRailConstraint(contact, WHEELSET, RAIL), q, surface, qd, sd)
        assert max(errors.values()) < 1e-6, errors


def rigid_guess(track, wheelset, lateral_shift, longitudinal_position=0.0):
    """``(height, roll, surface (8,))`` of the rigid contact search, to start Newton."""
    result = ContactGeometry(track, wheelset).solve(lateral_shift)
    surface = np.array(
        [
            [p.wheel_angle, p.wheel_lateral, p.rail_longitudinal, p.rail_lateral]
            for p in (result.right.point, result.left.point)
        ]
    ).ravel()
    surface[[2, 6]] += longitudinal_position
    return result.vertical_position, result.roll, surface


def test_wheelset_on_irregular_rails_follows_the_bump():
    # At the crest of a bump (d' = 0) both rails are displaced by d and not turned,
    # so the contact is that of the plain track with the wheelset shifted by d.
    # (S1002 on 60E1 at 1:40 is nearly conformal and its contact jumps within
    # 0.5 mm of the centre: Newton starts from the rigid search here.)
    track, wheelset = standard_gauge()
    bump = LateralBump(0.004, 0.0, 4.0)
    crest = 2.0
    plain = wheelset_contacts(wheelset, track)
    bumped = wheelset_contacts(wheelset, track, {1: bump, 2: bump})
    d = float(bump(crest))
    assert d == pytest.approx(0.004)
    guess = rigid_guess(track, wheelset, 0.001, crest)
    q0, s0 = static_contact(plain, 0.001, longitudinal_position=crest, guess=guess)
    q1, s1 = static_contact(bumped, 0.001 + d, longitudinal_position=crest, guess=guess)
    assert q1[2] == pytest.approx(q0[2], abs=1e-12)
    np.testing.assert_allclose(q1[3:7], q0[3:7], atol=1e-12)
    np.testing.assert_allclose(s1, s0, atol=1e-12)


def test_centred_wheelset_follows_the_contact_by_continuation():
    # On the reference-case stand-ins (1:20 tread on a 1:20 rail) the contact moves
    # smoothly: the continuation of static_contact and the rigid search agree.
    track, wheelset = reference_case()
    contacts = wheelset_contacts(wheelset, track)
    for lateral_shift in (-0.006, 0.004):
        q_w, s = static_contact(contacts, lateral_shift)
        height, _, surface = rigid_guess(track, wheelset, lateral_shift)
        assert q_w[2] == pytest.approx(height, abs=1e-10)
        np.testing.assert_allclose(s, surface, atol=1e-9)
