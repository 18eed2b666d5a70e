"""Figures of a profile and its derivatives (like Figs. 4.3-4.6 of the reference thesis)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from raildyn.errors import ProfileError
from raildyn.profiles.profile import Profile

_DERIVATIVE_LABELS = (
    "f (mm)",
    "f' (-)",
    "f'' (1/m)",
    "f''' (1/m²)",
)


def plot_profile(profile: Profile, out_dir: str | Path, samples: int = 4001) -> list[Path]:
    """Write ``<name>_profile.png`` (points and spline) and ``<name>_derivatives.png``.

    The spline is evaluated on ``samples`` points of its domain; lateral axis
    in mm. Uses matplotlib with the Agg backend.

    Returns
    -------
    list of Path
        The two files written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ProfileError(
            f"cannot create the output directory: {exc.strerror}", str(out)
        ) from None
    lo, hi = profile.domain
    u = np.linspace(lo, hi, samples)
    values = profile.derivatives(u)
    label = f"{profile.name} ({profile.kind.value})"

    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(profile.lateral * 1e3, profile.height * 1e3, ".", ms=2, color="0.6", label="points")
    ax.plot(u * 1e3, values[0] * 1e3, "-", lw=1.2, label="quintic spline")
    ax.set_xlabel("u (mm), positive towards the field side")
    ax.set_ylabel("radius increase (mm)" if profile.kind == "wheel" else "height (mm)")
    ax.set_title(label)
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, lw=0.3)
    ax.legend(loc="best", fontsize=8)
    profile_png = out / f"{profile.name}_profile.png"
    fig.savefig(profile_png, dpi=120, bbox_inches="tight")
    plt.close(fig)

    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for order, ax in zip((1, 2, 3), axes, strict=True):
        ax.plot(u * 1e3, values[order], lw=1.0)
        ax.set_ylabel(_DERIVATIVE_LABELS[order])
        ax.grid(True, lw=0.3)
    axes[0].set_title(f"{label}: derivatives of the spline")
    axes[-1].set_xlabel("u (mm)")
    derivatives_png = out / f"{profile.name}_derivatives.png"
    fig.savefig(derivatives_png, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return [profile_png, derivatives_png]
