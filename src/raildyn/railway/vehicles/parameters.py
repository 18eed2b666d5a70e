"""Parameters of the wheelset-in-bogie model, validated on construction.

Defaults are the reference case (thesis chapter 4, Tables 4.1 and 4.2; the source
is :data:`raildyn.validation.reference.REFERENCE_SOURCE`): a 1200 kg wheelset connected to a
10 000 kg sprung mass (the bogie frame) by linear springs and dampers in x, y
and z, one set on each side, 0.7 m apart laterally, attached on the axle axis.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass, field, fields, replace

import numpy as np

from raildyn.errors import ParameterError, require_positive
from raildyn.limits import FRICTION


@dataclass(frozen=True)
class RigidBodyInertia:
    """Mass (kg) and principal moments of inertia (kg m^2) about body axes.

    Body axes: x forward (roll), y along the axle to the left (pitch; the axle's
    spin for a wheelset), z up (yaw).
    """

    mass: float
    roll_inertia: float
    pitch_inertia: float
    yaw_inertia: float

    def validate(self, name: str) -> None:
        """Raise :class:`ParameterError` naming ``name.field`` if a value is not physical."""
        require_positive(f"{name}.mass", self.mass)
        for f in ("roll_inertia", "pitch_inertia", "yaw_inertia"):
            require_positive(f"{name}.{f}", getattr(self, f))
        i = sorted((self.roll_inertia, self.pitch_inertia, self.yaw_inertia))
        # Principal moments of a real body obey the triangle inequality.
        if i[2] > i[0] + i[1] * (1 + 1e-12):
            raise ParameterError(
                f"{name}.inertia",
                (self.roll_inertia, self.pitch_inertia, self.yaw_inertia),
                "principal moments violate the triangle inequality (no real body has them)",
            )

    @property
    def inertia_tensor(self) -> np.ndarray:
        """Diagonal inertia tensor (kg m^2) in body axes."""
        return np.diag([self.roll_inertia, self.pitch_inertia, self.yaw_inertia])


@dataclass(frozen=True)
class SpringDamper:
    """Linear stiffness (N/m) and viscous damping (N s/m) along one track axis."""

    stiffness: float
    damping: float

    def validate(self, name: str) -> None:
        require_positive(f"{name}.stiffness", self.stiffness, allow_zero=True)
        require_positive(f"{name}.damping", self.damping, allow_zero=True)


@dataclass(frozen=True)
class Suspension:
    """Primary suspension, per side, between the wheelset and the bogie frame (Table 4.1).

    Attributes
    ----------
    longitudinal, lateral, vertical
        Spring and damper along the track's x, y and z axes, one per side.
    half_spacing
        Half the lateral distance (m) between the right and left sets
        (0.7 m apart in the reference case).
    """

    longitudinal: SpringDamper = field(default_factory=lambda: SpringDamper(20e4, 10e3))
    lateral: SpringDamper = field(default_factory=lambda: SpringDamper(8e4, 6e3))
    vertical: SpringDamper = field(default_factory=lambda: SpringDamper(5e4, 4e3))
    half_spacing: float = 0.35

    def validate(self, name: str = "suspension") -> None:
        for f in ("longitudinal", "lateral", "vertical"):
            getattr(self, f).validate(f"{name}.{f}")
        require_positive(f"{name}.half_spacing", self.half_spacing)


@dataclass(frozen=True)
class WheelsetInBogieParameters:
    """Everything that defines the wheelset-in-bogie model apart from the profiles.

    Attributes
    ----------
    wheelset, bogie_frame
        Inertia of the two moving bodies (Table 4.2).
    suspension
        Primary suspension (Table 4.1).
    friction
        Coefficient of friction at both contacts (0.3 in the reference case).
    frame_height
        Height (m) of the bogie frame's centre of mass above the axle axis
        (not given in the thesis; 0 puts it on the axle axis, the attachment
        height of the suspension).
    """

    wheelset: RigidBodyInertia = field(
        default_factory=lambda: RigidBodyInertia(1200.0, 720.0, 112.0, 720.0)
    )
    bogie_frame: RigidBodyInertia = field(
        default_factory=lambda: RigidBodyInertia(10000.0, 20000.0, 15000.0, 20000.0)
    )
    suspension: Suspension = field(default_factory=Suspension)
    friction: float = 0.3
    frame_height: float = 0.0

    def __post_init__(self) -> None:
        self.wheelset.validate("wheelset")
        self.bogie_frame.validate("bogie_frame")
        self.suspension.validate("suspension")
        FRICTION.check("friction", self.friction)
        if not np.isfinite(self.frame_height):
            raise ParameterError("frame_height", self.frame_height, "must be finite")

    def with_changes(self, **changes) -> WheelsetInBogieParameters:
        """A copy with fields replaced (validated again)."""
        known = [f.name for f in fields(self)]
        for name in sorted(set(changes) - set(known)):
            close = difflib.get_close_matches(name, known, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else f"; known: {', '.join(known)}"
            raise ParameterError(
                name, changes[name], "unknown parameter of the wheelset-in-bogie model" + hint
            )
        return replace(self, **changes)
