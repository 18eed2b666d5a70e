"""The prescribed speed ``V(t)`` of the track-following frame.

In a TFR model the speed is an input (reference thesis, ch. 4.5): a constant, a
function of time, or samples ``(t, V)`` such as the speed the inertial-frame
model outputs under traction or braking. The distance travelled is integrated
with the motion (it is a state of the TFR model), so only ``V(t)`` is needed.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.interpolate import make_interp_spline

from raildyn.errors import ParameterError, require_positive


class SpeedProfile:
    """``V(t)`` (m/s) from a constant, a callable or samples.

    Parameters
    ----------
    speed
        A number (m/s), a callable ``t -> V`` (s -> m/s), or a pair of arrays
        ``(time, speed)`` (s, m/s) interpolated by a cubic spline and held
        constant outside the samples.
    minimum
        Smallest admissible speed (m/s): the creepages divide by ``V``.
    """

    def __init__(
        self,
        speed: float | Callable[[float], float] | tuple[np.ndarray, np.ndarray],
        minimum: float = 0.5,
    ):
        self.minimum = require_positive("speed.minimum", minimum)
        self.description: str
        if callable(speed):
            self._function = speed
            self.description = "callable"
        elif isinstance(speed, tuple | list) and len(speed) == 2:
            t = np.asarray(speed[0], dtype=float)
            v = np.asarray(speed[1], dtype=float)
            if t.ndim != 1 or t.shape != v.shape or t.size < 2:
                raise ParameterError(
                    "speed", (t.shape, v.shape), "samples must be two 1-D arrays of one length >= 2"
                )
            if np.any(np.diff(t) <= 0.0):
                raise ParameterError("speed.time", t, "sample times must increase strictly")
            if not np.all(np.isfinite(v)) or v.min() < self.minimum:
                raise ParameterError(
                    "speed", float(np.nanmin(v)), f"samples must be finite and >= {self.minimum}"
                )
            spline = make_interp_spline(t, v, k=min(3, t.size - 1))
            t0, t1 = float(t[0]), float(t[-1])

            def sampled(time: float) -> float:
                return float(spline(min(max(time, t0), t1)))

            self._function = sampled
            self.description = f"samples ({t.size} from {t0:g} s to {t1:g} s)"
        else:
            value = require_positive("speed", speed)
            if value < self.minimum:
                raise ParameterError("speed", speed, f"must be >= {self.minimum} m/s")
            self._function = lambda _t: value
            self.description = f"constant {value:g} m/s"
            self.constant = value

    def __call__(self, time: float) -> float:
        v = float(self._function(time))
        if not (v >= self.minimum):  # also catches NaN
            raise ParameterError(
                "speed", v, f"V(t = {time:.6g} s) must be >= {self.minimum} m/s in a TFR model"
            )
        return v

    @property
    def is_constant(self) -> bool:
        """Whether the speed is a constant."""
        return hasattr(self, "constant")


def as_speed_profile(speed) -> SpeedProfile:
    """``speed`` as a :class:`SpeedProfile` (passed through if it already is one)."""
    return speed if isinstance(speed, SpeedProfile) else SpeedProfile(speed)
