"""The wheelset's cross-section on its two rails, kept in a results file to draw it later.

A results file holds time histories only; to draw the wheels on the rails to scale
the animation (:mod:`raildyn.results.animation`) also needs the profiles and where
they sit. :func:`cross_section_attrs` turns the model's
:class:`~raildyn.contact.layout.Track` and
:class:`~raildyn.contact.layout.WheelsetProfiles` into dataset attributes (numbers
and float arrays, which netCDF stores); :class:`CrossSection` reads them back and
gives the curves in the track frame (y left, z up, metres), as
:mod:`raildyn.contact.layout` defines them:

* rail of side ``s`` (sign ``sigma``, ``-1`` right, ``+1`` left), profile ``f(u)``
  inclined by the cant angle ``c``:
  ``y = sigma (d + u cos c - f sin c)``, ``z = h + u sin c + f cos c`` with the rail
  frame's lateral offset ``d`` and height ``h``;
* wheel of side ``s`` in the wheelset frame (the section through the axle, below it):
  ``y_b = sigma (t + u)``, ``z_b = -(r0 + f(u))`` with the tape-circle offset ``t``
  and the nominal radius ``r0``; rolled by the roll angle about x and moved to the
  wheelset centre.

The profiles are stored sampled every :data:`PROFILE_STEP` along ``u``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from raildyn.conventions import SIDES, lateral_sign
from raildyn.errors import ParameterError

PROFILE_STEP = 0.5e-3
"""Spacing (m) of the profile points stored in the results attributes."""

PREFIX = "cross_section_"
"""Prefix of every attribute this module writes."""

_SCALARS = ("rail_lateral_offset", "rail_vertical_offset", "wheel_nominal_radius")
_CURVES = ("rail_lateral", "rail_height", "wheel_lateral", "wheel_height")


def _sampled(profile) -> tuple[np.ndarray, np.ndarray]:
    """Points of ``profile`` every :data:`PROFILE_STEP` over its domain (m)."""
    lo, hi = profile.domain
    n = max(2, int(np.ceil((hi - lo) / PROFILE_STEP)) + 1)
    u = np.linspace(lo, hi, n)
    return u, np.asarray(profile(u), dtype=float)


def cross_section_attrs(track, wheelset_profiles) -> dict[str, Any]:
    """Attributes that describe the wheels on the rails, for a results dataset.

    Parameters
    ----------
    track
        A :class:`raildyn.contact.layout.Track` (rail profiles, gauge, inclination).
    wheelset_profiles
        A :class:`raildyn.contact.layout.WheelsetProfiles` (wheel profiles, radii,
        tape-circle offset).

    Returns
    -------
    dict
        ``cross_section_*`` keys: the cant angle (rad), the tape-circle offset (m),
        and per side (``right``, ``left``) the rail placement (m), the wheel's
        nominal radius (m), the profile names and the sampled profiles (m).
    """
    attrs: dict[str, Any] = {
        f"{PREFIX}cant_angle": float(track.cant_angle),
        f"{PREFIX}tape_circle_offset": float(wheelset_profiles.tape_circle_offset),
    }
    for side in SIDES:
        key = f"{PREFIX}{side.label}_"
        rail, wheel = track.rail_profile(side), wheelset_profiles.wheel_profile(side)
        placement = track.placement(side)
        rail_u, rail_f = _sampled(rail)
        wheel_u, wheel_f = _sampled(wheel)
        attrs |= {
            f"{key}rail_profile": str(rail.name),
            f"{key}wheel_profile": str(wheel.name),
            f"{key}rail_lateral_offset": float(placement.lateral_offset),
            f"{key}rail_vertical_offset": float(placement.vertical_offset),
            f"{key}wheel_nominal_radius": float(wheelset_profiles.radius(side)),
            f"{key}rail_lateral": rail_u,
            f"{key}rail_height": rail_f,
            f"{key}wheel_lateral": wheel_u,
            f"{key}wheel_height": wheel_f,
        }
    return attrs


def required_attrs() -> tuple[str, ...]:
    """Names of the attributes :meth:`CrossSection.from_attrs` needs."""
    names = [f"{PREFIX}cant_angle", f"{PREFIX}tape_circle_offset"]
    for side in SIDES:
        names += [f"{PREFIX}{side.label}_{n}" for n in (*_SCALARS, *_CURVES)]
    return tuple(names)


def missing_attrs(attrs: Mapping[str, Any]) -> list[str]:
    """The attributes of :func:`required_attrs` that ``attrs`` lacks."""
    return [name for name in required_attrs() if name not in attrs]


@dataclass(frozen=True)
class SideSection:
    """One side's rail (placed in the track frame) and wheel profile.

    Attributes
    ----------
    sign
        ``-1`` for the right side, ``+1`` for the left (track y points left).
    rail_y, rail_z
        Rail head curve in the track frame (m).
    wheel_lateral, wheel_height
        Wheel profile ``u`` and ``f(u)`` (m), internal convention.
    nominal_radius
        Rolling radius at the tape circle (m).
    """

    sign: float
    rail_y: np.ndarray
    rail_z: np.ndarray
    wheel_lateral: np.ndarray
    wheel_height: np.ndarray
    nominal_radius: float


@dataclass(frozen=True)
class CrossSection:
    """Rails and wheels of a run, read back from the results attributes.

    Attributes
    ----------
    sides
        :class:`SideSection` by contact label (``"right"``, ``"left"``).
    tape_circle_offset
        Distance (m) from the wheelset centre plane to each tape circle.
    cant_angle
        Rail inclination (rad).
    """

    sides: dict[str, SideSection]
    tape_circle_offset: float
    cant_angle: float

    @classmethod
    def from_attrs(cls, attrs: Mapping[str, Any]) -> CrossSection:
        """Rebuild the cross-section from the attributes of :func:`cross_section_attrs`.

        Raises
        ------
        ParameterError
            Naming the missing attributes (results written by a model that does
            not store its profiles, such as the track-following model).
        """
        missing = missing_attrs(attrs)
        if missing:
            raise ParameterError(
                "results attributes", ", ".join(missing), "missing (profiles and placement)"
            )
        cant = float(attrs[f"{PREFIX}cant_angle"])
        c, s = np.cos(cant), np.sin(cant)
        sides = {}
        for side in SIDES:
            key = f"{PREFIX}{side.label}_"
            sign = lateral_sign(side)
            u = np.asarray(attrs[f"{key}rail_lateral"], dtype=float)
            f = np.asarray(attrs[f"{key}rail_height"], dtype=float)
            sides[side.label] = SideSection(
                sign=sign,
                rail_y=sign * (float(attrs[f"{key}rail_lateral_offset"]) + c * u - s * f),
                rail_z=float(attrs[f"{key}rail_vertical_offset"]) + s * u + c * f,
                wheel_lateral=np.asarray(attrs[f"{key}wheel_lateral"], dtype=float),
                wheel_height=np.asarray(attrs[f"{key}wheel_height"], dtype=float),
                nominal_radius=float(attrs[f"{key}wheel_nominal_radius"]),
            )
        return cls(sides, float(attrs[f"{PREFIX}tape_circle_offset"]), cant)

    def wheel_in_wheelset(self, label: str) -> tuple[np.ndarray, np.ndarray]:
        """The wheel profile of side ``label`` in the wheelset frame (m): ``(y_b, z_b)``."""
        side = self.sides[label]
        y = side.sign * (self.tape_circle_offset + side.wheel_lateral)
        return y, -(side.nominal_radius + side.wheel_height)

    def wheel_curve(
        self, label: str, lateral: float, vertical: float, roll: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """The wheel profile of side ``label`` in the track frame (m).

        Parameters
        ----------
        label
            ``"right"`` or ``"left"``.
        lateral, vertical
            Position (m) of the wheelset centre in the track frame.
        roll
            Wheelset roll angle (rad, positive about +x).
        """
        y_b, z_b = self.wheel_in_wheelset(label)
        return place(y_b, z_b, lateral, vertical, roll)


def place(y_b, z_b, lateral: float, vertical: float, roll: float):
    """Points ``(y_b, z_b)`` of the wheelset frame in the track frame (m).

    A rotation by ``roll`` (rad) about x, then a translation to ``(lateral, vertical)``.
    """
    c, s = np.cos(roll), np.sin(roll)
    y_b, z_b = np.asarray(y_b, dtype=float), np.asarray(z_b, dtype=float)
    return lateral + c * y_b - s * z_b, vertical + s * y_b + c * z_b


def curve_normal(y: np.ndarray, z: np.ndarray, point: tuple[float, float]):
    """Unit tangent and upward unit normal of the polyline ``(y, z)`` nearest ``point``.

    The tangent points towards +y; the normal is the tangent turned by +90 degrees
    (so it points up, out of a rail head). Returns ``(tangent, normal)``.
    """
    d = np.hypot(y - point[0], z - point[1])
    i = int(np.clip(np.argmin(d), 1, y.size - 2))
    t = np.array([y[i + 1] - y[i - 1], z[i + 1] - z[i - 1]])
    t = t / np.hypot(*t)
    if t[0] < 0.0:
        t = -t
    return t, np.array([-t[1], t[0]])


def distance_to_curve(y: np.ndarray, z: np.ndarray, point: tuple[float, float]) -> float:
    """Shortest distance (same unit) from ``point`` to the polyline ``(y, z)``."""
    p = np.asarray(point, dtype=float)
    a = np.column_stack([y[:-1], z[:-1]])
    b = np.column_stack([y[1:], z[1:]])
    ab = b - a
    length2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    w = np.clip(np.einsum("ij,ij->i", p - a, ab) / length2, 0.0, 1.0)
    nearest = a + w[:, None] * ab
    return float(np.min(np.hypot(*(nearest - p).T)))
