"""Profiles built from straight lines and tangent circular arcs.

* :func:`rail_head_from_arcs`: a symmetric rail head of a crown arc, a shoulder
  arc, a gauge-corner arc and a straight flank (60E1: R300 / R80 / R13 and a
  1:20 flank, EN 13674-1 as summarised in formulas.md §1.2).
* :func:`conical_wheel`: a wheel with an exactly conical tread, a flange-root
  arc, a straight flank at the flange angle and a flange-tip arc; the
  stand-in for the Queensland Rail LW2 wheel of the reference case.

Both are sampled evenly along the arc length (exact points on each segment)
and interpolated by a quintic spline (s = 0), so the result is C4 where the
geometry is, and follows the curvature jumps of the arc joints within a few
sample steps (``step``). Away from the joints it reproduces the lines and arcs
to rounding error: on the conical tread ``f = -taper * u`` holds to ~1e-15 m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from raildyn.errors import ParameterError, require_positive
from raildyn.profiles.fitting import fit_profile
from raildyn.profiles.profile import Profile
from raildyn.profiles.transforms import RAIL_MAX_DEPTH, WHEEL_MAX_SLOPE

DEFAULT_STEP = 0.1e-3
"""Spacing (m) of the sample points along the profile."""


@dataclass(frozen=True)
class Line:
    """Straight segment from ``start`` to ``end``, points (u, f) in m."""

    start: tuple[float, float]
    end: tuple[float, float]

    @property
    def length(self) -> float:
        return float(np.hypot(self.end[0] - self.start[0], self.end[1] - self.start[1]))

    def points(self, t: np.ndarray) -> np.ndarray:
        a, b = np.asarray(self.start), np.asarray(self.end)
        return a[None, :] + t[:, None] * (b - a)[None, :]


@dataclass(frozen=True)
class Arc:
    """Circular arc about ``centre`` (m) of ``radius`` (m) from polar angle ``start`` to ``end``."""

    centre: tuple[float, float]
    radius: float
    start: float
    end: float

    @property
    def length(self) -> float:
        return abs(self.end - self.start) * self.radius

    def points(self, t: np.ndarray) -> np.ndarray:
        angle = self.start + t * (self.end - self.start)
        return np.column_stack(
            [
                self.centre[0] + self.radius * np.cos(angle),
                self.centre[1] + self.radius * np.sin(angle),
            ]
        )


def _polar(centre: np.ndarray, point: np.ndarray) -> float:
    return float(np.arctan2(point[1] - centre[1], point[0] - centre[0]))


def sample_path(segments: list, step: float = DEFAULT_STEP) -> tuple[np.ndarray, np.ndarray]:
    """Points every ``step`` (m) of arc length along consecutive segments.

    Each segment gets an integer number of equal steps no longer than
    ``step``; its end point is shared with the next segment (kept once).
    """
    pieces = []
    for i, segment in enumerate(segments):
        count = max(2, int(np.ceil(segment.length / step)))
        t = np.linspace(0.0, 1.0, count + 1)
        pts = segment.points(t)
        pieces.append(pts if i == 0 else pts[1:])
    pts = np.vstack(pieces)
    return pts[:, 0], pts[:, 1]


def _head_half(
    crown_radius: float,
    crown_half_width: float,
    shoulder_radius: float,
    shoulder_half_width: float,
    corner_radius: float,
    flank_inclination: float,
    depth: float,
) -> tuple[list, dict]:
    """Segments of the field-side half (u >= 0) of a symmetric head, crown centre first."""
    # Crown: centre on the axis, R1 below the top.
    c1 = np.array([0.0, -crown_radius])
    phi1 = np.arcsin(crown_half_width / crown_radius)  # angle of the normal from vertical
    n1 = np.array([np.sin(phi1), np.cos(phi1)])
    p1 = c1 + crown_radius * n1
    # Shoulder: tangent at p1, centre on the common normal.
    c2 = p1 - shoulder_radius * n1
    if shoulder_half_width <= crown_half_width:
        raise ParameterError(
            "shoulder_half_width", shoulder_half_width, "must exceed crown_half_width"
        )
    s2 = (shoulder_half_width - c2[0]) / shoulder_radius
    if not (np.sin(phi1) < s2 < 1.0):
        raise ParameterError(
            "shoulder_half_width", shoulder_half_width, "is not reachable on the shoulder arc"
        )
    phi2 = np.arcsin(s2)
    n2 = np.array([np.sin(phi2), np.cos(phi2)])
    p2 = c2 + shoulder_radius * n2
    # Gauge corner: tangent at p2, until the tangent is the flank (1:flank_inclination
    # from the vertical, i.e. slope 1/flank_inclination).
    c3 = p2 - corner_radius * n2
    phi3 = np.arctan(1.0 / flank_inclination)
    if phi3 <= phi2:
        raise ParameterError(
            "flank_inclination", flank_inclination, "the corner arc would have to turn back"
        )
    p3 = c3 + corner_radius * np.array([np.sin(phi3), np.cos(phi3)])
    if -p3[1] >= depth:
        raise ParameterError("depth", depth, f"must exceed the corner's end {-p3[1]:.4f} m")
    # Flank: straight down, 1 in (1/flank_inclination) outwards, to the depth.
    p4 = np.array([p3[0] + (p3[1] + depth) * flank_inclination, -depth])
    segments = [
        Arc(tuple(c1), crown_radius, np.pi / 2, _polar(c1, p1)),
        Arc(tuple(c2), shoulder_radius, _polar(c2, p1), _polar(c2, p2)),
        Arc(tuple(c3), corner_radius, _polar(c3, p2), _polar(c3, p3)),
        Line(tuple(p3), tuple(p4)),
    ]
    geometry = {
        "crown_centre": tuple(c1),
        "shoulder_centre": tuple(c2),
        "corner_centre": tuple(c3),
        "crown_end": tuple(p1),
        "shoulder_end": tuple(p2),
        "corner_end": tuple(p3),
        "head_half_width": float(p4[0]),
    }
    return segments, geometry


def rail_head_from_arcs(
    crown_radius: float = 0.300,
    crown_half_width: float = 0.010228,
    shoulder_radius: float = 0.080,
    shoulder_half_width: float = 0.0260265,
    corner_radius: float = 0.013,
    flank_inclination: float = 1.0 / 20.0,
    depth: float = RAIL_MAX_DEPTH,
    step: float = DEFAULT_STEP,
    name: str = "rail_head",
    provenance: str = "",
) -> Profile:
    """A symmetric rail head of tangent arcs and straight flanks, not inclined.

    The crown arc (radius ``crown_radius``, centred on the head centre line
    below the top) runs to ``|u| = crown_half_width``; the shoulder arc
    (``shoulder_radius``), tangent to it, to ``|u| = shoulder_half_width``; the
    gauge-corner arc (``corner_radius``), tangent to that, until its tangent is
    inclined ``flank_inclination`` from the vertical; then a straight flank to
    ``depth`` below the top. Defaults: 60E1 (EN 13674-1 radii and extents,
    formulas.md §1.2: corner ends at 14.30 mm depth, head width 72.0 mm).
    All lengths in m; u = 0 on the head centre line, f = 0 at the top.
    """
    for field_name, value in (
        ("crown_radius", crown_radius),
        ("crown_half_width", crown_half_width),
        ("shoulder_radius", shoulder_radius),
        ("shoulder_half_width", shoulder_half_width),
        ("corner_radius", corner_radius),
        ("flank_inclination", flank_inclination),
        ("depth", depth),
        ("step", step),
    ):
        require_positive(field_name, value)
    if crown_half_width >= crown_radius:
        raise ParameterError("crown_half_width", crown_half_width, "must be < crown_radius")
    segments, geometry = _head_half(
        crown_radius,
        crown_half_width,
        shoulder_radius,
        shoulder_half_width,
        corner_radius,
        flank_inclination,
        depth,
    )
    u, f = sample_path(segments, step)
    lateral = np.concatenate([-u[:0:-1], u])
    height = np.concatenate([f[:0:-1], f])
    meta = {
        "inclination": 0.0,
        "source": "generated",
        "arcs_m": {
            "crown": (crown_radius, geometry["crown_centre"]),
            "shoulder": (shoulder_radius, geometry["shoulder_centre"]),
            "corner": (corner_radius, geometry["corner_centre"]),
        },
        "corner_end_depth": -geometry["corner_end"][1],
        "head_width": 2.0 * geometry["head_half_width"],
    }
    return fit_profile(
        lateral,
        height,
        kind="rail",
        name=name,
        provenance=provenance
        or (
            f"rail head of tangent arcs R{crown_radius * 1e3:g}/R{shoulder_radius * 1e3:g}/"
            f"R{corner_radius * 1e3:g} and a 1:{1 / flank_inclination:g} flank "
            "(raildyn.profiles.library.generators.rail_head_from_arcs)"
        ),
        metadata=meta,
        smoothing=0.0,
    )


def conical_wheel(
    taper: float = 1.0 / 20.0,
    flange_angle_deg: float = 70.0,
    flange_height: float = 0.028,
    flange_thickness: float = 0.030,
    thickness_height: float = 0.010,
    root_radius: float = 0.014,
    tip_radius: float = 0.012,
    nominal_radius: float = 0.425,
    flange_back_to_tape_circle: float = 0.070,
    tread_end: float = 0.060,
    step: float = DEFAULT_STEP,
    max_slope: float = WHEEL_MAX_SLOPE,
    name: str = "conical_wheel",
    provenance: str = "",
) -> Profile:
    """A wheel with a conical tread and a flange of a straight flank between two arcs.

    Geometry (u from the tape circle, positive to the field side; f = increase
    of the rolling radius; all lengths in m):

    * tread: the cone ``f = -taper * u`` from the flange-root arc to ``tread_end``;
    * flange flank: a straight line at ``flange_angle_deg`` from the horizontal
      (slope ``-tan(angle)``) that is ``flange_thickness`` from the flange back
      (``u = -flange_back_to_tape_circle``) at ``thickness_height`` above the
      tape circle (the way EN 15313 measures the flange thickness, 10 mm up;
      the thickness is set on the flank line: where the root arc reaches above
      that height, the real profile there lies slightly off it, 15 um for the
      defaults);
    * flange root: an arc of ``root_radius`` tangent to flank and cone;
    * flange tip: an arc of ``tip_radius`` tangent to the flank whose top is
      ``flange_height`` above the tape circle; the profile ends on its back
      side where the slope reaches ``max_slope`` (the flange back is vertical
      and cannot be a function of u; the contact never reaches it).

    ``nominal_radius`` (rolling radius at the tape circle) is stored in
    ``metadata["nominal_radius"]``; the profile itself is the radius increase.

    Raises
    ------
    ParameterError
        A parameter out of range, or a flange whose tip would lie behind the
        flange back or whose root arc would reach past the tape circle.
    """
    for field_name, value in (
        ("taper", taper),
        ("flange_angle_deg", flange_angle_deg),
        ("flange_height", flange_height),
        ("flange_thickness", flange_thickness),
        ("thickness_height", thickness_height),
        ("root_radius", root_radius),
        ("tip_radius", tip_radius),
        ("nominal_radius", nominal_radius),
        ("flange_back_to_tape_circle", flange_back_to_tape_circle),
        ("tread_end", tread_end),
        ("step", step),
        ("max_slope", max_slope),
    ):
        require_positive(field_name, value)
    if not 30.0 < flange_angle_deg < 85.0:
        raise ParameterError("flange_angle_deg", flange_angle_deg, "must be in (30, 85) deg")
    if thickness_height >= flange_height - tip_radius:
        raise ParameterError(
            "thickness_height", thickness_height, "must lie below the flange-tip arc"
        )
    theta = np.radians(flange_angle_deg)
    slope = np.tan(theta)
    alpha = np.arctan(taper)
    u_back = -flange_back_to_tape_circle
    u_thick = u_back + flange_thickness

    # Tip: centre (uc, h - r) at distance r below the flank line (inside the flange).
    zc = flange_height - tip_radius
    uc = u_thick + (thickness_height - zc - tip_radius / np.cos(theta)) / slope
    if uc - tip_radius < u_back:
        raise ParameterError(
            "flange_thickness",
            flange_thickness,
            f"the flange tip would reach {1e3 * (u_back - uc + tip_radius):.2f} mm behind "
            "the flange back; increase the thickness or reduce the tip radius",
        )
    tip_centre = np.array([uc, zc])
    tip_back = np.arctan(max_slope)  # normal angle from the vertical, back side
    p_start = tip_centre + tip_radius * np.array([-np.sin(tip_back), np.cos(tip_back)])
    p_tip_flank = tip_centre + tip_radius * np.array([np.sin(theta), np.cos(theta)])
    # Root: intersection of the flank with the cone, then the tangent points.
    u_i = (thickness_height + slope * u_thick) / (slope - taper)
    corner = np.array([u_i, -taper * u_i])
    d_flank = np.array([np.cos(theta), -np.sin(theta)])
    d_cone = np.array([np.cos(alpha), -np.sin(alpha)])
    tangent = root_radius * np.tan((theta - alpha) / 2.0)
    p_root_flank = corner - tangent * d_flank
    p_root_cone = corner + tangent * d_cone
    root_centre = p_root_cone + root_radius * np.array([np.sin(alpha), np.cos(alpha)])
    if p_root_cone[0] >= 0.0 or p_root_flank[0] <= p_tip_flank[0]:
        raise ParameterError(
            "root_radius", root_radius, "the flange root arc does not fit between tip and tread"
        )
    if tread_end <= 0.0:
        raise ParameterError("tread_end", tread_end, "must be on the field side (> 0)")
    segments = [
        Arc(
            tuple(tip_centre),
            tip_radius,
            _polar(tip_centre, p_start),
            _polar(tip_centre, p_tip_flank),
        ),
        Line(tuple(p_tip_flank), tuple(p_root_flank)),
        Arc(
            tuple(root_centre),
            root_radius,
            _polar(root_centre, p_root_flank),
            _polar(root_centre, p_root_cone),
        ),
        Line(tuple(p_root_cone), (tread_end, -taper * tread_end)),
    ]
    u, f = sample_path(segments, step)
    meta = {
        "flange_back_to_tape_circle": float(flange_back_to_tape_circle),
        "nominal_radius": float(nominal_radius),
        "taper": float(taper),
        "flange_angle_deg": float(flange_angle_deg),
        "flange_height": float(flange_height),
        "flange_thickness": float(flange_thickness),
        "thickness_height": float(thickness_height),
        "root_radius": float(root_radius),
        "tip_radius": float(tip_radius),
        "cone_start": float(p_root_cone[0]),
        "flank_range": (float(p_tip_flank[0]), float(p_root_flank[0])),
        "tip_centre": (float(uc), float(zc)),
        "source": "generated",
    }
    return fit_profile(
        u,
        f,
        kind="wheel",
        name=name,
        provenance=provenance
        or (
            f"conical wheel 1:{1 / taper:g}, flange {flange_angle_deg:g} deg, height "
            f"{flange_height * 1e3:g} mm, thickness {flange_thickness * 1e3:g} mm "
            "(raildyn.profiles.library.generators.conical_wheel)"
        ),
        metadata=meta,
        smoothing=0.0,
    )
