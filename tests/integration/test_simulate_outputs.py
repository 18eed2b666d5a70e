"""Derived outputs: wheelset angles at any spin angle, continuous rotation angle."""

from __future__ import annotations

import numpy as np
import pytest

from raildyn.multibody.rotations import from_axis_angle, quaternion_product, to_rotation_sequence
from raildyn.railway.vehicles.outputs import axle_angles, rotation_angle

X, Y, Z = np.eye(3)


def wheelset_orientation(yaw, roll, spin):
    """Euler parameters of ``A = R_z(yaw) R_x(roll) R_y(spin)``."""
    zx = quaternion_product(from_axis_angle(Z, yaw), from_axis_angle(X, roll))
    return quaternion_product(zx, from_axis_angle(Y, spin))


@pytest.mark.parametrize("spin", np.linspace(-3.1, 3.1, 13))
def test_axle_angles_hold_at_any_spin_angle(spin):
    yaw, roll = 2.0e-3, -1.5e-3
    got_yaw, got_roll, got_spin = axle_angles(wheelset_orientation(yaw, roll, spin))
    assert got_yaw == pytest.approx(yaw, abs=1e-12)
    assert got_roll == pytest.approx(roll, abs=1e-12)
    assert got_spin == pytest.approx(spin, abs=1e-12)


def test_yaw_pitch_roll_sequence_flips_past_90_degrees_of_spin():
    # why the wheelset's angles come from the axle axis: the z-y-x sequence of the same
    # orientation swaps yaw and roll by pi once the spin passes 90 degrees
    yaw, _, roll = to_rotation_sequence(wheelset_orientation(2.0e-3, -1.5e-3, 2.5))
    assert abs(yaw) > 3.0 and abs(roll) > 3.0


def test_rotation_angle_is_continuous_even_with_coarse_outputs():
    # 59 rad/s sampled every 0.1 s: 5.9 rad per interval, more than pi, which numpy.unwrap
    # would fold back; the spin-speed integral picks the right turn
    time = np.linspace(0.0, 2.0, 21)
    spin_speed = 59.0 - 10.0 * time  # decelerating
    angle = 59.0 * time - 5.0 * time**2
    wrapped = np.angle(np.exp(1j * angle))
    np.testing.assert_allclose(rotation_angle(time, wrapped, spin_speed), angle, atol=1e-9)
    assert np.max(np.abs(np.unwrap(wrapped) - angle)) > 1.0
