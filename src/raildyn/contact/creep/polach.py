"""Polach's creep-force method (Polach 1999, 2000) with the 2005 extension.

References: O. Polach, *A fast wheel-rail forces calculation computer code*,
Vehicle System Dynamics 33 suppl. (1999) 728-739; O. Polach, *Creep forces in
simulations of traction vehicles running on adhesion limit*, Wear 258 (2005)
992-1000. Steps as in formulas.md sec. 3.1 (numbers there refer to them):

1. spin-corrected lateral creepage ``s_yC = s_y + phi a`` if
   ``|s_y + phi a| > |s_y|``, else ``s_yC = s_y``;
2. ``s_C = sqrt(s_x^2 + s_yC^2)``, ``s = sqrt(s_x^2 + s_y^2)``,
   ``c_jj = sqrt((C11 s_x/s)^2 + (C22 s_y/s)^2)`` (``C22`` when ``s = 0``);
3. friction at the slip velocity ``w = V s_C``: ``mu = mu0 [(1 - A) e^(-B w) + A]``;
4. gradient of tangential stress ``eps = (pi/4) G a b c_jj s_C / (Q mu)``;
5. ``F = (2 Q mu / pi) [kA eps / (1 + (kA eps)^2) + arctan(kS eps)]``;
6. spin: ``k_s = 1 + 6.3 (1 - e^(-a/b))``,
   ``eps_M = (8/3) G b sqrt(a b) C23 |s_yC| / (k_s Q mu)``,
   ``delta = (eps_M^2 - 1)/(eps_M^2 + 1)``,
   ``K_M = |eps_M| (delta^3/3 - delta^2/2 + 1/6) - (1/3) sqrt((1 - delta^2)^3)``,
   ``F_yS = -(9/16) a Q mu K_M k_s phi / s_C``;
7. ``Fx = F s_x / s_C``, ``Fy = F s_y / s_C + F_yS``.

Polach's forces point along the creepages, which is raildyn's convention for
the force on the wheel (creepage = minus the wheel's slip), so no sign is
changed. The small-spin limit is ``Fy = G c^3 C23 phi`` (test T-P3), which
fixes the sign of ``F_yS`` and the ``s_yC`` condition. ``kA = kS = 1`` and a
constant ``mu`` is the 1999 method (the reference case, mu = 0.3). The
method gives no spin moment: ``Mz = 0``.

Parameter sets of Polach 2005 (formulas.md, tag [M] corroborated by Open Rails):
``dry``: kA 1.00, kS 0.40, mu0 0.55, A 0.40, B 0.60 s/m;
``wet``: kA 0.30, kS 0.10, mu0 0.30, A 0.40, B 0.20 s/m.
The initial slope is ``(kA + kS)/2`` times Kalker's (0.70 dry, 0.20 wet).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba

from raildyn.contact.creep.base import (
    ZERO_FORCES,
    CreepForces,
    Friction,
    as_friction,
    check_inputs,
)
from raildyn.contact.creepage import Creepage
from raildyn.contact.kalker import kalker_kernel
from raildyn.contact.normal import ContactEllipse, Material
from raildyn.errors import ContactError


@dataclass(frozen=True)
class PolachParameters:
    """Polach 2005 reduction factors and friction law of one rail condition."""

    k_adhesion: float
    k_slip: float
    friction: Friction


POLACH_CONDITIONS = {
    "dry": PolachParameters(1.00, 0.40, Friction(0.55, 0.40, 0.60)),
    "wet": PolachParameters(0.30, 0.10, Friction(0.30, 0.40, 0.20)),
}
"""Polach (2005) "recommended for engineering applications" (formulas.md sec. 3.1)."""


@numba.njit(cache=True)
def polach_kernel(
    normal_force: float,
    a: float,
    b: float,
    shear_modulus: float,
    c11: float,
    c22: float,
    c23: float,
    longitudinal: float,
    lateral: float,
    spin: float,
    static_friction: float,
    kinetic_ratio: float,
    decay: float,
    speed: float,
    k_adhesion: float,
    k_slip: float,
) -> tuple:
    """Polach's creep forces ``(Fx, Fy, Mz)`` on the wheel for plain floats (SI, no checks).

    Arguments as in :class:`Polach` (``spin`` in 1/m, ``speed`` in m/s,
    ``decay`` in s/m); Kalker's coefficients already evaluated.
    """
    if normal_force <= 0.0:
        return 0.0, 0.0, 0.0
    sx = longitudinal
    sy = lateral
    # Step 1: spin increases the lateral creepage only when it adds to it.
    sy_corrected = sy + spin * a
    if abs(sy_corrected) <= abs(sy):
        sy_corrected = sy
    s_corrected = math.sqrt(sx * sx + sy_corrected * sy_corrected)
    if s_corrected == 0.0:
        return 0.0, 0.0, 0.0
    # Step 2: creep coefficient in the direction of the translational creepage.
    s = math.sqrt(sx * sx + sy * sy)
    if s > 0.0:
        cx = c11 * sx / s
        cy = c22 * sy / s
        c_jj = math.sqrt(cx * cx + cy * cy)
    else:
        c_jj = c22
    # Step 3: friction falls with the slip velocity (Polach 2005).
    mu = static_friction * (
        (1.0 - kinetic_ratio) * math.exp(-decay * abs(speed) * s_corrected) + kinetic_ratio
    )
    q_mu = normal_force * mu
    # Steps 4, 5: gradient of tangential stress and the resultant creep force.
    eps = 0.25 * math.pi * shear_modulus * a * b * c_jj * s_corrected / q_mu
    ka_eps = k_adhesion * eps
    force = 2.0 * q_mu / math.pi * (ka_eps / (1.0 + ka_eps * ka_eps) + math.atan(k_slip * eps))
    fx = force * sx / s_corrected
    fy = force * sy / s_corrected
    # Step 6: lateral force from spin.
    if spin != 0.0:
        k_spin = 1.0 + 6.3 * (1.0 - math.exp(-a / b))
        eps_m = (
            8.0
            / 3.0
            * shear_modulus
            * b
            * math.sqrt(a * b)
            * c23
            * abs(sy_corrected)
            / (k_spin * q_mu)
        )
        eps2 = eps_m * eps_m
        delta = (eps2 - 1.0) / (eps2 + 1.0)
        one_minus = 1.0 - delta * delta
        k_moment = (
            eps_m * (delta**3 / 3.0 - delta * delta / 2.0 + 1.0 / 6.0)
            - math.sqrt(one_minus * one_minus * one_minus) / 3.0
        )
        fy += -9.0 / 16.0 * a * q_mu * k_moment * k_spin * spin / s_corrected
    # Coulomb's bound |F| <= mu Q: adding the spin force to the creepage force (Polach
    # 1999, step 6) can overshoot it at large spin and a/b (seen: 1.9 % of mu(w) Q
    # at phi = -2 1/m, a/b = 4, wet); the overshoot is removed, the direction kept.
    total = math.hypot(fx, fy)
    if total > q_mu:
        fx *= q_mu / total
        fy *= q_mu / total
    return fx, fy, 0.0


@numba.njit(cache=True)
def polach_contact_kernel(
    normal_force: float,
    a: float,
    b: float,
    shear_modulus: float,
    poisson_ratio: float,
    longitudinal: float,
    lateral: float,
    spin: float,
    static_friction: float,
    kinetic_ratio: float,
    decay: float,
    speed: float,
    k_adhesion: float,
    k_slip: float,
) -> tuple:
    """:func:`polach_kernel` with Kalker's coefficients interpolated inside (compiled)."""
    if normal_force <= 0.0:
        return 0.0, 0.0, 0.0
    c11, c22, c23 = kalker_kernel(a / b, poisson_ratio)
    return polach_kernel(
        normal_force,
        a,
        b,
        shear_modulus,
        c11,
        c22,
        c23,
        longitudinal,
        lateral,
        spin,
        static_friction,
        kinetic_ratio,
        decay,
        speed,
        k_adhesion,
        k_slip,
    )


@dataclass(frozen=True)
class Polach:
    """Polach's method as a creep model.

    Parameters
    ----------
    k_adhesion, k_slip
        Polach 2005 reduction factors ``kA``, ``kS`` with ``0 < kS <= kA <= 1``
        (1, 1: the 1999 method).
    friction
        Default friction (used when :meth:`forces` gets none).
    """

    k_adhesion: float = 1.0
    k_slip: float = 1.0
    friction: Friction | None = None

    name = "polach"

    def __post_init__(self) -> None:
        ka, ks = float(self.k_adhesion), float(self.k_slip)
        if not (math.isfinite(ka) and math.isfinite(ks) and 0.0 < ks <= ka <= 1.0):
            raise ContactError(
                f"polach k_adhesion = {self.k_adhesion!r}, k_slip = {self.k_slip!r}: "
                "need 0 < k_slip <= k_adhesion <= 1"
            )

    @classmethod
    def for_condition(cls, condition: str) -> Polach:
        """Polach 2005 parameters for ``"dry"`` or ``"wet"`` rails."""
        try:
            p = POLACH_CONDITIONS[condition]
        except KeyError:
            raise ContactError(
                f"condition = {condition!r}: must be one of {sorted(POLACH_CONDITIONS)}"
            ) from None
        return cls(p.k_adhesion, p.k_slip, p.friction)

    def forces(
        self,
        creepage: Creepage,
        normal_force: float,
        ellipse: ContactEllipse,
        material: Material,
        friction: Friction | float | None = None,
        speed: float = 0.0,
    ) -> CreepForces:
        """Creep forces on the wheel (N; ``Mz = 0``), see the module docstring.

        ``speed`` (m/s) is the reference speed: slip velocity ``w = speed * s_C``.
        """
        force = check_inputs(creepage, normal_force, ellipse, material)
        law = as_friction(friction, self.friction)
        if force == 0.0:
            return ZERO_FORCES
        fx, fy, mz = polach_contact_kernel(
            force,
            ellipse.a,
            ellipse.b,
            material.shear_modulus,
            material.poisson_ratio,
            creepage.longitudinal,
            creepage.lateral,
            creepage.spin,
            law.static,
            law.kinetic_ratio,
            law.decay,
            float(speed),
            float(self.k_adhesion),
            float(self.k_slip),
        )
        return CreepForces(float(fx), float(fy), float(mz))
