"""Creep-force models behind one interface (see :mod:`raildyn.contact.creep.base`).

>>> from raildyn.contact.creep import creep_model
>>> model = creep_model("polach", friction=0.3)          # the reference case
>>> dry = creep_model("polach", condition="dry")         # Polach 2005, dry rail
>>> fastsim = creep_model("fastsim", friction=0.3, traction_bound="parabolic", nx=40, ny=40)
"""

from __future__ import annotations

from raildyn.contact.creep.base import CreepForces, Friction, as_friction
from raildyn.contact.creep.fastsim import Fastsim, fastsim_kalker1982, fastsim_kernel
from raildyn.contact.creep.kalker_linear import KalkerLinear
from raildyn.contact.creep.polach import (
    POLACH_CONDITIONS,
    Polach,
    polach_contact_kernel,
    polach_kernel,
)
from raildyn.errors import ContactError

MODELS = ("kalker_linear", "polach", "fastsim")
"""Names accepted by :func:`creep_model`."""


def creep_model(
    name: str,
    condition: str | None = None,
    friction: Friction | float | None = None,
    **options,
) -> KalkerLinear | Polach | Fastsim:
    """A creep model by name.

    Parameters
    ----------
    name
        ``"kalker_linear"``, ``"polach"`` or ``"fastsim"``.
    condition
        ``"dry"`` or ``"wet"``: Polach's 2005 parameter sets (kA, kS and the
        slip-velocity friction law; FASTSIM and Kalker linear take only the
        friction law). If ``friction`` is given too it replaces the set's law.
    friction
        A constant coefficient (float) or a :class:`Friction`.
    **options
        Further fields of the model class (e.g. ``traction_bound``, ``nx`` for
        FASTSIM; ``k_adhesion``, ``k_slip`` for Polach; ``limit_to_friction``
        for Kalker linear).
    """
    if name not in MODELS:
        raise ContactError(f"creep model = {name!r}: must be one of {MODELS}")
    law = None if friction is None else as_friction(friction, None)
    if condition is not None:
        base = Polach.for_condition(condition)
        if law is None:
            law = base.friction
        if name == "polach":
            options.setdefault("k_adhesion", base.k_adhesion)
            options.setdefault("k_slip", base.k_slip)
    classes = {"kalker_linear": KalkerLinear, "polach": Polach, "fastsim": Fastsim}
    try:
        return classes[name](friction=law, **options)
    except TypeError as exc:
        raise ContactError(
            f"creep model {name!r}: bad option in {sorted(options)}: {exc}"
        ) from None


__all__ = [
    "MODELS",
    "POLACH_CONDITIONS",
    "CreepForces",
    "Fastsim",
    "Friction",
    "KalkerLinear",
    "Polach",
    "creep_model",
    "fastsim_kalker1982",
    "fastsim_kernel",
    "polach_contact_kernel",
    "polach_kernel",
]
