"""Creepages from body velocities: signs, regularisation, spin on a coned wheel."""

from __future__ import annotations

import math

import numpy as np
import pytest

from raildyn.contact.creepage import Creepage, contact_frame, creepages
from raildyn.errors import ContactError

RADIUS = 0.425


def wheel_state(speed, spin_rate, lateral_velocity=0.0, yaw_rate=0.0, contact_angle=0.0, side=1.0):
    """A wheel rolling along x: material point velocity at the bottom, omega, frame, v_contact.

    ``side`` = +1 for the left wheel (normal tilted towards -y), -1 for the right one.
    """
    normal = np.array([0.0, -side * math.sin(contact_angle), math.cos(contact_angle)])
    frame = contact_frame(normal)
    omega = np.array([0.0, spin_rate, yaw_rate])
    centre_velocity = np.array([speed, lateral_velocity, 0.0])
    arm = -RADIUS * normal  # from the wheel centre to the contact (approximately along -n)
    material = centre_velocity + np.cross(omega, arm)
    return frame, material, omega, centre_velocity


def test_locked_wheel_has_longitudinal_creepage_minus_one():
    frame, material, omega, centre = wheel_state(20.0, 0.0)
    creepage, reference = creepages(frame, material, omega, centre)
    assert creepage.longitudinal == -1.0
    assert reference == 20.0


def test_pure_rolling_is_creepage_free_and_traction_is_positive():
    frame, material, omega, centre = wheel_state(20.0, 20.0 / RADIUS)
    creepage, _ = creepages(frame, material, omega, centre)
    assert creepage.longitudinal == pytest.approx(0.0, abs=1e-14)
    frame, material, omega, centre = wheel_state(20.0, 1.01 * 20.0 / RADIUS)
    creepage, reference = creepages(frame, material, omega, centre)
    # V_ref is the wheel's circumferential speed 20.2 m/s; xi = 0.2 / 20.2.
    assert creepage.longitudinal == pytest.approx(0.2 / 20.2, rel=1e-12)
    assert reference == pytest.approx(20.2, rel=1e-12)


def test_slope_is_continuous_through_pure_rolling():
    def xi(rate):
        frame, material, omega, centre = wheel_state(20.0, rate)
        return creepages(frame, material, omega, centre)[0].longitudinal

    rate, h = 20.0 / RADIUS, 1e-6
    above = (xi(rate + h) - xi(rate)) / h
    below = (xi(rate) - xi(rate - h)) / h
    assert above == pytest.approx(below, rel=1e-4)
    assert above == pytest.approx(RADIUS / 20.0, rel=1e-4)


def test_standstill_gives_finite_zero_creepage():
    frame, material, omega, centre = wheel_state(0.0, 0.0)
    creepage, reference = creepages(frame, material, omega, centre)
    assert (creepage.longitudinal, creepage.lateral, creepage.spin) == (0.0, 0.0, 0.0)
    assert reference == pytest.approx(0.01)
    # A wheel spinning at standstill slips forward at its circumferential speed: xi = +1.
    frame, material, omega, centre = wheel_state(0.0, 10.0)
    assert creepages(frame, material, omega, centre)[0].longitudinal == pytest.approx(1.0)


def test_wheelset_moving_left_has_negative_lateral_creepage():
    frame, material, omega, centre = wheel_state(20.0, 20.0 / RADIUS, lateral_velocity=0.1)
    creepage, _ = creepages(frame, material, omega, centre)
    assert creepage.lateral == pytest.approx(-0.1 / 20.0, rel=1e-12)


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_spin_of_a_coned_wheel_is_sin_gamma_over_r(side):
    """Left wheel: phi = +sin(gamma)/r; right wheel: -sin(gamma)/r (derivation in creepage.py)."""
    gamma = 0.05
    frame, material, omega, centre = wheel_state(
        20.0, 20.0 / RADIUS, contact_angle=gamma, side=side
    )
    creepage, _ = creepages(frame, material, omega, centre)
    assert creepage.spin == pytest.approx(side * math.sin(gamma) / RADIUS, rel=1e-12)
    # t2 = n x t1 points to the track's left on both sides.
    assert frame.t2[1] > 0.99


def test_yaw_rate_gives_spin_of_the_rail_relative_to_the_wheel():
    frame, material, omega, centre = wheel_state(20.0, 20.0 / RADIUS, yaw_rate=0.2)
    creepage, _ = creepages(frame, material, omega, centre)
    assert creepage.spin == pytest.approx(-0.2 / 20.0, rel=1e-12)


def test_bad_inputs():
    frame, _material, omega, centre = wheel_state(20.0, 1.0)
    with pytest.raises(ContactError, match="wheel_velocity"):
        creepages(frame, [np.nan, 0, 0], omega, centre)
    with pytest.raises(ContactError, match="normal"):
        contact_frame([1.0, 0.0, 0.0])
    with pytest.raises(ContactError, match=r"creepage\.spin = nan"):
        Creepage(0.0, 0.0, float("nan"))
