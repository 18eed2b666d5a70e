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
    """Adapter to any model of :mod:`raildyn.contact.creep` (its ``forces`` method).

    The model is called once per contact with :class:`raildyn.contact.creepage.Creepage`,
    :class:`raildyn.contact.normal.ContactEllipse` and
    :class:`raildyn.contact.normal.Material`; friction is the model's own default
    if it has one, else the constant coefficient of the TFR parameters.

    Parameters
    ----------
    model
        A creep model object (e.g. ``raildyn.contact.creep.polach.Polach()``).
    """

    def __init__(self, model):
        if not hasattr(model, "forces"):
            raise ParameterError("creep", model, "must be a creep model with a forces() method")
        self.model = model
        self.name = getattr(model, "name", type(model).__name__)

    def __call__(self, contact: ContactState) -> tuple[np.ndarray, np.ndarray]:
        from raildyn.contact.creepage import Creepage
        from raildyn.contact.normal import ContactEllipse, Material

        material = Material.from_shear_modulus(contact.shear_modulus, contact.poisson_ratio)
        friction = None if getattr(self.model, "friction", None) else contact.friction
        fx = np.empty(2)
        fy = np.empty(2)
        for i in range(2):
            forces = self.model.forces(
                Creepage(
                    float(contact.longitudinal[i]),
                    float(contact.lateral[i]),
                    float(contact.spin[i]),
                ),
                float(contact.normal_force[i]),
                ContactEllipse(float(contact.semi_axis_a[i]), float(contact.semi_axis_b[i])),
                material,
                friction=friction,
                speed=contact.speed,
            )
            fx[i], fy[i] = forces.longitudinal, forces.lateral
        return fx, fy


class PolachFast:
    """Polach's method through the creep package's compiled kernel (constant friction).

    Same numbers as ``LibraryCreepLaw(Polach(k_adhesion, k_slip))`` without the
    per-call object construction: the hot path of the TFR model.

    Parameters
    ----------
    k_adhesion, k_slip
        Polach 2005 reduction factors (1, 1: the 1999 method of the reference case).
    """

    name = "polach"

    def __init__(self, k_adhesion: float = 1.0, k_slip: float = 1.0):
        from raildyn.contact.creep.polach import Polach, polach_contact_kernel

        Polach(k_adhesion, k_slip)  # validates the factors
        self._kernel = polach_contact_kernel
        self.k_adhesion = float(k_adhesion)
        self.k_slip = float(k_slip)

    def __call__(self, contact: ContactState) -> tuple[np.ndarray, np.ndarray]:
        fx = np.empty(2)
        fy = np.empty(2)
        for i in range(2):
            fx[i], fy[i], _ = self._kernel(
                float(contact.normal_force[i]),
                float(contact.semi_axis_a[i]),
                float(contact.semi_axis_b[i]),
                contact.shear_modulus,
                contact.poisson_ratio,
                float(contact.longitudinal[i]),
                float(contact.lateral[i]),
                float(contact.spin[i]),
                contact.friction,
                1.0,
                0.0,
                contact.speed,
                self.k_adhesion,
                self.k_slip,
            )
        return fx, fy


def creep_law(name: str = "polach", **options):
    """The creep law called ``name``: ``"kalker_linear"`` or ``"polach"`` (options: the
    Polach factors ``k_adhesion``, ``k_slip``)."""
    if name == "kalker_linear":
        return KalkerLinear()
    if name == "polach":
        return PolachFast(**options)
    raise ParameterError("creep", name, "must be 'kalker_linear' or 'polach'")
