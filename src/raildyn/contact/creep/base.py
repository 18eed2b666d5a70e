"""The one interface of every creep model: creepages + normal contact -> (Fx, Fy, Mz).

Every model is a small immutable class with the method
``forces(creepage, normal_force, ellipse, material, friction=None, speed=0.0)``
returning :class:`CreepForces`: the creep forces **on the wheel**, in the
contact frame ``(t1, t2, n)`` of :mod:`raildyn.contact.creepage`, pointing
along the creepage (raildyn's convention). The force on the rail is the
opposite. Models are chosen by name with :func:`raildyn.contact.creep.creep_model`.

Friction is a :class:`Friction`: Polach's (2005) law falling with the slip
velocity ``w`` (m/s), ``mu = mu0 [(1 - A) exp(-B w) + A]``; a constant
coefficient is ``A = 1`` (``Friction.constant(0.3)``). A plain float passed as
``friction`` means a constant coefficient.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from raildyn.contact.creepage import Creepage
from raildyn.contact.normal import ContactEllipse, Material
from raildyn.errors import ContactError


@dataclass(frozen=True)
class CreepForces:
    """Creep forces on the wheel in the contact frame.

    Attributes
    ----------
    longitudinal
        ``Fx`` along ``t1`` (N).
    lateral
        ``Fy`` along ``t2`` (N).
    spin_moment
        ``Mz`` about ``n`` (N m).
    """

    longitudinal: float
    lateral: float
    spin_moment: float

    @property
    def tangential(self) -> float:
        """Magnitude of the tangential force ``sqrt(Fx^2 + Fy^2)`` (N)."""
        return math.hypot(self.longitudinal, self.lateral)


@dataclass(frozen=True)
class Friction:
    """Coefficient of friction, constant or falling with slip velocity (Polach 2005).

    ``mu(w) = static * [(1 - kinetic_ratio) * exp(-decay * w) + kinetic_ratio]``

    Parameters
    ----------
    static
        ``mu0``, the coefficient at zero slip velocity (-), > 0.
    kinetic_ratio
        ``A = mu_inf / mu0`` (-), in (0, 1]; 1 = constant friction.
    decay
        ``B`` (s/m), >= 0: rate of the exponential fall with slip velocity.
    """

    static: float
    kinetic_ratio: float = 1.0
    decay: float = 0.0

    def __post_init__(self) -> None:
        check_friction(self.static, "friction.static")
        ratio = float(self.kinetic_ratio)
        if not (math.isfinite(ratio) and 0.0 < ratio <= 1.0):
            raise ContactError(
                f"friction.kinetic_ratio = {self.kinetic_ratio!r}: must be in (0, 1]"
            )
        decay = float(self.decay)
        if not (math.isfinite(decay) and decay >= 0.0):
            raise ContactError(f"friction.decay = {self.decay!r} s/m: must be >= 0")

    @classmethod
    def constant(cls, coefficient: float) -> Friction:
        """Constant coefficient of friction."""
        return cls(static=coefficient)

    def coefficient(self, slip_velocity: float) -> float:
        """``mu`` at the slip velocity ``w`` (m/s)."""
        w = abs(slip_velocity)
        return self.static * (
            (1.0 - self.kinetic_ratio) * math.exp(-self.decay * w) + self.kinetic_ratio
        )


def as_friction(friction: Friction | float | None, default: Friction | None) -> Friction:
    """A :class:`Friction` from a float, a Friction, or the model's default."""
    if friction is None:
        if default is None:
            raise ContactError("friction = None: this model needs a coefficient of friction")
        return default
    if isinstance(friction, Friction):
        return friction
    return Friction.constant(check_friction(friction, "friction"))


def check_friction(value: float, name: str = "friction") -> float:
    """Return ``value`` as float if it is a coefficient of friction > 0, else raise."""
    try:
        mu = float(value)
    except (TypeError, ValueError):
        raise ContactError(f"{name} = {value!r}: must be a number") from None
    if not (math.isfinite(mu) and mu > 0.0):
        raise ContactError(f"{name} = {value!r}: coefficient of friction must be > 0")
    return mu


def check_inputs(
    creepage: Creepage, normal_force: float, ellipse: ContactEllipse, material: Material
) -> float:
    """Validate the common inputs and return the normal force as float.

    ``Creepage`` and ``ContactEllipse`` check themselves on construction
    (NaN creepage, a or b <= 0 raise :class:`ContactError`); this checks the
    normal force (>= 0, finite) and the types.
    """
    if not isinstance(creepage, Creepage):
        raise ContactError(f"creepage = {creepage!r}: must be a Creepage")
    if not isinstance(ellipse, ContactEllipse):
        raise ContactError(f"ellipse = {ellipse!r}: must be a ContactEllipse")
    if not isinstance(material, Material):
        raise ContactError(f"material = {material!r}: must be a Material")
    try:
        force = float(normal_force)
    except (TypeError, ValueError):
        raise ContactError(f"normal_force = {normal_force!r}: must be a number") from None
    if not math.isfinite(force) or force < 0.0:
        raise ContactError(f"normal_force = {normal_force!r} N: must be finite and >= 0")
    return force


ZERO_FORCES = CreepForces(0.0, 0.0, 0.0)
"""Forces of a lifted wheel (zero normal force)."""
