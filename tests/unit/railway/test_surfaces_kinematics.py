"""Surface kinematics helpers: rotations, their derivatives, wheel normals, rail placement."""

import numpy as np
import pytest

from raildyn.contact.layout import Track
from raildyn.conventions import Side
from raildyn.errors import ContactError
from raildyn.multibody.kernels import rotated_vector_jacobian, rotation_h
from raildyn.profiles import fit_profile
from raildyn.railway.surfaces import (
    RailSurface,
    cross3,
    projected_rotation_derivative_into,
    rotate,
    rotate_rate,
    rotate_transpose,
    rotation_derivative_into,
    wheel_geometry,
    wheel_normal,
)

RNG = np.random.default_rng(7)


def random_theta(scale=1.0):
    # Deliberately off the unit sphere: the derivatives must be those of the
    # homogeneous quadratic form for any theta.
    return RNG.normal(size=4) * scale


def test_rotate_is_the_multibody_rotation_matrix():
    for _ in range(5):
        theta, v = random_theta(), RNG.normal(size=3)
        np.testing.assert_allclose(rotate(theta, tuple(v)), rotation_h(theta) @ v, atol=1e-14)
        np.testing.assert_allclose(
            rotate_transpose(theta, tuple(v)), rotation_h(theta).T @ v, atol=1e-14
        )


def test_rotation_derivative_and_rate_agree_with_multibody_jacobian():
    for _ in range(5):
        theta, theta_dot, v, w = (
            random_theta(),
            random_theta(),
            RNG.normal(size=3),
            RNG.normal(size=3),
        )
        jac = rotated_vector_jacobian(theta, v)
        out = np.zeros((3, 4))
        rotation_derivative_into(theta, tuple(v), 1.0, out, 0, 0)
        np.testing.assert_allclose(out, jac, atol=1e-13)
        np.testing.assert_allclose(rotate_rate(theta, tuple(v), tuple(theta_dot)), jac @ theta_dot)
        row = np.zeros((1, 4))
        projected_rotation_derivative_into(theta, tuple(v), tuple(w), 1.0, row, 0, 0)
        np.testing.assert_allclose(row[0], w @ jac, atol=1e-13)
        # Homogeneous quadratic: D(theta_dot, v) theta_dot = 2 A(theta_dot) v.
        np.testing.assert_allclose(
            rotate_rate(theta_dot, tuple(v), tuple(theta_dot)), 2 * rotation_h(theta_dot) @ v
        )


@pytest.mark.parametrize("sigma", [-1.0, 1.0])
def test_wheel_normal_is_normal_and_points_into_the_wheel(sigma):
    f, f1, f2, f3 = 0.002, -0.3, 4.0, 50.0
    phi = 0.2
    point, d_phi, d_u, *_ = wheel_geometry(f, f1, f2, phi, 0.01, 0.425, 0.57, sigma)
    n, *_ = wheel_normal(f1, f2, f3, phi, sigma)
    assert np.dot(n, d_phi) == pytest.approx(0.0, abs=1e-15)
    assert np.dot(n, d_u) == pytest.approx(0.0, abs=1e-15)
    # The cross product of the tangents is sigma r n.
    np.testing.assert_allclose(cross3(d_phi, d_u), sigma * (0.425 + f) * np.array(n), atol=1e-15)
    # Into the wheel: towards the axle from the running surface.
    assert np.dot(n, -np.array(point)) > 0.0


def circular_head(radius=0.3, half_width=0.035):
    u = np.linspace(-half_width, half_width, 141)
    return fit_profile(u, np.sqrt(radius**2 - u**2) - radius, "rail", smoothing=0)


@pytest.mark.parametrize("side", [Side.RIGHT, Side.LEFT])
def test_rail_body_coordinates_put_the_gauge_point_at_half_gauge(side):
    track = Track(circular_head(), gauge=1.067, inclination=1 / 20, gauge_depth=0.002)
    rail = RailSurface.from_track(track, side)
    q = rail.body_coordinates()
    placement = rail.placement
    sigma = rail.sigma
    # The gauge point is given in the inclined frame (outward, up) relative to the origin.
    theta = q[3:7]
    assert np.linalg.norm(theta) == pytest.approx(1.0)
    a = rotation_h(theta)
    # The rail-frame lateral unit vector maps to (sigma cos a, sin a): the head leans in.
    np.testing.assert_allclose(
        a @ [0, sigma, 0], [0, sigma * np.cos(placement.cant_angle), np.sin(placement.cant_angle)]
    )
    assert q[1] == pytest.approx(sigma * placement.lateral_offset)
    with pytest.raises(ContactError, match=f"{side.label} rail.*u_r = 0.05"):
        rail.check(0.05)
