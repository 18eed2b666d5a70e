"""The ranges the running conditions are checked against: one set for every entry point.

A scenario file (:mod:`raildyn.scenarios.config`, through pydantic), the command
line and the Python classes (:mod:`raildyn.scenarios.definitions`,
:class:`raildyn.railway.vehicles.parameters.WheelsetInBogieParameters`) all take
their bounds from here, so that a value refused in one is refused in all, with
the name of the key and the value.

The bounds are those of a plausible run of a railway vehicle, not of the
equations: a forward speed up to 150 m/s (540 km/h, near the rail speed
record of 574.8 km/h), a lateral alignment defect within +-50 mm, a coefficient
of friction below 1 (dry, clean steel on steel reaches about 0.6), an axle
torque within +-1 MN m.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import numpy as np

from raildyn.errors import ParameterError


@dataclass(frozen=True)
class Range:
    """An interval of real numbers with its unit; ``None`` bounds are open.

    ``gt``/``ge`` and ``lt``/``le`` are exclusive and inclusive bounds (the
    names of pydantic's ``Field`` constraints, :meth:`field`); ``nonzero`` also
    refuses 0.
    """

    unit: str
    gt: float | None = None
    ge: float | None = None
    lt: float | None = None
    le: float | None = None
    nonzero: bool = False

    def field(self) -> dict:
        """The bounds as keywords of :func:`pydantic.Field`."""
        names = ("gt", "ge", "lt", "le")
        return {k: getattr(self, k) for k in names if getattr(self, k) is not None}

    def describe(self) -> str:
        """The range in words, e.g. ``"in (0, 150] m/s"``."""
        low = "(-inf" if self.gt is None and self.ge is None else (
            f"({self.gt:g}" if self.gt is not None else f"[{self.ge:g}"
        )  # fmt: skip
        high = "inf)" if self.lt is None and self.le is None else (
            f"{self.lt:g})" if self.lt is not None else f"{self.le:g}]"
        )  # fmt: skip
        unit = "" if self.unit == "-" else f" {self.unit}"
        return f"in {low}, {high}{unit}" + (", not 0" if self.nonzero else "")

    def check(self, name: str, value) -> float:
        """``value`` as a float, or a :class:`ParameterError` naming ``name`` and the value.

        Only real numbers are accepted (not strings such as ``"15"``, not booleans),
        as in a TOML file.
        """
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            kind = type(value).__name__
            raise ParameterError(name, value, f"must be a number {self.describe()}, not a {kind}")
        number = float(value)
        inside = np.isfinite(number)
        inside = inside and (self.gt is None or number > self.gt)
        inside = inside and (self.ge is None or number >= self.ge)
        inside = inside and (self.lt is None or number < self.lt)
        inside = inside and (self.le is None or number <= self.le)
        inside = inside and not (self.nonzero and number == 0.0)
        if not inside:
            raise ParameterError(name, value, f"must be {self.describe()}")
        return number


SPEED = Range("m/s", gt=0.0, le=150.0)
"""Forward speed of a run (prescribed or initial)."""

AMPLITUDE = Range("m", ge=-0.05, le=0.05, nonzero=True)
"""Amplitude of a lateral track disturbance (kink or bump), positive to the left."""

DISTURBANCE_LENGTH = Range("m", gt=0.0, le=1000.0)
"""Length over which a disturbance acts."""

DISTURBANCE_POSITION = Range("m", ge=0.0)
"""Track ``x`` where a disturbance starts (the run starts at ``x = 0``)."""

FRICTION = Range("-", gt=0.0, lt=1.0)
"""Coefficient of friction at the wheel/rail contacts."""

TORQUE = Range("N m", ge=-1e6, le=1e6)
"""Axle torque of a torque sequence (positive: traction)."""
