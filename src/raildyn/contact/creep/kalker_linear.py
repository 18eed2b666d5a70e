"""Kalker's linear theory of rolling contact (Kalker 1967/1990; formulas.md sec. 2.1).

In raildyn's sign convention (creepage = minus the wheel's slip, force on the
wheel along the creepage; derivation in :mod:`raildyn.contact.creepage`):

    ``Fx = G c^2 C11 xi_x``,
    ``Fy = G c^2 C22 xi_y + G c^3 C23 phi``,
    ``Mz = -G c^3 C23 xi_y + G c^4 C33 phi``,   ``c = sqrt(a b)``.

C33 has no citable public table (see :mod:`raildyn.contact.kalker`), so the
``C33`` spin term is included only when the caller gives ``spin_moment_coefficient``.
Linear theory holds for small creepages only; ``limit_to_friction=True``
scales the tangential force down to ``mu N`` where it would exceed it
(a "linear with saturation" model, the direction kept).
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
from raildyn.contact.kalker import kalker_coefficients, kalker_kernel
from raildyn.contact.normal import ContactEllipse, Material


@dataclass(frozen=True)
class KalkerLinear:
    """Kalker's linear creep-force law.

    Parameters
    ----------
    limit_to_friction
        If true, cap ``sqrt(Fx^2 + Fy^2)`` at ``mu N`` (needs friction).
    spin_moment_coefficient
        Kalker's C33 (-) if known; ``None`` leaves the ``C33 phi`` term out of ``Mz``.
    friction
        Default friction for ``limit_to_friction``.
    """

    limit_to_friction: bool = False
    spin_moment_coefficient: float | None = None
    friction: Friction | None = None

    name = "kalker_linear"

    def forces(
        self,
        creepage: Creepage,
        normal_force: float,
        ellipse: ContactEllipse,
        material: Material,
        friction: Friction | float | None = None,
        speed: float = 0.0,
    ) -> CreepForces:
        """Creep forces on the wheel (N, N m) for the given creepages.

        ``speed`` (m/s) is only used for a slip-velocity-dependent friction
        when ``limit_to_friction`` is set (slip velocity ``speed * |xi|``).
        """
        force = check_inputs(creepage, normal_force, ellipse, material)
        if friction is not None:
            as_friction(friction, None)  # validates the coefficient even when unused
        if force == 0.0:
            return ZERO_FORCES
        kalker_coefficients(ellipse.ratio, material.poisson_ratio)  # checks a/b and nu
        c33 = math.nan if self.spin_moment_coefficient is None else self.spin_moment_coefficient
        fx, fy, mz = kalker_linear_kernel(
            ellipse.a, ellipse.b, material.shear_modulus, material.poisson_ratio,
            creepage.longitudinal, creepage.lateral, creepage.spin, c33,
        )  # fmt: skip
        if self.limit_to_friction:
            law = as_friction(friction, self.friction)
            slip = abs(speed) * math.hypot(creepage.longitudinal, creepage.lateral)
            fx, fy, mz = saturate_to_friction(fx, fy, mz, law.coefficient(slip) * force)
        return CreepForces(float(fx), float(fy), float(mz))


@numba.njit(cache=True)
def kalker_linear_kernel(a, b, shear_modulus, poisson_ratio, xi_x, xi_y, spin, c33) -> tuple:
    """``(Fx, Fy, Mz)`` (N, N, N m) of Kalker's linear theory for plain floats.

    The formulas of the module docstring with ``C11, C22, C23`` from
    :func:`raildyn.contact.kalker.kalker_kernel` at ``a/b``; ``c33 = nan`` leaves the
    ``C33`` spin term out of ``Mz``. No checks (see :meth:`KalkerLinear.forces`).
    """
    c11, c22, c23 = kalker_kernel(a / b, poisson_ratio)
    g = shear_modulus
    c = math.sqrt(a * b)
    fx = g * c * c * c11 * xi_x
    fy = g * c * c * c22 * xi_y + g * c**3 * c23 * spin
    mz = -g * c**3 * c23 * xi_y
    if not math.isnan(c33):
        mz += g * c**4 * c33 * spin
    return fx, fy, mz


@numba.njit(cache=True)
def saturate_to_friction(fx, fy, mz, bound) -> tuple:
    """Scale ``(Fx, Fy, Mz)`` down so that ``hypot(Fx, Fy) <= bound`` (N), direction kept."""
    total = math.hypot(fx, fy)
    if total > bound:
        scale = bound / total
        return fx * scale, fy * scale, mz * scale
    return fx, fy, mz
