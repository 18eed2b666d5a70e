"""Creep models in compiled form: a row of numbers per model and one dispatching kernel.

The compiled engine (:mod:`raildyn.railway.engine`) evaluates the creep forces of every
contact inside the normal-force fixed point, so each model of :mod:`raildyn.contact.creep`
that has a compiled form is described by a float row (:func:`creep_parameters`) and
evaluated by :func:`creep_forces_kernel`: Hertz semi-axes from the normal force
(:func:`raildyn.contact.normal.hertz_semi_axes`), then Polach
(:func:`raildyn.contact.creep.polach.polach_contact_kernel`), Kalker's linear theory
(:func:`raildyn.contact.creep.kalker_linear.kalker_linear_kernel`, optionally saturated
at ``mu N``) or FASTSIM (:func:`raildyn.contact.creep.fastsim.fastsim_kernel`). The
kernels are the same ones the Python models call, so both paths share one copy of the
physics.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from raildyn.contact.creep.base import as_friction
from raildyn.contact.creep.fastsim import Fastsim, _flexibilities, fastsim_kernel
from raildyn.contact.creep.kalker_linear import (
    KalkerLinear,
    kalker_linear_kernel,
    saturate_to_friction,
)
from raildyn.contact.creep.polach import Polach, polach_contact_kernel
from raildyn.contact.kalker import kalker_kernel
from raildyn.contact.normal import hertz_semi_axes

POLACH = 0
"""Model code: Polach (1999/2005)."""
KALKER_LINEAR = 1
"""Model code: Kalker's linear theory (optionally saturated at mu N)."""
FASTSIM = 2
"""Model code: Kalker's FASTSIM (grid version of :class:`raildyn.contact.creep.Fastsim`)."""

# Columns of a creep-parameter row.
(
    MODEL,
    SHEAR_MODULUS,
    POISSON_RATIO,
    CONTACT_MODULUS,
    STATIC_FRICTION,
    KINETIC_RATIO,
    DECAY,
    K_ADHESION,
    K_SLIP,
    MINIMUM_SPEED,
    LIMIT_TO_FRICTION,
    C33,
    NX,
    NY,
    ELLIPTIC,
    SPIN_OFFSET,
    FLEX_X,
    FLEX_Y,
    FLEX_SPIN,
) = range(19)
N_PARAMETERS = 19
"""Length of a creep-parameter row."""


def _friction_columns(row, law) -> None:
    if law is None:
        row[STATIC_FRICTION], row[KINETIC_RATIO], row[DECAY] = 1.0, 1.0, 0.0
    else:
        row[STATIC_FRICTION] = law.static
        row[KINETIC_RATIO] = law.kinetic_ratio
        row[DECAY] = law.decay


def creep_parameters(creep_model, friction, material, minimum_speed) -> np.ndarray | None:
    """Float row of a creep model for :func:`creep_forces_kernel`, or ``None``.

    ``None`` when the model has no compiled form (a user-defined model) or when the
    Python path would raise for it (Kalker linear saturated without a friction law).
    ``friction`` is resolved as the Python path does (``as_friction(friction,
    model.friction)``); ``material`` gives ``G``, ``nu`` and ``E*``; ``minimum_speed``
    (m/s) regularises the creepages (:mod:`raildyn.contact.creepage`).
    """
    row = np.zeros(N_PARAMETERS)
    row[C33] = math.nan
    row[FLEX_X] = row[FLEX_Y] = row[FLEX_SPIN] = math.nan
    if isinstance(creep_model, Polach):
        row[MODEL] = POLACH
        row[K_ADHESION], row[K_SLIP] = creep_model.k_adhesion, creep_model.k_slip
        _friction_columns(row, as_friction(friction, creep_model.friction))
    elif isinstance(creep_model, KalkerLinear):
        row[MODEL] = KALKER_LINEAR
        row[LIMIT_TO_FRICTION] = 1.0 if creep_model.limit_to_friction else 0.0
        if creep_model.spin_moment_coefficient is not None:
            row[C33] = float(creep_model.spin_moment_coefficient)
        law = None
        if friction is not None or creep_model.friction is not None:
            law = as_friction(friction, creep_model.friction)
        if law is None and creep_model.limit_to_friction:
            return None  # the Python path raises its own error for this case
        _friction_columns(row, law)
    elif isinstance(creep_model, Fastsim):
        row[MODEL] = FASTSIM
        row[NX], row[NY] = creep_model.nx, creep_model.ny
        row[ELLIPTIC] = 1.0 if creep_model.traction_bound == "elliptic" else 0.0
        row[SPIN_OFFSET] = creep_model.spin_offset
        if creep_model.flexibilities is not None:
            row[FLEX_X], row[FLEX_Y], row[FLEX_SPIN] = creep_model.flexibilities
        _friction_columns(row, as_friction(friction, creep_model.friction))
    else:
        return None
    row[SHEAR_MODULUS] = material.shear_modulus
    row[POISSON_RATIO] = material.poisson_ratio
    row[CONTACT_MODULUS] = material.contact_modulus
    row[MINIMUM_SPEED] = minimum_speed
    return row


@numba.njit(cache=True)
def friction_coefficient(p, slip_velocity) -> float:
    """``mu(w)`` of the row's friction law (:class:`raildyn.contact.creep.Friction`)."""
    w = abs(slip_velocity)
    return p[STATIC_FRICTION] * (
        (1.0 - p[KINETIC_RATIO]) * math.exp(-p[DECAY] * w) + p[KINETIC_RATIO]
    )


@numba.njit(cache=True)
def _fastsim_forces(normal_force, a, b, xi_x, xi_y, spin, v_ref, p) -> tuple:
    if math.isnan(p[FLEX_X]):
        c11, c22, c23 = kalker_kernel(a / b, p[POISSON_RATIO])
        flex = _flexibilities(a, b, p[SHEAR_MODULUS], c11, c22, c23)
    else:
        flex = (p[FLEX_X], p[FLEX_Y], p[FLEX_SPIN])
    mu = friction_coefficient(p, abs(v_ref) * math.hypot(xi_x, xi_y))
    return fastsim_kernel(
        normal_force, a, b, flex[0], flex[1], flex[2], mu, xi_x, xi_y, spin,
        int(p[NX]), int(p[NY]), p[ELLIPTIC] != 0.0, p[SPIN_OFFSET],
    )  # fmt: skip


@numba.njit(cache=True)
def creep_forces_kernel(normal_force, curvature_a, curvature_b, m, n, xi_x, xi_y, spin, v_ref,
                        p):  # fmt: skip
    """``(a, b, Fx, Fy, Mz)`` of one contact: the Hertz ellipse, then the creep model.

    ``m, n`` are the Hertz coefficients of the curvature sums ``A, B`` (1/m)
    (:func:`raildyn.contact.normal.hertz_coefficients_kernel`); creepages ``xi_x,
    xi_y`` (-), ``spin`` (1/m), ``v_ref`` (m/s); ``p`` a row of
    :func:`creep_parameters`. Zero ellipse and forces when ``normal_force <= 0`` (the
    wheel lifts). Forces on the wheel in the contact frame (N, N, N m).
    """
    if normal_force <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    a, b = hertz_semi_axes(normal_force, curvature_a, curvature_b, m, n, p[CONTACT_MODULUS])
    model = p[MODEL]
    if model == POLACH:
        fx, fy, mz = polach_contact_kernel(
            normal_force, a, b, p[SHEAR_MODULUS], p[POISSON_RATIO], xi_x, xi_y, spin,
            p[STATIC_FRICTION], p[KINETIC_RATIO], p[DECAY], v_ref, p[K_ADHESION], p[K_SLIP],
        )  # fmt: skip
    elif model == FASTSIM:
        fx, fy, mz = _fastsim_forces(normal_force, a, b, xi_x, xi_y, spin, v_ref, p)
    else:
        fx, fy, mz = kalker_linear_kernel(
            a, b, p[SHEAR_MODULUS], p[POISSON_RATIO], xi_x, xi_y, spin, p[C33]
        )
        if p[LIMIT_TO_FRICTION] != 0.0:
            bound = friction_coefficient(p, abs(v_ref) * math.hypot(xi_x, xi_y)) * normal_force
            fx, fy, mz = saturate_to_friction(fx, fy, mz, bound)
    return a, b, fx, fy, mz
