"""Manchester contact benchmark pair: S1002 (v3) on UIC60 (v3, inclined 1:40 in the file).

Gauge 1435 mm measured 14 mm below the top, back-to-back 1360 mm, nominal
radius 460 mm, shifts 0 to 10 mm by 0.5 mm. No published table of this pair
was reachable, so the geometry is checked against an independent brute-force
solution (dense sampling of both profiles with SciPy's spline, vertical gap by
linear interpolation, roll by Brent's method), and the jumps are checked to be
true two-point contacts. The numbers found are listed in docs/geometry.md.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

from raildyn.contact.characteristics import contact_jumps, flange_contact_shift
from raildyn.contact.geometry import ContactGeometry
from raildyn.contact.layout import Track, WheelsetProfiles
from raildyn.profiles import library


@pytest.fixture(scope="module")
def geometry() -> ContactGeometry:
    wheel = library.get("MBench_S1002_v3")
    rail = library.get("MBench_UIC60_v3")
    track = Track(rail, gauge=1.435, inclination=0.0)
    wheelset = WheelsetProfiles.from_back_to_back(wheel, back_to_back=1.360, nominal_radius=0.460)
    return ContactGeometry(track, wheelset)


@pytest.fixture(scope="module")
def table(geometry):
    return geometry.sweep(np.arange(0.0, 10.0001, 0.5) * 1e-3)


def brute_force_delta_r(geometry: ContactGeometry, shift: float) -> tuple[float, float]:
    """(Δr, left u_w) at zero yaw by dense sampling, independent of the numba kernels."""
    wheelset, track = geometry.wheelset, geometry.track
    wheel = wheelset.wheel
    lo, hi = wheel.domain
    u = np.linspace(lo, hi, 60001)
    radius = wheelset.nominal_radius + wheel(u)
    rail = track.rail
    ur = np.linspace(*rail.domain, 60001)
    placement = track.placement(2)
    rail_eta = placement.lateral_offset + ur  # inclination 0: the file is already inclined
    rail_z = placement.vertical_offset + rail(ur)

    def lowest_gap(roll: float, sigma: float) -> tuple[float, int]:
        lateral = sigma * (wheelset.tape_circle_offset + u)
        eta = sigma * (shift + np.cos(roll) * lateral + np.sin(roll) * radius)
        z = np.sin(roll) * lateral - np.cos(roll) * radius
        inside = (eta > rail_eta[0]) & (eta < rail_eta[-1])
        gap = np.where(inside, z - np.interp(eta, rail_eta, rail_z), np.inf)
        i = int(np.argmin(gap))
        return gap[i], i

    def imbalance(roll: float) -> float:
        return lowest_gap(roll, 1.0)[0] - lowest_gap(roll, -1.0)[0]

    roll = brentq(imbalance, -0.03, 0.03, xtol=1e-13)
    left = lowest_gap(roll, 1.0)[1]
    right = lowest_gap(roll, -1.0)[1]
    return radius[left] - radius[right], u[left]


@pytest.mark.parametrize("shift_mm", [1.0, 2.0, 3.0, 4.0, 5.5, 8.0])
def test_delta_r_matches_brute_force(geometry, shift_mm):
    contact = geometry.solve(shift_mm * 1e-3)
    delta_r, wheel_left = brute_force_delta_r(geometry, shift_mm * 1e-3)
    # Sampling step 2.2 um on the wheel: r within f' * step (tread) and more on the flange.
    tolerance = 2e-7 if shift_mm < 5 else 2e-5
    assert contact.rolling_radius_difference == pytest.approx(delta_r, abs=tolerance)
    assert contact.left.point.wheel_lateral == pytest.approx(wheel_left, abs=2e-5)


def test_symmetric_pair_gives_odd_delta_r(geometry, table):
    mirrored = geometry.sweep(-table.lateral_shift)
    np.testing.assert_allclose(
        mirrored.rolling_radius_difference, -table.rolling_radius_difference, atol=1e-12
    )
    assert table.rolling_radius_difference[0] == pytest.approx(0.0, abs=1e-12)


def test_contact_jumps_are_two_point_contacts(geometry, table):
    jumps = [j for j in contact_jumps(table, geometry) if j > 0]
    assert len(jumps) >= 2
    for jump in jumps:
        inner = geometry.solve(jump - 5e-8, roll_guess=geometry.solve(jump - 1e-4).roll)
        assert inner.left.second is not None, f"no second point at {jump * 1e3:.4f} mm"
        assert inner.left.second.gap < 1e-6
    # Flange contact starts at the last of them (contact angle >= 45 degrees).
    assert flange_contact_shift(table, geometry) == pytest.approx(jumps[-1], abs=1e-6)


def test_delta_r_grows_with_shift(table):
    assert np.all(np.diff(table.rolling_radius_difference) > 0.0)
