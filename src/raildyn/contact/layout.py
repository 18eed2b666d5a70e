"""Where the profiles sit: the track (two rails) and the wheelset's two wheels.

This module turns profiles plus track data (gauge, rail inclination, wheel
back-to-back distance) into the fixed placements that both the rigid contact
geometry (:mod:`raildyn.contact.geometry`) and the inertial-frame contact
constraints (:mod:`raildyn.railway.wheel_rail`) use, so there is one definition.

Rail frame of a side ``s`` (sign ``sigma = lateral_sign(s)``)
    Origin at the rail profile's origin (``u = 0``, ``f = 0``); in the track
    frame at ``y = sigma * lateral_offset``, ``z = vertical_offset``; rotated
    about the track ``x`` axis by ``sigma * cant_angle`` so that the head leans
    towards the track centre (for an inclination of 1:20, ``cant_angle =
    atan(1/20)``). A rail point of surface parameters ``(x, u)`` is, in the rail
    frame, ``[x, sigma * u, f(u)]``.

Wheel of a side in the wheelset frame
    (x forward, y along the axle to the left, z up at rest): the tape circle
    lies in the plane ``y = sigma * tape_circle_offset``; the wheel point of
    surface parameters ``(phi, u)`` is
    ``[r(u) sin(phi), sigma * (tape_circle_offset + u), -r(u) cos(phi)]`` with
    ``r(u) = nominal_radius + f(u)`` (``phi = 0`` at the bottom of the wheel).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from raildyn.conventions import Side
from raildyn.errors import ParameterError, ProfileError, require_positive
from raildyn.profiles.profile import Profile, ProfileKind

DEFAULT_GAUGE_DEPTH = 0.014
"""Depth (m) below the top of rail at which the gauge is measured (EN 13848-1)."""


@dataclass(frozen=True)
class RailPlacement:
    """Fixed placement of one rail's profile frame in the track frame.

    Attributes
    ----------
    lateral_offset
        Distance (m) of the rail frame origin from the track centre line
        (positive; the origin is at ``y = sigma * lateral_offset``).
    vertical_offset
        Height (m) of the rail frame origin; chosen so that the highest point
        of the inclined head is at ``z = 0``.
    cant_angle
        Inclination of the rail (rad), positive towards the track centre.
    gauge_point
        Local outward coordinate (m, in the inclined frame, from the origin) of
        the gauge point.
    """

    lateral_offset: float
    vertical_offset: float
    cant_angle: float
    gauge_point: float


def _inclined(profile: Profile, cant_angle: float, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Outward and vertical coordinates of profile points after inclining the head.

    The rotation is counter-clockwise by ``cant_angle`` in the local
    (outward, up) plane, which tilts the crown's normal towards the track centre.
    """
    f = profile(u)
    c, s = np.cos(cant_angle), np.sin(cant_angle)
    return c * u - s * f, s * u + c * f


def place_rail(
    profile: Profile, gauge: float, cant_angle: float, gauge_depth: float
) -> RailPlacement:
    """Place a rail so that its gauge point lies at ``gauge / 2`` from the centre line.

    The gauge point is the point of the gauge face ``gauge_depth`` below the
    highest point of the inclined head (EN 13848-1: 14 mm).
    """
    lo, hi = profile.domain
    u = np.linspace(lo, hi, 4001)
    _, up = _inclined(profile, cant_angle, u)
    top = int(np.argmax(up))
    level = up[top] - gauge_depth
    below = np.nonzero(up[:top] <= level)[0]
    if below.size == 0:
        raise ProfileError(
            f"the rail head does not reach {gauge_depth * 1e3:.1f} mm below its top on the "
            f"gauge side (it ends {1e3 * (up[top] - up[0]):.2f} mm below), so the gauge point "
            "cannot be found",
            profile.name,
        )
    i = int(below[-1])

    def depth_residual(x: float) -> float:
        return float(_inclined(profile, cant_angle, np.array([x]))[1][0] - level)

    u_gauge = brentq(depth_residual, u[i], u[i + 1], xtol=1e-13)
    gauge_point = float(_inclined(profile, cant_angle, np.array([u_gauge]))[0][0])
    return RailPlacement(
        lateral_offset=gauge / 2.0 - gauge_point,
        vertical_offset=-float(up[top]),
        cant_angle=cant_angle,
        gauge_point=gauge_point,
    )


@dataclass(frozen=True)
class Track:
    """A straight track: two rails placed by gauge and inclination.

    Parameters
    ----------
    rail
        Rail profile (internal convention, *not* inclined), used on both sides
        unless ``right_rail`` is given.
    gauge
        Track gauge (m), between the gauge points.
    inclination
        Rail inclination as a slope (1/20 for 1 in 20; 0 when the profile is
        already inclined, as the Manchester benchmark rail is).
    gauge_depth
        Depth (m) of the gauge point below the top of rail.
    right_rail
        Optional different profile for the right rail.
    """

    rail: Profile
    gauge: float = 1.067
    inclination: float = 1.0 / 20.0
    gauge_depth: float = DEFAULT_GAUGE_DEPTH
    right_rail: Profile | None = None
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        require_positive("track.gauge", self.gauge)
        require_positive("track.gauge_depth", self.gauge_depth)
        if not (-0.2 < self.inclination < 0.2):
            raise ParameterError(
                "track.inclination", self.inclination, "must be a slope in (-0.2, 0.2)"
            )
        for p in (self.rail, self.right_rail):
            if p is not None and p.kind != ProfileKind.RAIL:
                raise ParameterError("track.rail", p.name, "is not a rail profile")

    @property
    def cant_angle(self) -> float:
        """Rail inclination angle (rad)."""
        return float(np.arctan(self.inclination))

    def rail_profile(self, side: Side) -> Profile:
        """The profile of the rail on ``side``."""
        if side == Side.RIGHT and self.right_rail is not None:
            return self.right_rail
        return self.rail

    def placement(self, side: Side) -> RailPlacement:
        """Placement of the rail frame on ``side`` (cached)."""
        key = ("placement", int(side))
        if key not in self._cache:
            self._cache[key] = place_rail(
                self.rail_profile(side), self.gauge, self.cant_angle, self.gauge_depth
            )
        return self._cache[key]


@dataclass(frozen=True)
class WheelsetProfiles:
    """The two wheels of a wheelset: profile, radius and where the tape circles are.

    Parameters
    ----------
    wheel
        Wheel profile (internal convention), used on both sides unless
        ``right_wheel`` is given.
    nominal_radius
        Rolling radius at the tape circle (m).
    tape_circle_offset
        Distance (m) from the wheelset's centre plane to each tape circle.
    right_wheel, right_nominal_radius
        Optional different right wheel (profile and radius).
    """

    wheel: Profile
    nominal_radius: float = 0.425
    tape_circle_offset: float = 0.570
    right_wheel: Profile | None = None
    right_nominal_radius: float | None = None

    def __post_init__(self) -> None:
        require_positive("wheelset.nominal_radius", self.nominal_radius)
        require_positive("wheelset.tape_circle_offset", self.tape_circle_offset)
        for p in (self.wheel, self.right_wheel):
            if p is not None and p.kind != ProfileKind.WHEEL:
                raise ParameterError("wheelset.wheel", p.name, "is not a wheel profile")

    @classmethod
    def from_back_to_back(
        cls,
        wheel: Profile,
        back_to_back: float,
        nominal_radius: float,
        flange_back_to_tape_circle: float | None = None,
        **kwargs,
    ) -> WheelsetProfiles:
        """Place the wheels by their back-to-back distance (m).

        ``flange_back_to_tape_circle`` (m) is the lateral distance from the
        flange back to the tape circle: 0.070 for S1002 and the EN 15302
        profiles; by default it is read from ``wheel.metadata["flange_back_to_tape_circle"]``
        and falls back to 0.070.
        """
        require_positive("wheelset.back_to_back", back_to_back)
        if flange_back_to_tape_circle is None:
            flange_back_to_tape_circle = float(
                wheel.metadata.get("flange_back_to_tape_circle", 0.070)
            )
        return cls(
            wheel=wheel,
            nominal_radius=nominal_radius,
            tape_circle_offset=back_to_back / 2.0 + flange_back_to_tape_circle,
            **kwargs,
        )

    def wheel_profile(self, side: Side) -> Profile:
        """The profile of the wheel on ``side``."""
        if side == Side.RIGHT and self.right_wheel is not None:
            return self.right_wheel
        return self.wheel

    def radius(self, side: Side) -> float:
        """Nominal rolling radius (m) of the wheel on ``side``."""
        if side == Side.RIGHT and self.right_nominal_radius is not None:
            return self.right_nominal_radius
        return self.nominal_radius


def flange_face(wheel: Profile, depth: float) -> float | None:
    """Wheel profile coordinate ``u`` (m) of the flange's gauge face ``depth`` (m) below the tread.

    The first point from the tape circle (``u = 0``) towards the flange
    (``u < 0``) at which the radius has grown by ``depth``: there the flange
    meets the rail's gauge point (:data:`DEFAULT_GAUGE_DEPTH` below the top) when
    the tape circle rests on the rail. ``None`` for a wheel without a flange that
    high (a conical test wheel), or when the profile is not steeper than 45 degrees there
    (a tread, not a flange face: real flange faces are at 60-75 degrees).
    """
    lo, _ = wheel.domain
    u = np.linspace(0.0, lo, max(int(np.ceil(-lo / 5e-5)), 2) + 1)
    above = np.nonzero(wheel(u) >= depth)[0]
    if lo >= 0.0 or above.size == 0 or above[0] == 0:
        return None
    k = int(above[0])
    face = float(brentq(lambda x: float(wheel(x)) - depth, u[k], u[k - 1], xtol=1e-9))
    return face if abs(float(wheel(face, 1))) > 1.0 else None


def check_wheelset_fits(track: Track, wheelset: WheelsetProfiles) -> None:
    """Raise :class:`ParameterError` if the wheelset's flanges cannot pass between the rails.

    The distance between the two flanges' gauge faces at the gauge depth
    (:func:`flange_face`), ``2 c + u_left + u_right`` with ``c`` the tape-circle
    offset, must be less than the gauge: otherwise, with the wheelset centred, the
    flanges stand on the rail heads instead of inside them. Wheels without a flange
    are not checked.
    """
    faces = []
    for side in (Side.RIGHT, Side.LEFT):
        u = flange_face(wheelset.wheel_profile(side), track.gauge_depth)
        if u is None:
            return
        faces.append(u)
    distance = 2.0 * wheelset.tape_circle_offset + sum(faces)
    if distance < track.gauge:
        return
    back = float(wheelset.wheel.metadata.get("flange_back_to_tape_circle", 0.070))
    back_to_back = 2.0 * (wheelset.tape_circle_offset - back)
    thickness = [back + u for u in faces]
    raise ParameterError(
        "wheelset.back_to_back",
        f"{back_to_back * 1e3:.5g} mm",
        f"with flanges {thickness[0] * 1e3:.3g} and {thickness[1] * 1e3:.3g} mm thick (at "
        f"{track.gauge_depth * 1e3:g} mm below the tread) the flange faces are "
        f"{distance * 1e3:.5g} mm apart, not less than the gauge {track.gauge * 1e3:.5g} mm: "
        "the wheelset cannot sit between the rails (its flanges would stand on the rail heads)",
    )
