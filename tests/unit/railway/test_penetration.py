"""The gap scan of every wheel against its rail (raildyn.railway.penetration)."""

from __future__ import annotations

import numpy as np
import pytest

from raildyn.contact.geometry import ContactGeometry
from raildyn.multibody.rotations import from_axis_angle
from raildyn.railway.failures import explain_failure
from raildyn.railway.penetration import PENETRATION_TOLERANCE, PenetrationCheck
from raildyn.railway.vehicles import wheelset_in_bogie


@pytest.fixture(scope="module")
def model():
    return wheelset_in_bogie()


@pytest.fixture(scope="module")
def check(model):
    return PenetrationCheck(model.system)


def _rigid_pose(model, shift):
    """A state whose wheelset sits at the rigid contact of ``shift`` (m), and the contact."""
    contact = ContactGeometry(model.track, model.wheelset_profiles).solve(shift)
    y = model.initial_state(0.0)
    ws = model.coordinates("wheelset")
    y[ws.start : ws.start + 3] = [0.0, contact.lateral_shift, contact.vertical_position]
    y[ws.start + 3 : ws.stop] = from_axis_angle(np.array([1.0, 0.0, 0.0]), contact.roll)
    return y, contact


def test_checks_every_wheel_rail_contact_of_the_system(model, check):
    assert [c.name for c in check.contacts] == [c.name for c in model.contacts]


@pytest.mark.parametrize("shift", [0.0, 0.005, 0.011])
def test_rigid_contact_pose_has_no_overlap(model, check, shift):
    # Both wheels touch with zero gap at the rigid contact (tread, then flange at 11 mm).
    y, _ = _rigid_pose(model, shift)
    for overlap in check.overlaps(y):
        assert abs(overlap.depth) < 2e-6


def test_flange_moved_into_the_rail_overlaps_by_the_normal_depth(model, check):
    # At 11 mm the left wheel touches on its flange at contact angle gamma; moving the
    # wheelset a further delta to the left puts the flange delta sin(gamma) into the rail.
    y, contact = _rigid_pose(model, 0.011)
    gamma = contact.left.point.contact_angle
    assert np.degrees(gamma) > 40.0  # on the flange
    delta = 2e-4
    y[model.coordinates("wheelset").start + 1] += delta
    left = {o.side: o for o in check.overlaps(y)}["left"]
    assert left.depth == pytest.approx(delta * np.sin(gamma), rel=0.02)
    assert left.wheel_lateral < -0.03  # flange side of the tread (u < 0)
    assert check.event(0.0, y) == pytest.approx(left.depth - PENETRATION_TOLERANCE)


def test_centred_wheelset_is_far_from_the_event(model, check):
    assert check.event(0.0, model.initial_state(15.0)) < -0.99 * PENETRATION_TOLERANCE


def test_describe_names_wheel_time_profile_position_and_depth(model, check):
    y, _ = _rigid_pose(model, 0.011)
    y[model.coordinates("wheelset").start + 1] += 1e-3
    text = check.describe(0.25, y)
    assert "left wheel's flange passes through the rail at t = 0.25 s" in text
    assert "wheel profile u = -4" in text and "overlaps the rail by 0.7" in text


def test_failure_with_overlap_is_read_as_flange_penetration(model, check):
    y, _ = _rigid_pose(model, 0.011)
    y[model.coordinates("wheelset").start + 1] += 1e-3
    cause = "step failed: Required step size is less than spacing between numbers."
    text = explain_failure(cause, check, (0.172, y))
    assert text.startswith("the left wheel's flange passes through the rail at t = 0.172 s")
    assert text.endswith(f"(integrator: {cause})")


def test_step_collapse_without_overlap_says_so(model, check):
    cause = "step failed: Required step size is less than spacing between numbers."
    text = explain_failure(cause, check, (1.0, model.initial_state(15.0)))
    assert text.startswith("the integrator's step size collapsed")
    assert "no wheel passes through its rail" in text


def test_profile_exit_and_fixed_point_are_read_physically():
    off = "ContactError: left wheel: lateral profile coordinate u_w = 0.07 m is outside the "
    off += "wheel profile [-0.05, 0.06] m"
    assert explain_failure(off).startswith("the contact point ran off the wheel profile")
    fixed = "step 1e-10 s below min_step: ... (ConstraintError: fixed-point iteration on the "
    fixed += "creep forces' normal forces did not converge in 50 iterations at t = 1 s)"
    assert explain_failure(fixed).startswith("the creep forces could not be made consistent")
    assert explain_failure("something else") == "something else"
