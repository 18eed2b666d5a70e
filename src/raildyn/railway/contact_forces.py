"""Tangential (creep) forces of the wheel/rail contacts in the inertial-frame model.

At every evaluation of the equations of motion, for each contact:

1. kinematics of the contact (:meth:`raildyn.railway.wheel_rail.WheelRailConstraint.kinematics`):
   point, frame ``(t1, t2, n)``, material-point velocities, curvatures;
2. the normal force ``N`` from the contact constraint's Lagrange multipliers
   (:func:`raildyn.railway.wheel_rail.normal_force_from_multipliers`);
3. the Hertz ellipse from ``N`` and the curvatures (:mod:`raildyn.contact.normal`);
4. creepages from the velocities (:mod:`raildyn.contact.creepage`);
5. creep forces on the wheel from the chosen model (:mod:`raildyn.contact.creep`),
   applied at the wheel's material point, and the opposite forces on the rail.

The normal force is a multiplier, so these forces depend on the solution of the
augmented system; :class:`raildyn.multibody.system.MultibodySystem` resolves the
loop (fixed point by default). The kinematics do not depend on the multipliers,
so they are computed once per state and reused across the fixed-point iterations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from raildyn.contact.creepage import MINIMUM_REFERENCE_SPEED, Creepage, creepage_kernel
from raildyn.contact.normal import ContactEllipse, Material, hertz_kernel
from raildyn.errors import ContactError
from raildyn.railway.wheel_rail import (
    ContactKinematics,
    WheelRailConstraint,
    normal_force_from_multipliers,
)


@dataclass(frozen=True)
class ContactState:
    """Everything known about one contact at one instant (SI units, track frame).

    ``creep_force`` is ``(Fx, Fy, Mz)`` on the wheel in the contact frame;
    ``force`` and ``moment`` the same in inertial components.
    """

    kinematics: ContactKinematics
    normal_force: float
    semi_axes: tuple[float, float]
    creepage: tuple[float, float, float]
    reference_speed: float
    creep_force: tuple[float, float, float]
    force: np.ndarray
    moment: np.ndarray


class WheelRailCreepForces:
    """State force of both contacts' creep forces for a :class:`MultibodySystem`.

    Parameters
    ----------
    system
        The multibody system holding the contact constraints.
    contacts
        The :class:`WheelRailConstraint` objects (right, left).
    creep_model
        Any model of :mod:`raildyn.contact.creep` (``forces(...)`` interface).
    friction
        Coefficient or :class:`raildyn.contact.creep.Friction` passed to the model.
    material
        Elastic constants of wheel and rail (Hertz, Kalker).
    minimum_speed
        Regularisation speed of the creepages (m/s), see :mod:`raildyn.contact.creepage`.
    """

    def __init__(
        self,
        system,
        contacts: tuple[WheelRailConstraint, ...],
        creep_model,
        friction,
        material: Material | None = None,
        minimum_speed: float = MINIMUM_REFERENCE_SPEED,
    ):
        self.system = system
        self.contacts = tuple(contacts)
        self.creep_model = creep_model
        self.friction = friction
        self.material = material or Material()
        self.minimum_speed = float(minimum_speed)
        self._cache_key: bytes | None = None
        self._cache_kinematics: list[ContactKinematics] = []

    # -- bookkeeping ------------------------------------------------------------------
    def _columns(self, contact: WheelRailConstraint) -> np.ndarray:
        return np.concatenate(
            [np.arange(7 * k, 7 * k + 7) for k in map(self.system.body_index, contact.bodies)]
        )

    def kinematics(self, t, q, s, qd, sd) -> list[ContactKinematics]:
        """Kinematics of every contact (cached for one state)."""
        key = np.concatenate(([t], q, s, qd, sd)).tobytes()
        if key != self._cache_key:
            out = []
            for contact in self.contacts:
                cols = self._columns(contact)
                ss = self.system.surface_slice(contact)
                out.append(contact.kinematics(q[cols], s[ss], qd[cols]))
            self._cache_kinematics = out
            self._cache_key = key
        return self._cache_kinematics

    # -- physics ----------------------------------------------------------------------
    def contact_state(
        self, contact, kin: ContactKinematics, multipliers, sd_contact
    ) -> ContactState:
        """Normal force, ellipse, creepages and creep forces of one contact."""
        normal = normal_force_from_multipliers(multipliers, kin.normal)
        zero = np.zeros(3)
        # Velocity of the contact point itself: it slides along the rail at x_dot
        # (the rail surface parameter's rate); only its t1 component enters V_ref.
        contact_velocity = sd_contact[2] * kin.longitudinal
        xi_x, xi_y, spin, v_ref = creepage_kernel(
            kin.longitudinal,
            kin.lateral,
            kin.normal,
            kin.wheel_velocity,
            kin.wheel_angular_velocity,
            kin.rail_velocity,
            kin.rail_angular_velocity,
            contact_velocity,
            self.minimum_speed,
        )
        if normal <= 0.0:
            # The wheel lifts (a unilateral contact would open here): no creep force.
            return ContactState(
                kin, normal, (0.0, 0.0), (xi_x, xi_y, spin), v_ref, (0.0, 0.0, 0.0), zero, zero
            )
        curvature_a, curvature_b = kin.curvature_sums
        if not (curvature_a > 0.0 and curvature_b > 0.0):
            raise ContactError(
                f"{contact.name}: non-convex contact (curvature sums A = {curvature_a:.4g}, "
                f"B = {curvature_b:.4g} 1/m): Hertz needs both positive"
            )
        a, b, *_ = hertz_kernel(normal, curvature_a, curvature_b, self.material.contact_modulus)
        forces = self.creep_model.forces(
            Creepage(xi_x, xi_y, spin),
            normal,
            ContactEllipse(a, b),
            self.material,
            self.friction,
            speed=v_ref,
        )
        fx, fy, mz = forces.longitudinal, forces.lateral, forces.spin_moment
        force = fx * kin.longitudinal + fy * kin.lateral
        moment = mz * kin.normal
        return ContactState(
            kin, normal, (a, b), (xi_x, xi_y, spin), v_ref, (fx, fy, mz), force, moment
        )

    def states(self, t, q, s, qd, sd, multipliers) -> list[ContactState]:
        """:class:`ContactState` of every contact at a state and multipliers."""
        out = []
        for contact, kin in zip(self.contacts, self.kinematics(t, q, s, qd, sd), strict=True):
            rows = self.system.constraint_rows(contact)
            ss = self.system.surface_slice(contact)
            out.append(self.contact_state(contact, kin, multipliers[rows], sd[ss]))
        return out

    def __call__(self, t, q, s, qd, sd, multipliers):
        """Generalized forces ``(Q_q, None)`` of the creep forces (state-force protocol)."""
        generalized = np.zeros(q.size)
        for contact, state in zip(
            self.contacts, self.states(t, q, s, qd, sd, multipliers), strict=True
        ):
            if state.normal_force <= 0.0:
                continue
            cols = self._columns(contact)
            ss = self.system.surface_slice(contact)
            generalized[cols] += contact.generalized_forces(
                q[cols], s[ss], state.force, state.moment
            )
        return generalized, None
