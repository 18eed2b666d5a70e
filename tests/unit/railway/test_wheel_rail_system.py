"""The contact constraints inside the multibody system: DOF count and static normal forces."""

import numpy as np
import pytest

from raildyn.contact.layout import Track, WheelsetProfiles
from raildyn.conventions import GRAVITY
from raildyn.multibody.bodies import RigidBody
from raildyn.multibody.constraints import FixedToGround
from raildyn.multibody.forces import Gravity
from raildyn.multibody.system import MultibodySystem
from raildyn.profiles import fit_profile
from raildyn.railway.wheel_rail import WheelRailConstraint, static_contact, wheelset_contacts

CONICITY = 0.05


def test_wheelset_resting_on_two_rails():
    u = np.linspace(-0.04, 0.05, 91)
    wheel = fit_profile(u, -CONICITY * u, "wheel", smoothing=0)
    head = np.linspace(-0.035, 0.035, 141)
    rail = fit_profile(head, np.sqrt(0.3**2 - head**2) - 0.3, "rail", smoothing=0)
    track = Track(rail, gauge=1.067, inclination=1 / 20, gauge_depth=0.001)
    contacts = wheelset_contacts(WheelsetProfiles(wheel, 0.425, 0.57), track)
    q_w, s = static_contact(contacts, 0.0)

    wheelset = RigidBody("wheelset", 1200.0, [720.0, 112.0, 720.0])
    rails = [
        RigidBody(
            f"{c.side.label}_rail",
            60.0,
            [1.0, 10.0, 10.0],
            initial_position=c.rail.body_coordinates()[0:3],
            initial_orientation=c.rail.body_coordinates()[3:7],
        )
        for c in contacts
    ]
    constraints = [FixedToGround(r) for r in rails]
    constraints += [
        WheelRailConstraint(c, wheelset, r, initial_parameters=s[4 * k : 4 * k + 4])
        for k, (c, r) in enumerate(zip(contacts, rails, strict=True))
    ]
    system = MultibodySystem(
        [rails[0], rails[1], wheelset], constraints, [Gravity(b) for b in (*rails, wheelset)]
    )
    q = np.concatenate([r.initial_coordinates() for r in rails] + [q_w])
    report = system.dof_report(q, s)
    # 21 coordinates + 8 surface parameters - (3 norms + 12 ground + 10 contact) = 4:
    # a wheelset on two rails rolls (x, spin), shifts and yaws.
    assert report["dof"] == 4
    assert report["jacobian_rank"] == 25

    q_dd, s_dd, multipliers = system.solve(0.0, q, s, np.zeros(21), np.zeros(8))
    np.testing.assert_allclose(q_dd, 0.0, atol=1e-9)
    np.testing.assert_allclose(s_dd, 0.0, atol=1e-9)
    expected = 1200.0 * GRAVITY / (2.0 * np.cos(np.arctan(CONICITY)))
    by_name = system.multipliers_by_constraint(multipliers)
    for constraint in constraints[2:]:
        sl = system.coordinate_slice(wheelset)
        local_q = np.concatenate((q[sl], q[system.coordinate_slice(constraint.bodies[1])]))
        local_s = s[system.surface_slice(constraint)]
        normal = constraint.normal_force(by_name[constraint.name], local_q, local_s)
        assert normal == pytest.approx(expected, rel=1e-9)
