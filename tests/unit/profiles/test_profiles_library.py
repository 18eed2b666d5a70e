"""Built-in profiles: provenance, geometry against their definitions, the reference pair."""

from __future__ import annotations

import numpy as np
import pytest

from raildyn.contact.layout import place_rail
from raildyn.errors import ParameterError, ProfileError
from raildyn.profiles import library
from raildyn.profiles.library import REFERENCE_WHEEL_PARAMETERS, conical_wheel
from raildyn.profiles.profile import ProfileKind
from raildyn.profiles.transforms import gauge_point, incline, rail_top

REQUIRED = [
    "S1002", "60E1", "MBench_S1002_v3", "MBench_UIC60_v3", "RUIC519A", "RUIC519B",
    "RUIC519H", "RUIC519I", "SUIC519A", "reference_wheel", "reference_rail",
]  # fmt: skip


def _circle(u, f):
    """Least-squares circle (radius, centre u, centre f) through points (Kasa fit)."""
    a = np.column_stack([u, f, np.ones_like(u)])
    c = np.linalg.lstsq(a, u**2 + f**2, rcond=None)[0]
    uc, fc = c[0] / 2, c[1] / 2
    return np.sqrt(c[2] + uc**2 + fc**2), uc, fc


@pytest.mark.parametrize("name", REQUIRED)
def test_every_entry_has_provenance_and_is_usable(name):
    profile = library.get(name)
    assert library.get(name) is profile  # cached
    assert len(profile.provenance) > 40
    lo, hi = profile.domain
    assert np.all(np.isfinite(profile.derivatives(np.linspace(lo, hi, 201))))
    if profile.kind == ProfileKind.WHEEL:
        assert profile.metadata["flange_back_to_tape_circle"] == pytest.approx(0.070)
        assert abs(float(profile(0.0))) < 1e-4  # u = 0 at the tape circle
    else:
        assert profile.height.max() == 0.0
        # The gauge point 14 mm down exists on the track this rail is meant for.
        inclination = 0.0 if profile.metadata.get("inclination") else 1.0 / 20.0
        placement = place_rail(profile, 1.067, np.arctan(inclination), 0.014)
        assert placement.gauge_point < -0.025


def test_names_and_errors():
    assert set(REQUIRED) <= set(library.names())
    with pytest.raises(ProfileError, match="unknown built-in profile 'S1003'"):
        library.get("S1003")
    with pytest.raises(ProfileError, match="neither a built-in"):
        library.get_or_read("no/such/file.ban")


def test_60e1_arcs_match_the_published_geometry():
    rail = library.get("60E1")
    arcs = rail.metadata["arcs_m"]
    # formulas.md §1.2: centres (mm) from tangency of R300 / R80 / R13.
    assert np.array(arcs["shoulder"][1]) * 1e3 == pytest.approx([7.5005, -80.1279], abs=1e-4)
    assert np.array(arcs["corner"][1]) * 1e3 == pytest.approx([23.0160, -14.9491], abs=1e-4)
    assert rail.metadata["corner_end_depth"] == pytest.approx(0.014300, abs=1e-6)
    # Curvature of the spline in the middle of each arc, both sides.
    for radius, centre_u in ((0.300, 0.004), (0.080, 0.018), (0.013, 0.030)):
        for side in (-1.0, 1.0):
            u = side * centre_u
            f1, f2 = float(rail(u, 1)), float(rail(u, 2))
            assert -f2 / (1 + f1**2) ** 1.5 == pytest.approx(1 / radius, rel=1e-6)
    # Gauge point 14 mm down on the R13 arc: u = -(23.016 + sqrt(13^2 - 0.9491^2)) mm.
    expected = -(23.016030 + np.sqrt(13.0**2 - (14.949147 - 14.0) ** 2)) * 1e-3
    assert gauge_point(rail) == pytest.approx(expected, abs=1e-7)


def test_manchester_rail_is_uic60_inclined_1_in_40():
    rail = library.get("MBench_UIC60_v3")
    assert rail.metadata["inclination"] == pytest.approx(1 / 40)
    upright = incline(rail, -1.0 / 40.0)
    u, f = upright.lateral * 1e3, upright.height * 1e3
    centre, _ = rail_top(upright.lateral, upright.height)
    centre *= 1e3
    # Turned back, the head centre line is 7.5 mm on the gauge side of the file
    # origin (the highest point of the inclined head: 300 mm * 1/40).
    assert centre == pytest.approx(-7.5, abs=0.05)
    # formulas.md §1.2: least-squares radii 300 / 80 / 80 / 13 / 13 mm, symmetric.
    centres = {}
    for lo, hi, radius in ((-8, 8, 300), (12, 24, 80), (-24, -12, 80), (28, 33, 13),
                           (-33, -28, 13)):  # fmt: skip
        band = (u - centre >= lo) & (u - centre <= hi)
        r, uc, fc = _circle(u[band], f[band])
        assert r == pytest.approx(radius, rel=2e-3)
        centres[(lo, hi)] = (uc - centre, fc)
    for lo, hi in ((12, 24), (28, 33)):
        right, left = centres[(lo, hi)], centres[(-hi, -lo)]
        assert right[0] == pytest.approx(-left[0], abs=0.02)
        assert right[1] == pytest.approx(left[1], abs=0.02)


def test_suic519a_file_head_is_inclined_1_in_20():
    rail = library.get("SUIC519A")

    def asymmetry(inclination):
        upright = incline(rail, -inclination)
        top, _ = rail_top(upright.lateral, upright.height)
        u, f = upright.lateral, upright.height
        widths = []
        for depth in (0.002, 0.005, 0.010):
            i = int(np.argmax(f))
            left = np.interp(-depth, f[:i], u[:i])
            right = np.interp(-depth, f[i:][::-1], u[i:][::-1])
            widths.append((left + right) / 2 - top)
        return np.ptp(widths)

    assert asymmetry(1 / 20) < 0.02e-3
    assert asymmetry(1 / 40) > 1e-3 and asymmetry(0.0) > 1e-3


def test_reference_wheel_tread_is_exactly_conical():
    wheel = library.get("reference_wheel")
    taper = REFERENCE_WHEEL_PARAMETERS["taper"]
    u = np.linspace(-0.020, 0.060, 2001)
    np.testing.assert_allclose(wheel(u), -taper * u, rtol=0, atol=1e-12)
    np.testing.assert_allclose(wheel(u, 1), -taper, rtol=0, atol=1e-8)
    # Rolling-radius difference of a centred symmetric wheelset shifted by y
    # (left wheel contact moves to u = -y, right to u = +y): 2 taper y.
    y = np.linspace(0.0, 0.012, 25)
    np.testing.assert_allclose(wheel(-y) - wheel(y), 2 * taper * y, rtol=0, atol=1e-12)


def test_reference_wheel_flange():
    wheel = library.get("reference_wheel")
    meta = wheel.metadata
    lo, _ = wheel.domain
    u = np.linspace(lo, -0.030, 20001)
    f = wheel(u)
    assert f.max() == pytest.approx(0.028, abs=1e-9)
    assert u[np.argmax(f)] == pytest.approx(meta["tip_centre"][0], abs=1e-5)
    # Flank at 70 deg; thickness 30 mm at 10 mm up from the flange back at -70 mm.
    flank = np.linspace(*meta["flank_range"], 7)[1:-1]
    np.testing.assert_allclose(wheel(flank, 1), -np.tan(np.radians(70.0)), rtol=1e-6)
    flank_side = u > meta["tip_centre"][0]
    at_10mm = np.interp(0.010, f[flank_side][::-1], u[flank_side][::-1])
    # The thickness is set on the flank line; with a 14 mm root arc the real
    # profile at 10 mm lies on the arc, 15 um from that line.
    assert at_10mm - (-0.070) == pytest.approx(0.030, abs=2e-5)
    assert meta["nominal_radius"] == 0.425
    assert float(wheel(lo, 1)) == pytest.approx(5.0, rel=1e-3)


def test_conical_wheel_parameters_are_checked():
    with pytest.raises(ParameterError, match="flange_angle_deg"):
        conical_wheel(flange_angle_deg=90.0)
    with pytest.raises(ParameterError, match="flange_thickness"):
        conical_wheel(flange_thickness=0.015)
    with pytest.raises(ParameterError, match="taper"):
        conical_wheel(taper=-0.05)
    steeper = conical_wheel(taper=1 / 40, flange_angle_deg=65)
    assert float(steeper(0.010, 1)) == pytest.approx(-1 / 40, abs=1e-9)


def test_reference_rail_stands_in_for_as60():
    rail = library.get("reference_rail")
    assert "STAND-IN" in rail.provenance and "AS 60" in rail.provenance
    sixty = library.get("60E1")
    np.testing.assert_array_equal(rail.lateral, sixty.lateral)
    placement = place_rail(rail, 1.067, np.arctan(1 / 20), 0.014)
    assert placement.lateral_offset + placement.gauge_point == pytest.approx(0.5335)


def test_en15302_wheels_differ_from_s1002_only_slightly():
    s1002 = library.get("S1002")
    u = np.linspace(-0.050, 0.030, 161)
    for label in "ABHI":
        wheel = library.get(f"RUIC519{label}")
        assert np.abs(wheel(u) - s1002(u)).max() < 1.5e-3
