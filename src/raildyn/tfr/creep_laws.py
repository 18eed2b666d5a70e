"""Creep laws as the TFR model calls them: both contacts at once, forces on the wheels.

Sign convention (the one of raildyn, ``docs/creep.md``): a creepage is the rail's
material velocity minus the wheel's, divided by the speed ``V``; the creep
force on the wheel points along the creepage. Spin creepage (1/m) is the rail's
angular velocity minus the wheel's about the contact normal (pointing from the
rail into the wheel), divided by ``V``.

A creep law here is any callable ``law(contact) -> (longitudinal, lateral)``
taking a :class:`ContactState` (arrays of length 2: right, left) and returning
the creep forces (N) in the contact plane. :class:`KalkerLinear` is the
linearisation the linear analysis uses; :func:`creep_law` wraps the models of
:mod:`raildyn.contact.creep` (Polach, FASTSIM, ...) so that the TFR model and the
inertial-frame model use the same code.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass

import numpy as np

from raildyn.errors import ParameterError


@dataclass
class ContactState:
    """What a creep law needs at the two contacts (index 0 right, 1 left).

    Attributes
    ----------
    normal_force
        Normal contact force (N).
    semi_axis_a, semi_axis_b
        Hertz semi-axes (m), ``a`` along the rolling direction.
    c11, c22, c23
        Kalker coefficients (-).
    longitudinal, lateral
        Longitudinal and lateral creepages (-).
    spin
        Spin creepage (1/m).
    speed
        Forward speed (m/s).
    shear_modulus, poisson_ratio, friction
        Combined shear modulus (Pa), Poisson's ratio (-), friction coefficient (-).
    """

    normal_force: np.ndarray
    semi_axis_a: np.ndarray
    semi_axis_b: np.ndarray
    c11: np.ndarray
    c22: np.ndarray
    c23: np.ndarray
    longitudinal: np.ndarray
    lateral: np.ndarray
    spin: np.ndarray
    speed: float
    shear_modulus: float
    poisson_ratio: float
    friction: float


class KalkerLinear:
    """Kalker's linear theory (Kalker 1990; formulas.md §2.1), without the spin moment.

    ``Fx = G c^2 C11 xi``, ``Fy = G c^2 C22 eta + G c^3 C23 phi``, ``c = sqrt(a b)``,
    forces on the wheel along the creepages (raildyn convention).
    """

    name = "kalker_linear"

    def __call__(self, contact: ContactState) -> tuple[np.ndarray, np.ndarray]:
        c2 = contact.semi_axis_a * contact.semi_axis_b
        g = contact.shear_modulus
        fx = g * c2 * contact.c11 * contact.longitudinal
        fy = g * c2 * contact.c22 * contact.lateral + g * c2 * np.sqrt(c2) * contact.c23 * (
            contact.spin
        )
        return fx, fy


class LibraryCreepLaw:
    """Adapter to a creep model of :mod:`raildyn.contact.creep` (called once per contact).

    Parameters
    ----------
    name
        Model name as the creep package registers it (``"polach"``, ``"fastsim"``, ...).
    options
        Keyword arguments passed to the model (e.g. Polach's ``k_a``, ``k_s``).
    """

    def __init__(self, name: str, **options):
        self.name = name
        self.options = options
        try:
            creep = importlib.import_module("raildyn.contact.creep")
        except ModuleNotFoundError as exc:  # pragma: no cover - only while building
            raise ParameterError("creep", name, "raildyn.contact.creep is not available") from exc
        get = getattr(creep, "get", None) or getattr(creep, "creep_model", None)
        if get is None:
            raise ParameterError(
                "creep", name, "raildyn.contact.creep has no model registry (get/creep_model)"
            )
        self._model = get(name, **options) if options else get(name)

    def __call__(self, contact: ContactState) -> tuple[np.ndarray, np.ndarray]:
        fx = np.empty(2)
        fy = np.empty(2)
        for i in range(2):
            fx[i], fy[i] = _call_library_model(self._model, contact, i)
        return fx, fy


def _call_library_model(model, contact: ContactState, i: int) -> tuple[float, float]:
    """Call one contact of a creep-package model; its interface is adapted here only."""
    result = model(
        normal_force=float(contact.normal_force[i]),
        semi_axis_a=float(contact.semi_axis_a[i]),
        semi_axis_b=float(contact.semi_axis_b[i]),
        longitudinal=float(contact.longitudinal[i]),
        lateral=float(contact.lateral[i]),
        spin=float(contact.spin[i]),
        friction=contact.friction,
        shear_modulus=contact.shear_modulus,
        poisson_ratio=contact.poisson_ratio,
        speed=contact.speed,
    )
    fx = getattr(result, "longitudinal", None)
    if fx is None:
        fx, fy = result[0], result[1]
    else:
        fy = result.lateral
    return float(fx), float(fy)


def creep_law(name: str = "kalker_linear", **options):
    """The creep law called ``name``: ``"kalker_linear"`` here, others from the creep package."""
    if name == "kalker_linear":
        return KalkerLinear()
    return LibraryCreepLaw(name, **options)
