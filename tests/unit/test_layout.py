"""Track layout: the gauge point of a circular head lands at half the gauge."""

import numpy as np
import pytest

from raildyn.contact.layout import Track, WheelsetProfiles
from raildyn.conventions import Side
from raildyn.errors import ParameterError, ProfileError
from raildyn.profiles import fit_profile


def circular_head(radius: float, half_width: float):
    u = np.linspace(-half_width, half_width, 401)
    return fit_profile(u, -(radius - np.sqrt(radius**2 - u**2)), "rail", name="circle", smoothing=0)


def test_gauge_point_of_circular_head_without_inclination():
    radius = 0.036
    track = Track(circular_head(radius, 0.0355), gauge=1.067, inclination=0.0)
    placement = track.placement(Side.RIGHT)
    expected = -np.sqrt(radius**2 - (radius - 0.014) ** 2)
    assert placement.gauge_point == pytest.approx(expected, abs=1e-9)
    assert placement.lateral_offset == pytest.approx(1.067 / 2 - expected, abs=1e-9)
    assert placement.vertical_offset == pytest.approx(0.0, abs=1e-12)


def test_inclined_circular_head_is_the_same_circle_rotated():
    # Rotating a circle about a point on it moves the top; the gauge point of the
    # rotated circle is found analytically from the circle centre.
    radius, alpha = 0.036, np.arctan(1 / 20)
    track = Track(circular_head(radius, 0.0355), inclination=1 / 20)
    placement = track.placement(Side.LEFT)
    centre = np.array([radius * np.sin(alpha), -radius * np.cos(alpha)])  # rotated (0, -R)
    top = centre[1] + radius
    level = top - 0.014
    gauge_u = centre[0] - np.sqrt(radius**2 - (level - centre[1]) ** 2)
    assert placement.vertical_offset == pytest.approx(-top, abs=1e-7)
    assert placement.gauge_point == pytest.approx(gauge_u, abs=1e-7)


def test_shallow_head_has_no_gauge_point():
    with pytest.raises(ProfileError, match="gauge point"):
        Track(circular_head(0.3, 0.03), inclination=0.0).placement(Side.LEFT)


def test_bad_track_and_wheelset_parameters_are_named():
    head = circular_head(0.036, 0.0355)
    with pytest.raises(ParameterError, match=r"track\.gauge"):
        Track(head, gauge=-1.0)
    with pytest.raises(ParameterError, match=r"wheelset\.wheel"):
        WheelsetProfiles(head)
