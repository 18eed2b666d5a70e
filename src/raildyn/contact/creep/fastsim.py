"""FASTSIM: Kalker's fast algorithm for the simplified theory of rolling contact.

Reference: J.J. Kalker, *A fast algorithm for the simplified theory of rolling
contact*, Vehicle System Dynamics 11 (1982) 1-13; formulas.md sec. 3.2.

Simplified theory: the surface displacement difference is ``u = L p`` with
three flexibilities (Kalker's, from the linear coefficients so that FASTSIM
reproduces the linear theory at vanishing creepage):

    ``L1 = 8 a / (3 C11 G)``, ``L2 = 8 a / (3 C22 G)``,
    ``L3 = pi a sqrt(a/b) / (4 C23 G)``.

In the adhesion zone of steady rolling the traction on the wheel grows from
the leading edge ``x = +a`` as (raildyn's sign, see :mod:`raildyn.contact.creepage`)

    ``dp_x/d(-x) = xi_x / L1 - phi y / L3``,  ``dp_y/d(-x) = xi_y / L2 + phi x / L3``,

and where ``|p|`` would exceed the traction bound ``mu p_n`` it is scaled back
onto it (slip). Traction bounds: *elliptic* (Hertz,
``p_n = 3N/(2 pi a b) sqrt(1 - x^2/a^2 - y^2/b^2)``) or *parabolic* (Kalker's
original, ``p_n = 2N/(pi a b) (1 - x^2/a^2 - y^2/b^2)``).

Discretisation (:func:`fastsim_kernel`, the grid version used by CONTACT's
``modif_fastsim`` in ``src/m_solvpt.f90``): ``nx x ny`` equal cells on the
ellipse's bounding box; a cell is in contact when its centre lies inside the
ellipse; along each row the traction is marched from the leading to the
trailing edge by full steps ``dx`` (implicit Euler, the first contact cell of
a row gets one full step), the creepage evaluated at cell centres except
the spin term of ``p_y``, taken ``dx/6`` upstream (``x + dx/6``, CONTACT's
default ``facphi = 1/6``; with it and CONTACT's flexibilities this kernel
reproduces CONTACT's printed FASTSIM results to 4 digits). The error is
O(1/nx): at 40 x 40 the linear-range forces are a few per cent high.

:func:`fastsim_kalker1982` is the normalised strip version of the 1982 paper
(``mx`` elements per strip, strips refined to ``TOL`` near the line where
``ux = y fx``) used to check the paper's printed cases.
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

TRACTION_BOUNDS = ("elliptic", "parabolic")


def kalker_flexibilities(ellipse: ContactEllipse, material: Material) -> tuple[float, float, float]:
    """Kalker's flexibilities ``(L1, L2, L3)`` (m/Pa) of the simplified theory."""
    c11, c22, c23 = kalker_kernel(ellipse.ratio, material.poisson_ratio)
    return _flexibilities(ellipse.a, ellipse.b, material.shear_modulus, c11, c22, c23)


@numba.njit(cache=True)
def _flexibilities(a: float, b: float, g: float, c11: float, c22: float, c23: float) -> tuple:
    return (
        8.0 * a / (3.0 * c11 * g),
        8.0 * a / (3.0 * c22 * g),
        math.pi * a * math.sqrt(a / b) / (4.0 * c23 * g),
    )


@numba.njit(cache=True)
def fastsim_kernel(
    normal_force: float,
    a: float,
    b: float,
    flex_x: float,
    flex_y: float,
    flex_spin: float,
    mu: float,
    longitudinal: float,
    lateral: float,
    spin: float,
    nx: int,
    ny: int,
    elliptic: bool,
    spin_offset: float,
) -> tuple:
    """Grid FASTSIM for plain floats: ``(Fx, Fy, Mz)`` on the wheel (N, N m).

    ``flex_*`` are ``L1, L2, L3`` (m/Pa), ``spin`` in 1/m; the spin term of
    ``p_y`` is taken at ``x + spin_offset * dx`` (CONTACT's ``facphi``). See
    the module docstring for the discretisation.
    """
    if normal_force <= 0.0:
        return 0.0, 0.0, 0.0
    dx = 2.0 * a / nx
    dy = 2.0 * b / ny
    if elliptic:
        pressure_scale = 3.0 * normal_force / (2.0 * math.pi * a * b)
    else:
        pressure_scale = 2.0 * normal_force / (math.pi * a * b)
    fx = 0.0
    fy = 0.0
    mz = 0.0
    for j in range(ny):
        y = -b + (j + 0.5) * dy
        yy = (y / b) ** 2
        # Constant along the row: the creepage part of dp_x per step.
        step_x = dx * (longitudinal / flex_x - spin * y / flex_spin)
        px = 0.0
        py = 0.0
        row_x = 0.0
        row_y = 0.0
        row_m = 0.0
        for i in range(nx - 1, -1, -1):
            x = -a + (i + 0.5) * dx
            inside = 1.0 - (x / a) ** 2 - yy
            if inside <= 0.0:
                px = 0.0
                py = 0.0
                continue
            px += step_x
            py += dx * (lateral / flex_y + spin * (x + spin_offset * dx) / flex_spin)
            bound = mu * pressure_scale * (math.sqrt(inside) if elliptic else inside)
            magnitude = math.sqrt(px * px + py * py)
            if magnitude > bound:
                px *= bound / magnitude
                py *= bound / magnitude
            row_x += px
            row_y += py
            row_m += x * py - y * px
        fx += row_x
        fy += row_y
        mz += row_m
    area = dx * dy
    return fx * area, fy * area, mz * area


@numba.njit(cache=True)
def _kalker1982_strip(
    ux: float, uy: float, fx: float, fy: float, mx: int, dy: float, y: float
) -> tuple:
    """One strip of the normalised 1982 algorithm: sums of ``(Px dA, Py dA)``.

    Elements of length ``dx = 2 x0 / mx``; the first step from the leading
    edge ``x0 = sqrt(1 - y^2)`` to the first element centre is ``dx/2``, then
    full steps; the spin term ``fy x`` is taken at the middle of each step.
    Parabolic bound ``1 - x^2 - y^2``; ``P`` is the traction on the body
    whose rigid slip is ``(ux - y fx, uy + fy x)`` (so ``P`` opposes it).
    """
    x_lead = math.sqrt(1.0 - y * y)
    dx = 2.0 * x_lead / mx
    sx = ux - y * fx
    px = 0.0
    py = 0.0
    tx = 0.0
    ty = 0.0
    x_prev = x_lead
    x = x_lead - 0.5 * dx
    for _ in range(mx):
        sy = uy + fy * 0.5 * (x_prev + x)
        px -= sx * (x_prev - x)
        py -= sy * (x_prev - x)
        bound = 1.0 - y * y - x * x
        ratio = math.sqrt(px * px + py * py) / bound
        if ratio > 1.0:
            px /= ratio
            py /= ratio
        tx += px * dx * dy
        ty += py * dx * dy
        x_prev = x
        x -= dx
    return tx, ty


@numba.njit(cache=True)
def fastsim_kalker1982(
    ux: float, uy: float, fx: float, fy: float, mx: int, my: int, tol: float
) -> tuple:
    """Kalker's 1982 normalised FASTSIM with his strip layout: ``(Tx, Ty)``.

    Normalised variables (x in units of a, y of b): rigid slip in strip ``y``
    ``(ux - y fx, uy + fy x)``, parabolic bound ``1 - x^2 - y^2``, result
    ``T = (2/pi) sum P dA`` (force over ``mu N``) of the traction on the body
    with that slip (opposing it).

    Strip layout: if ``|ux| > |fx|`` or ``|uy| > |fy|`` (no sign change of the
    longitudinal slip inside the ellipse) ``my`` equal strips over
    ``-1 < y < 1``. Otherwise the ellipse is split at ``y* = ux/fx`` and each
    part of width ``w`` gets ``floor(w my / 2) + 1`` equal strips; the strip
    next to ``y*`` is halved repeatedly while half its width exceeds ``tol``.
    """
    tx = 0.0
    ty = 0.0
    if abs(ux) > abs(fx) or abs(uy) > abs(fy):
        dy = 2.0 / my
        for k in range(my):
            y = -1.0 + (k + 0.5) * dy
            sx, sy = _kalker1982_strip(ux, uy, fx, fy, mx, dy, y)
            tx += sx
            ty += sy
    else:
        split = ux / fx
        for sign in (1.0, -1.0):
            # Part from the edge y = sign down to the split line.
            width = 1.0 - sign * split
            dy = width / (math.floor(width * my / 2.0) + 1.0)
            # Distance from the edge (in the direction of the split) of the strip centres.
            far_edge = 1.0
            y_abs = far_edge - 0.5 * dy
            limit = sign * split + dy  # centres below this (times sign) belong to the last strip
            while y_abs >= limit - 1e-14:
                sx, sy = _kalker1982_strip(ux, uy, fx, fy, mx, dy, sign * y_abs)
                tx += sx
                ty += sy
                y_abs -= dy
            # The strip next to the split line: halve while half its width exceeds tol.
            while tol < 0.5 * dy:
                dy *= 0.5
                y_upper = y_abs + 0.5 * dy
                sx, sy = _kalker1982_strip(ux, uy, fx, fy, mx, dy, sign * y_upper)
                tx += sx
                ty += sy
                y_abs = y_upper - dy
            sx, sy = _kalker1982_strip(ux, uy, fx, fy, mx, dy, sign * y_abs)
            tx += sx
            ty += sy
    return 2.0 * tx / math.pi, 2.0 * ty / math.pi


@dataclass(frozen=True)
class Fastsim:
    """FASTSIM (grid version) as a creep model.

    Parameters
    ----------
    traction_bound
        ``"elliptic"`` (Hertz pressure) or ``"parabolic"`` (Kalker 1982).
    nx, ny
        Cells along ``a`` (rolling) and ``b`` over the ellipse's bounding box.
    friction
        Default friction; a slip-velocity law is evaluated at
        ``w = speed * sqrt(xi_x^2 + xi_y^2)`` (as CONTACT does for FASTSIM).
    flexibilities
        Optional ``(L1, L2, L3)`` (m/Pa) replacing Kalker's.
    spin_offset
        Upstream shift of the spin term in cells (CONTACT's ``facphi``, 1/6).
    """

    traction_bound: str = "elliptic"
    nx: int = 40
    ny: int = 40
    friction: Friction | None = None
    flexibilities: tuple[float, float, float] | None = None
    spin_offset: float = 1.0 / 6.0

    name = "fastsim"

    def __post_init__(self) -> None:
        if self.traction_bound not in TRACTION_BOUNDS:
            raise ContactError(
                f"traction_bound = {self.traction_bound!r}: must be one of {TRACTION_BOUNDS}"
            )
        for name in ("nx", "ny"):
            value = getattr(self, name)
            if not isinstance(value, int) or value < 1:
                raise ContactError(f"fastsim.{name} = {value!r}: must be an integer >= 1")

    def forces(
        self,
        creepage: Creepage,
        normal_force: float,
        ellipse: ContactEllipse,
        material: Material,
        friction: Friction | float | None = None,
        speed: float = 0.0,
    ) -> CreepForces:
        """Creep forces on the wheel (N, N m) by FASTSIM."""
        force = check_inputs(creepage, normal_force, ellipse, material)
        law = as_friction(friction, self.friction)
        if force == 0.0:
            return ZERO_FORCES
        if self.flexibilities is None:
            flex = kalker_flexibilities(ellipse, material)
        else:
            flex = tuple(float(v) for v in self.flexibilities)
        slip = abs(speed) * math.hypot(creepage.longitudinal, creepage.lateral)
        fx, fy, mz = fastsim_kernel(
            force,
            ellipse.a,
            ellipse.b,
            flex[0],
            flex[1],
            flex[2],
            law.coefficient(slip),
            creepage.longitudinal,
            creepage.lateral,
            creepage.spin,
            self.nx,
            self.ny,
            self.traction_bound == "elliptic",
            float(self.spin_offset),
        )
        return CreepForces(float(fx), float(fy), float(mz))
