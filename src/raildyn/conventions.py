"""Axes, signs, sides and physical constants: the one place they live.

Track frame (inertial)
    x along the track in the direction of travel, y lateral to the left, z up
    (right-handed). Origin on the track centre line at the height of the
    top of the rails.

Sides
    The right wheel/rail is contact 1, the left one contact 2, as in the
    reference case (thesis chapter 4).

Profiles (internal convention, see :mod:`raildyn.profiles`)
    Every 2-D profile is a function ``f(u)`` of a *local lateral coordinate*
    ``u`` in metres that is positive towards the field side (away from the
    track centre line), for both wheels and rails and for both sides. A side
    maps it to the track frame through :func:`lateral_sign`:
    ``y_track = lateral_sign(side) * (offset + u)``.

    * wheel: ``u = 0`` at the tape circle, ``f(u)`` is the increase of the
      rolling radius over the nominal one (positive towards the flange tip,
      which lies at negative ``u``);
    * rail: ``u = 0`` at the rail-head centre line, ``f(u)`` is the height of
      the head above its top (``f <= 0``), positive up; the gauge face lies at
      negative ``u``.

Units
    SI throughout the library (m, kg, s, N, rad). Millimetres only at file and
    command-line boundaries, converted on read and write.
"""

from __future__ import annotations

from enum import IntEnum

#: Gravitational acceleration (m/s^2). 9.81 reproduces the reference case's
#: wheel load of 54.9 kN = (1200 + 10000) kg * 9.81 / 2.
GRAVITY = 9.81


class Side(IntEnum):
    """Side of the vehicle, numbered as the contacts of the reference case."""

    RIGHT = 1
    LEFT = 2

    @property
    def label(self) -> str:
        return self.name.lower()


def lateral_sign(side: Side) -> float:
    """Sign that maps a side's outward local lateral coordinate to track ``y``.

    The track ``y`` axis points left, so outward on the left is ``+y`` and
    outward on the right is ``-y``.
    """
    return 1.0 if side == Side.LEFT else -1.0


SIDES = (Side.RIGHT, Side.LEFT)

MM = 1e-3
"""Metres per millimetre, for converting at file and command-line boundaries."""
