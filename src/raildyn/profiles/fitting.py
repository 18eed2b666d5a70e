"""Fitting an order-5 smoothing spline to profile points.

The inertial-frame contact constraints need profile derivatives up to the
third to be continuous, so raildyn fits a quintic (k = 5) smoothing spline
(SciPy's :func:`scipy.interpolate.make_splrep`, Dierckx's FITPACK criterion
``sum((w (g(u_i) - f_i))**2) <= s``).
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import make_splrep

from raildyn.profiles.profile import Profile, ProfileKind, check_points

SPLINE_ORDER = 5
"""Degree of the profile splines (quintic: derivatives continuous to the third)."""


def estimate_noise(lateral: np.ndarray, height: np.ndarray) -> float:
    """Robust estimate of the measurement noise (m) of profile points.

    Uses the median absolute second difference, which a smooth curve keeps
    small: for white noise of standard deviation sigma the second difference
    has standard deviation sqrt(6) sigma (MAD / 0.6745 -> sigma).
    """
    if lateral.size < 5:
        return 0.0
    second = np.diff(height, 2)
    return float(np.median(np.abs(second - np.median(second))) / 0.6745 / np.sqrt(6.0))


def fit_profile(
    lateral: np.ndarray,
    height: np.ndarray,
    kind: ProfileKind | str,
    name: str = "profile",
    provenance: str = "",
    metadata: dict | None = None,
    smoothing: float | None = None,
    source: str | None = None,
) -> Profile:
    """Fit a quintic smoothing spline and return a :class:`Profile`.

    Parameters
    ----------
    lateral, height
        Points (m) in the internal convention, lateral strictly increasing.
    kind
        ``"wheel"`` or ``"rail"``.
    smoothing
        FITPACK smoothing ``s`` (m^2). ``None`` chooses ``m * sigma^2`` from the
        estimated noise sigma of the points (:func:`estimate_noise`), the
        expected residual sum for noise of that size; ``0`` interpolates.
    source
        Name used in error messages (file path), defaults to ``name``.
    """
    lateral = np.asarray(lateral, dtype=float)
    height = np.asarray(height, dtype=float)
    check_points(lateral, height, source or name)
    if smoothing is None:
        sigma = estimate_noise(lateral, height)
        smoothing = lateral.size * sigma**2
    spline = make_splrep(lateral, height, k=SPLINE_ORDER, s=float(smoothing))
    meta = dict(metadata or {})
    meta.setdefault("smoothing", float(smoothing))
    return Profile(
        name=name,
        kind=ProfileKind(kind),
        lateral=lateral,
        height=height,
        spline=spline,
        provenance=provenance,
        metadata=meta,
    )
