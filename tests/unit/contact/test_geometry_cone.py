"""Rigid contact geometry against the closed-form solution of a cone on circular rails.

A circular rail head of radius rho touches a surface exactly where its centre
touches the surface offset by rho; the offset of a cone of taper gamma is a
cone of the same taper whose radius is larger by rho*sqrt(1 + gamma^2). So a
coned wheelset on circular rails is a coned wheelset on knife-edge rails at
the circle centres (±Yc, -rho), which has the closed form (derived in
docs/geometry.md)::

    tan(roll) = gamma y / (Yc - gamma z'),
    z' = (sin(roll) y + r0~ - gamma (cos(roll) Yc - d)) / cos(roll),
    Δr = 2 gamma (cos(roll) y + sin(roll) z'),

with z' the axle height above the circle centres and r0~ = r0 + rho sqrt(1 + gamma^2).
To first order in the roll Δr = 2 gamma y (1 + gamma z'/(Yc - gamma z')): the
textbook Δr = 2 gamma y neglects the roll, which adds 3.4 % for these numbers.
"""

from __future__ import annotations

import numpy as np
import pytest

from raildyn.contact.characteristics import (
    equivalent_conicity_en15302,
    equivalent_conicity_regression,
)
from raildyn.contact.geometry import ContactGeometry
from raildyn.contact.layout import Track, WheelsetProfiles
from raildyn.errors import ContactError, ParameterError
from raildyn.profiles import fit_profile

TAPER = 0.05
RAIL_RADIUS = 0.05
NOMINAL_RADIUS = 0.45
TAPE_OFFSET = 0.75


def cone_wheel(taper: float = TAPER):
    u = np.linspace(-0.04, 0.07, 221)
    return fit_profile(u, -taper * u, "wheel", name="cone", smoothing=0.0)


def circle_rail(radius: float = RAIL_RADIUS):
    u = np.linspace(-0.045, 0.045, 181)
    return fit_profile(u, np.sqrt(radius**2 - u**2) - radius, "rail", name="circle", smoothing=0.0)


@pytest.fixture(scope="module")
def cone_geometry() -> ContactGeometry:
    track = Track(circle_rail(), gauge=1.435, inclination=0.0)
    wheelset = WheelsetProfiles(
        cone_wheel(), nominal_radius=NOMINAL_RADIUS, tape_circle_offset=TAPE_OFFSET
    )
    return ContactGeometry(track, wheelset)


def closed_form(y: float, circle_centre: float) -> tuple[float, float, float]:
    """(roll, z of the axle, Δr) of the cone on circular rails, by fixed point."""
    radius_offset = NOMINAL_RADIUS + RAIL_RADIUS * np.sqrt(1.0 + TAPER**2)
    roll = 0.0
    for _ in range(100):
        height = (
            np.sin(roll) * y + radius_offset - TAPER * (np.cos(roll) * circle_centre - TAPE_OFFSET)
        ) / np.cos(roll)
        roll = np.arctan(TAPER * y / (circle_centre - TAPER * height))
    delta_r = 2.0 * TAPER * (np.cos(roll) * y + np.sin(roll) * height)
    return roll, height - RAIL_RADIUS, delta_r


@pytest.mark.parametrize("shift", [-0.008, -0.003, 0.0, 0.001, 0.004, 0.009])
def test_cone_on_circle_matches_closed_form(cone_geometry, shift):
    centre = cone_geometry.track.placement(2).lateral_offset
    roll, height, delta_r = closed_form(shift, centre)
    contact = cone_geometry.solve(shift)
    assert contact.roll == pytest.approx(roll, abs=1e-12)
    assert contact.vertical_position == pytest.approx(height, abs=1e-11)
    assert contact.rolling_radius_difference == pytest.approx(delta_r, abs=1e-11)
    # Contact angles: the cone's taper turned by the roll, on both sides.
    assert contact.left.point.contact_angle == pytest.approx(np.arctan(TAPER) + roll, abs=1e-9)
    assert contact.right.point.contact_angle == pytest.approx(np.arctan(TAPER) - roll, abs=1e-9)
    # Both points touch, and there is no second point on a cone.
    for side in (contact.left, contact.right):
        assert side.point.gap == pytest.approx(0.0, abs=1e-12)
        assert side.second is None


def test_cone_delta_r_is_two_gamma_y_to_first_order(cone_geometry):
    """Δr / (2 gamma y) = 1 + gamma z'/(Yc - gamma z') + O(y^2): the roll adds 3.4 % here."""
    centre = cone_geometry.track.placement(2).lateral_offset
    height = NOMINAL_RADIUS + RAIL_RADIUS
    expected = 1.0 + TAPER * height / (centre - TAPER * height)
    for shift in (0.001, 0.005):
        ratio = cone_geometry.solve(shift).rolling_radius_difference / (2 * TAPER * shift)
        assert ratio == pytest.approx(expected, rel=2e-4)


def test_cone_curvatures(cone_geometry):
    point = cone_geometry.solve(0.002).left.point
    assert point.rail_curvature_lateral == pytest.approx(1.0 / RAIL_RADIUS, rel=1e-6)
    assert point.rail_curvature_rolling == 0.0
    assert point.wheel_curvature_lateral == pytest.approx(0.0, abs=1e-8)
    alpha = np.arctan(TAPER)
    assert point.wheel_curvature_rolling == pytest.approx(
        np.cos(alpha) / point.rolling_radius, rel=1e-12
    )


def test_cone_conicity_is_constant_in_amplitude(cone_geometry):
    """The cone's equivalent conicity is its taper times the roll factor at every amplitude."""
    shifts = np.linspace(-0.01, 0.01, 401)
    table = cone_geometry.sweep(shifts)
    centre = cone_geometry.track.placement(2).lateral_offset
    height = NOMINAL_RADIUS + RAIL_RADIUS
    factor = 1.0 + TAPER * height / (centre - TAPER * height)
    amplitudes = [0.001, 0.002, 0.004, 0.008]
    annex_b = equivalent_conicity_en15302(shifts, table.rolling_radius_difference, amplitudes)
    regression = equivalent_conicity_regression(shifts, table.rolling_radius_difference, amplitudes)
    np.testing.assert_allclose(annex_b, TAPER * factor, rtol=5e-4)
    np.testing.assert_allclose(regression, TAPER * factor, rtol=5e-4)


def test_sweep_matches_single_solves(cone_geometry):
    shifts = np.array([-0.004, 0.0, 0.0035])
    table = cone_geometry.sweep(shifts)
    for i, y in enumerate(shifts):
        contact = cone_geometry.solve(y)
        assert table.roll[i] == pytest.approx(contact.roll, abs=1e-14)
        assert table.rolling_radius[i, 1] == pytest.approx(contact.left.point.rolling_radius)
        assert table.contact_distance[i] == pytest.approx(contact.contact_distance)


def test_yawed_cone_touches_at_the_minimum_distance(cone_geometry):
    """With yaw the contact leaves x = 0; a brute-force scan of the wheel surface confirms it."""
    shift, yaw = 0.004, 0.02
    contact = cone_geometry.solve(shift, yaw=yaw)
    track = cone_geometry.track
    centre = track.placement(2).lateral_offset
    for side, sigma in ((contact.left, 1.0), (contact.right, -1.0)):
        point = side.point
        # The locus point leads (or trails) the axle: x = -sigma-independent sign check.
        assert abs(point.rail_longitudinal) > 1e-4
        # Scan the wheel surface near the reported point.
        u = point.wheel_lateral + np.linspace(-2e-3, 2e-3, 401)[:, None]
        phi = point.wheel_angle + np.linspace(-2e-3, 2e-3, 401)[None, :]
        r = NOMINAL_RADIUS - TAPER * u
        body = np.stack([r * np.sin(phi), sigma * (TAPE_OFFSET + u) + 0 * phi, -r * np.cos(phi)])
        cr, sr = np.cos(contact.roll), np.sin(contact.roll)
        cy, sy = np.cos(yaw), np.sin(yaw)
        y1 = cr * body[1] - sr * body[2]
        z1 = sr * body[1] + cr * body[2]
        world_y = shift + sy * body[0] + cy * y1
        world_z = contact.vertical_position + z1
        lateral = sigma * world_y - centre
        rail_z = np.sqrt(RAIL_RADIUS**2 - lateral**2) - RAIL_RADIUS
        gap = world_z - rail_z
        assert gap.min() > -1e-10
        i, j = np.unravel_index(np.argmin(gap), gap.shape)
        assert abs(u[i, 0] - point.wheel_lateral) < 2e-5
        assert abs(phi[0, j] - point.wheel_angle) < 2e-5
    # Yaw to the left moves the left contact back and the right one forward.
    assert contact.left.point.rail_longitudinal * contact.right.point.rail_longitudinal < 0


def test_gauge_too_wide_raises_contact_error():
    track = Track(circle_rail(), gauge=1.60, inclination=0.0)
    wheelset = WheelsetProfiles(cone_wheel(), nominal_radius=0.45, tape_circle_offset=0.75)
    geometry = ContactGeometry(track, wheelset)
    with pytest.raises(ContactError, match=r"lateral shift 2 mm, (left|right) wheel"):
        geometry.solve(0.002)


def test_bad_input_names_the_field(cone_geometry):
    with pytest.raises(ParameterError, match="lateral_shift"):
        cone_geometry.solve(float("nan"))
    with pytest.raises(ParameterError, match="yaw"):
        cone_geometry.evaluate(0.0, 0.45, 0.0, yaw="x")
    with pytest.raises(ParameterError, match="sample_step"):
        ContactGeometry(cone_geometry.track, cone_geometry.wheelset, sample_step=0.1)


def test_evaluate_at_a_lifted_pose_reports_the_gap(cone_geometry):
    rest = cone_geometry.solve(0.0)
    lifted = cone_geometry.evaluate(0.0, rest.vertical_position + 1e-3, 0.0)
    assert lifted.left.point.gap == pytest.approx(1e-3, abs=1e-12)
    assert lifted.right.point.gap == pytest.approx(1e-3, abs=1e-12)
    # The rail point is on the circular head, 1 mm under the wheel point.
    _, y, z = lifted.left.point.rail_position
    centre = cone_geometry.track.placement(2).lateral_offset
    assert z == pytest.approx(np.sqrt(RAIL_RADIUS**2 - (y - centre) ** 2) - RAIL_RADIUS, abs=1e-12)
    assert lifted.left.point.position[2] - z == pytest.approx(1e-3, abs=1e-12)


def test_wheel_profile_not_covering_the_contact_raises(cone_geometry):
    """At 45 mm the left contact would lie 45 mm inside the tape circle, past the profile's end."""
    with pytest.raises(ContactError, match=r"45 mm, left wheel: .*wheel profile does not cover"):
        cone_geometry.solve(0.045)


def test_wheelset_off_the_track_raises(cone_geometry):
    with pytest.raises(ContactError, match=r"200 mm, right wheel: .*cannot touch"):
        cone_geometry.evaluate(0.2, 0.45, 0.0)
