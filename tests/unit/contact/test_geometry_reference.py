"""The reference case's pair: closed form on the tread, flange contact, two-point contact.

The reference wheel's tread is an exact 1:20 cone and the reference rail's
crown an R300 arc, inclined 1:20: on the tread the rigid geometry must follow
the closed form of a cone on a circular head (see test_geometry_cone.py),
with the crown's centre as the knife edge.
"""

from __future__ import annotations

import numpy as np
import pytest

from raildyn.contact.characteristics import characterise, flange_contact_shift
from raildyn.contact.geometry import ContactGeometry
from raildyn.railway.reference_case import (
    REFERENCE_BACK_TO_BACK,
    back_to_back_for_flange_contact,
    reference_track,
    reference_wheelset_profiles,
)

TAPER = 1.0 / 20.0
CROWN_RADIUS = 0.300


@pytest.fixture(scope="module")
def geometry() -> ContactGeometry:
    return ContactGeometry(reference_track(), reference_wheelset_profiles())


@pytest.fixture(scope="module")
def result(geometry):
    return characterise(geometry, max_shift=12e-3, step=2e-5)


def crown_closed_form(y: float) -> float:
    """Δr of a 1:20 cone on the inclined R300 crown (knife edge at the crown centre)."""
    track = reference_track()
    wheelset = reference_wheelset_profiles()
    placement = track.placement(2)
    cc, sc = np.cos(placement.cant_angle), np.sin(placement.cant_angle)
    centre_y = placement.lateral_offset + sc * CROWN_RADIUS
    centre_z = placement.vertical_offset - cc * CROWN_RADIUS
    radius = wheelset.nominal_radius + CROWN_RADIUS * np.sqrt(1.0 + TAPER**2)
    d = wheelset.tape_circle_offset
    roll = 0.0
    for _ in range(100):
        height = (np.sin(roll) * y + radius - TAPER * (np.cos(roll) * centre_y - d)) / np.cos(roll)
        roll = np.arctan(TAPER * y / (centre_y - TAPER * height))
    del centre_z  # only heights relative to the centre enter Δr
    return 2.0 * TAPER * (np.cos(roll) * y + np.sin(roll) * height)


@pytest.mark.parametrize("shift", [0.001, 0.003, 0.006, 0.009])
def test_tread_follows_the_cone_on_crown_closed_form(geometry, shift):
    contact = geometry.solve(shift)
    # The contact stays on the crown arc (|u_r| < 10.2 mm) for these shifts.
    assert abs(contact.left.point.rail_lateral) < 0.0102
    assert contact.rolling_radius_difference == pytest.approx(crown_closed_form(shift), abs=1e-10)


def test_centred_contact_distance_and_flange_contact(result):
    """reference_case.md: contact points 1140 +- 5 mm apart, flange contact at 9.5 +- 0.5 mm."""
    assert result.contact_distance == pytest.approx(1.140, abs=0.005)
    assert result.flange_contact_shift == pytest.approx(0.0095, abs=0.0005)
    assert result.contact_jumps == pytest.approx(
        [-result.flange_contact_shift, result.flange_contact_shift], abs=1e-6
    )


def test_conicity_of_the_reference_pair(result):
    """Constant on the tread (a cone), equal to the closed-form slope, near the thesis' 0.054."""
    slope = crown_closed_form(1e-4) / 2e-4
    for amplitude in (2e-3, 3e-3, 4e-3):
        assert result.conicity_at(amplitude) == pytest.approx(slope, rel=1e-6)
    assert result.conicity_at(3e-3) == pytest.approx(0.054, abs=0.002)


def test_flange_jump_is_a_two_point_contact(geometry, result):
    """Just short of the jump the flange flank is the second point, with a vanishing gap.

    Beyond it the rigid wheelset cannot stay on the 70-degree flank: lifting the
    flanging wheel by a roll d(roll) raises the flank point by l0 d(roll) but
    pushes it into the rail by r0 tan(delta) d(roll), so for tan(delta) >
    2 l0 / r0 (69.5 degrees here) the gap difference falls with the roll and the
    contact runs on to the flange-tip arc, where the angle is below that limit.
    """
    jump = result.flange_contact_shift
    before = geometry.solve(jump - 2e-7)
    after = geometry.solve(jump + 2e-7, roll_guess=before.roll)
    second = before.left.second
    assert second is not None
    assert second.gap < 1e-6
    assert np.degrees(before.left.point.contact_angle) < 5.0
    wheel = reference_wheelset_profiles().wheel
    flank_start, flank_end = sorted(wheel.metadata["flank_range"])
    assert flank_start - 1e-4 <= second.wheel_lateral <= flank_end + 1e-4
    assert np.degrees(second.contact_angle) == pytest.approx(70.0, abs=1.0)
    half_distance = 0.5 * result.contact_distance
    limit = np.arctan(2.0 * half_distance / reference_wheelset_profiles().nominal_radius)
    assert np.radians(70.0) > limit
    assert after.left.point.wheel_lateral < flank_start
    assert np.radians(45.0) < after.left.point.contact_angle < limit


def test_chosen_back_to_back_puts_flange_contact_at_9_5_mm():
    chosen = back_to_back_for_flange_contact(0.0095, tolerance=2e-5)
    assert chosen == pytest.approx(REFERENCE_BACK_TO_BACK, abs=1e-4)


def test_flange_contact_without_geometry_interpolates(result):
    coarse = flange_contact_shift(result.table)
    assert coarse == pytest.approx(result.flange_contact_shift, abs=2e-5)
