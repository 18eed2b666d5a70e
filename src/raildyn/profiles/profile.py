"""The profile object: a 2-D wheel or rail section as a quintic spline.

A :class:`Profile` holds the points it was made from (SI, internal convention of
:mod:`raildyn.conventions`) and an order-5 B-spline ``f(u)`` through or near them,
so that ``f``, ``f'``, ``f''`` and ``f'''`` are continuous: the contact
constraints of the inertial-frame formulation differentiate the surfaces up to
the third order (reference thesis, ch. 4, "profile splines").
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

import numpy as np
from scipy.interpolate import BSpline, PPoly

from raildyn.errors import ProfileError


class ProfileKind(StrEnum):
    """What a profile describes."""

    WHEEL = "wheel"
    RAIL = "rail"


@dataclass(frozen=True, eq=False)
class Profile:
    """A wheel or rail profile in the internal convention.

    Parameters
    ----------
    name
        Short name (built-in name or file stem).
    kind
        :class:`ProfileKind` wheel or rail.
    lateral
        Local lateral coordinate u of the points (m), strictly increasing,
        positive towards the field side.
    height
        Profile function at the points (m): for a wheel the increase of the
        rolling radius over the nominal one, for a rail the height above the
        top of the head (positive up).
    spline
        Order-5 :class:`scipy.interpolate.BSpline` of ``height(lateral)``.
    provenance
        Where the data come from (source, licence, what was assumed).
    metadata
        Anything else the reader found (file header fields, units, ...).
    """

    name: str
    kind: ProfileKind
    lateral: np.ndarray
    height: np.ndarray
    spline: BSpline
    provenance: str = ""
    metadata: dict[str, Any] = field(default_factory=dict)

    @property
    def domain(self) -> tuple[float, float]:
        """Lateral range (m) on which the spline is defined."""
        t = self.spline.t
        k = self.spline.k
        return float(t[k]), float(t[-k - 1])

    def __call__(self, u: float | np.ndarray, derivative: int = 0) -> np.ndarray:
        """Evaluate ``f`` (m) or its ``derivative``-th derivative at ``u`` (m)."""
        return self.spline(u, nu=derivative, extrapolate=False)

    def derivatives(self, u: float | np.ndarray) -> np.ndarray:
        """Return ``[f, f', f'', f''']`` at ``u``, shape ``(4,) + shape(u)``."""
        return np.stack([self.spline(u, nu=d, extrapolate=False) for d in range(4)])

    def piecewise(self) -> tuple[np.ndarray, np.ndarray]:
        """Breakpoints (m) and local polynomial coefficients for compiled kernels.

        Returns ``(breaks, coefficients)`` with ``coefficients`` of shape
        ``(6, len(breaks) - 1)``, highest power first, in the form of
        :class:`scipy.interpolate.PPoly` (``f(u) = sum_m c[m, i] (u - breaks[i])**(5 - m)``).
        Evaluate with :func:`raildyn.profiles.kernels.evaluate`.
        """
        cached = self.metadata.get("_piecewise")
        if cached is None:
            pp = PPoly.from_spline(self.spline, extrapolate=False)
            # Drop the zero-length intervals of the repeated end knots.
            lo, hi = self.domain
            keep = (pp.x[:-1] >= lo) & (pp.x[1:] <= hi) & (np.diff(pp.x) > 0)
            idx = np.nonzero(keep)[0]
            breaks = np.append(pp.x[idx], pp.x[idx[-1] + 1])
            cached = (np.ascontiguousarray(breaks), np.ascontiguousarray(pp.c[:, idx]))
            self.metadata["_piecewise"] = cached
        return cached


def check_points(lateral: np.ndarray, height: np.ndarray, source: str) -> None:
    """Raise :class:`ProfileError` unless the points can make a profile."""
    if lateral.shape != height.shape or lateral.ndim != 1:
        raise ProfileError(
            f"lateral and height must be 1-D of one length, got {lateral.shape} and {height.shape}",
            source,
        )
    if lateral.size < 10:
        raise ProfileError(f"a profile needs at least 10 points, got {lateral.size}", source)
    bad = ~(np.isfinite(lateral) & np.isfinite(height))
    if bad.any():
        i = int(np.argmax(bad))
        raise ProfileError(f"point {i} is not finite: ({lateral[i]}, {height[i]})", source)
    steps = np.diff(lateral)
    if (steps <= 0).any():
        i = int(np.argmax(steps <= 0)) + 1
        raise ProfileError(
            f"lateral coordinates must increase strictly; point {i} at {lateral[i]!r} m "
            f"follows {lateral[i - 1]!r} m",
            source,
        )
