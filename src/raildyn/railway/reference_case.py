"""Track and wheel geometry of the reference case (thesis chapter 4).

The reference pair (thesis ch. 4; :data:`raildyn.validation.reference.REFERENCE_SOURCE`):
a 1:20 conical tread wheel of 0.425 m nominal rolling radius with a flange of about 70 degrees
(``raildyn.profiles.library`` "reference_wheel"), on a 60E1-like head inclined
1:20 ("reference_rail"), gauge 1067 mm. The thesis gives the distance between
the contact points of the centred wheelset, 1140 mm, and the shift at which
flange contact starts, about 9.5 mm; the wheels' back-to-back distance is not
given and is chosen here:

* the centred contact distance does not depend on the back-to-back distance
  (the 1:20 cone on the 1:20 inclined head touches at the rail's head centre
  line): 1137.0 mm, inside 1140 +- 5 mm;
* the flange clearance does: each millimetre of back-to-back moves flange
  contact by half a millimetre. :data:`REFERENCE_BACK_TO_BACK` = 989.8 mm puts
  the jump onto the flange at 9.48 mm (the rigid geometry of
  :mod:`raildyn.contact.geometry`; it is found again by
  :func:`back_to_back_for_flange_contact` and checked in the tests).

Both functions are cached: the profiles and placements are built once.
"""

from __future__ import annotations

from functools import cache

import numpy as np

from raildyn.contact.layout import DEFAULT_GAUGE_DEPTH, Track, WheelsetProfiles
from raildyn.errors import ParameterError

REFERENCE_GAUGE = 1.067
"""Track gauge (m), narrow gauge of the reference case."""

REFERENCE_INCLINATION = 1.0 / 20.0
"""Rail inclination of the reference case (1 in 20)."""

REFERENCE_NOMINAL_RADIUS = 0.425
"""Nominal rolling radius (m) of the reference wheels."""

REFERENCE_BACK_TO_BACK = 0.9898
"""Wheel back-to-back distance (m) chosen so that flange contact starts near 9.5 mm."""

REFERENCE_FLANGE_CONTACT_SHIFT = 0.0095
"""Lateral shift (m) at which the thesis reports flange contact (approximately)."""


def _reference_profiles():
    """The reference wheel and rail profiles of the profile library."""
    from raildyn.profiles.library import get

    return get("reference_wheel"), get("reference_rail")


@cache
def reference_track() -> Track:
    """The reference case's track: reference rail, gauge 1067 mm, inclination 1:20."""
    _, rail = _reference_profiles()
    return Track(
        rail=rail,
        gauge=REFERENCE_GAUGE,
        inclination=REFERENCE_INCLINATION,
        gauge_depth=DEFAULT_GAUGE_DEPTH,
    )


def _wheelset(back_to_back: float) -> WheelsetProfiles:
    wheel, _ = _reference_profiles()
    return WheelsetProfiles.from_back_to_back(
        wheel, back_to_back=back_to_back, nominal_radius=REFERENCE_NOMINAL_RADIUS
    )


@cache
def reference_wheelset_profiles() -> WheelsetProfiles:
    """The reference wheelset: two reference wheels at :data:`REFERENCE_BACK_TO_BACK`."""
    return _wheelset(REFERENCE_BACK_TO_BACK)


def flange_contact_for_back_to_back(back_to_back: float) -> float:
    """Shift (m) of flange contact of the reference pair at a back-to-back distance (m)."""
    from raildyn.contact.characteristics import flange_contact_shift
    from raildyn.contact.geometry import ContactGeometry

    geometry = ContactGeometry(reference_track(), _wheelset(back_to_back))
    shifts = np.linspace(0.0, 0.015, 301)
    table = geometry.sweep(shifts)
    shift = flange_contact_shift(table, geometry)
    if shift is None:
        raise ParameterError(
            "back_to_back", back_to_back, "no flange contact within 15 mm of lateral shift"
        )
    return shift


def back_to_back_for_flange_contact(
    shift: float = REFERENCE_FLANGE_CONTACT_SHIFT, tolerance: float = 1e-6
) -> float:
    """Back-to-back distance (m) at which flange contact of the reference pair starts at ``shift``.

    Bisection on :func:`flange_contact_for_back_to_back`, which falls by about
    half a millimetre per millimetre of back-to-back distance.
    """
    low, high = 0.980, 1.000
    f_low = flange_contact_for_back_to_back(low) - shift
    f_high = flange_contact_for_back_to_back(high) - shift
    if f_low < 0.0 or f_high > 0.0:
        raise ParameterError("shift", shift, "outside the range of 980 to 1000 mm back-to-back")
    while high - low > tolerance:
        mid = 0.5 * (low + high)
        if flange_contact_for_back_to_back(mid) > shift:
            low = mid
        else:
            high = mid
    return 0.5 * (low + high)
