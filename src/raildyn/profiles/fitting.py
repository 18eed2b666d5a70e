"""Fitting an order-5 smoothing spline to profile points.

The inertial-frame contact constraints need profile derivatives up to the
third to be continuous, so raildyn fits a quintic (k = 5) smoothing spline
(SciPy's :func:`scipy.interpolate.make_splrep`, Dierckx's FITPACK criterion
``sum((w (g(u_i) - f_i))**2) <= s``).

Measured points are checked for kinks and gaps first
(:mod:`raildyn.profiles.diagnostics`), which are reported as
:class:`~raildyn.profiles.diagnostics.ProfileWarning` naming the place.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import make_splrep

from raildyn.profiles.diagnostics import warn_irregularities
from raildyn.profiles.profile import Profile, ProfileKind, check_points

SPLINE_ORDER = 5
"""Degree of the profile splines (quintic: derivatives continuous to the third)."""

NOISE_FLOOR = 1e-10
"""Estimated noise (m) below which points are taken as exact and interpolated (s = 0)."""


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
    check: bool = True,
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
        expected residual sum for noise of that size (0 when sigma is below
        :data:`NOISE_FLOOR`); ``0`` interpolates.
    source
        Name used in error messages (file path), defaults to ``name``.
    check
        Warn about kinks and gaps in the points (:func:`warn_irregularities`);
        the messages are kept in ``metadata["irregularities"]``.

    Raises
    ------
    ProfileError
        Fewer than 10 points, non-finite values, or lateral coordinates that
        do not increase strictly (names ``source`` and the point).
    """
    lateral = np.asarray(lateral, dtype=float)
    height = np.asarray(height, dtype=float)
    check_points(lateral, height, source or name)
    sigma = estimate_noise(lateral, height)
    if smoothing is None:
        # Below 0.1 nm the "noise" is rounding of exact data: interpolate.
        smoothing = lateral.size * sigma**2 if sigma > NOISE_FLOOR else 0.0
    meta = dict(metadata or {})
    if check:
        found = warn_irregularities(lateral, height, source or name, noise=sigma)
        if found:
            meta["irregularities"] = found
    spline = make_splrep(lateral, height, k=SPLINE_ORDER, s=float(smoothing))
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


def refit(profile: Profile, lateral: np.ndarray, height: np.ndarray, **changes) -> Profile:
    """A new profile fitted to other points, keeping ``profile``'s name, kind and provenance.

    ``changes`` override those or pass :func:`fit_profile` options (``smoothing``, ...);
    the metadata is kept except the cached entries (keys starting with ``_``).
    """
    return fit_profile(
        lateral,
        height,
        kind=changes.pop("kind", profile.kind),
        name=changes.pop("name", profile.name),
        provenance=changes.pop("provenance", profile.provenance),
        metadata={k: v for k, v in profile.metadata.items() if not k.startswith("_")},
        **changes,
    )
