"""Normal contact by Hertz: the contact ellipse, peak pressure and approach.

Inputs are the *relative curvatures* of wheel and rail at the contact point
along the two contact-frame tangents (``t1`` the rolling direction, ``t2``
lateral, see :mod:`raildyn.contact.creepage`): the sum of both bodies'
principal curvatures (1/m, positive where a surface is convex, negative where
it is concave, e.g. a rail's rolling direction is 0 and a worn wheel's flange
root is negative). The principal directions of both surfaces are assumed to
coincide with ``t1`` and ``t2`` (no yaw-induced rotation of the ellipse), the
usual assumption of railway codes.

Hertz theory (Johnson, *Contact Mechanics*, 1985, sec. 4.2; formulas.md sec. 2.2)
    ``A = rolling_curvature / 2``, ``B = lateral_curvature / 2``,
    ``cos(theta) = |B - A| / (A + B)``. With ``k = minor/major <= 1`` and
    ``e^2 = 1 - k^2``, the ratio of the curvature sums fixes ``k``:

    ``B/A = (E(e)/k^2 - K(e)) / (K(e) - E(e))``  (major axis along the smaller sum),

    ``m^3 = 2 E(e) / (pi k^2)``, ``n = k m``,
    ``major = m c0``, ``minor = n c0``, ``c0 = (3 N / (4 E* (A + B)))^(1/3)``,
    ``1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2``
    (equivalently ``c0 = (3 pi N (k1 + k2) / (4 (A + B)))^(1/3)`` with
    ``k_i = (1 - nu_i^2)/(pi E_i)``), peak pressure ``p0 = 3 N / (2 pi a b)``
    and approach ``delta = p0 * minor * K(e) / E*``.

``K`` and ``E`` are the complete elliptic integrals of the first and second
kind (parameter ``m = e^2``), computed by the arithmetic-geometric mean in a
compiled kernel; the ratio equation is solved for ``k`` by the Illinois
method to ~1e-14 in ``ln k``. There is no table: the coefficients ``m, n``
are exact to round-off.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba

from raildyn.errors import ContactError, ParameterError

# ---------------------------------------------------------------------------
# Material and ellipse
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Material:
    """Linear-elastic material of wheel and rail (both bodies alike).

    Parameters
    ----------
    youngs_modulus
        Young's modulus E (Pa). Default 210 GPa (steel).
    poisson_ratio
        Poisson's ratio nu (-), in [0, 0.5]. Default 0.3.
    """

    youngs_modulus: float = 210e9
    poisson_ratio: float = 0.3

    def __post_init__(self) -> None:
        e = _finite("material.youngs_modulus", self.youngs_modulus)
        nu = _finite("material.poisson_ratio", self.poisson_ratio)
        if e <= 0.0:
            raise ParameterError("material.youngs_modulus", self.youngs_modulus, "must be > 0 Pa")
        if not 0.0 <= nu <= 0.5:
            raise ParameterError(
                "material.poisson_ratio", self.poisson_ratio, "must be in [0, 0.5]"
            )

    @classmethod
    def from_shear_modulus(cls, shear_modulus: float, poisson_ratio: float = 0.3) -> Material:
        """Material with shear modulus ``G`` (Pa): ``E = 2 G (1 + nu)``."""
        g = _finite("material.shear_modulus", shear_modulus)
        if g <= 0.0:
            raise ParameterError("material.shear_modulus", shear_modulus, "must be > 0 Pa")
        return cls(youngs_modulus=2.0 * g * (1.0 + poisson_ratio), poisson_ratio=poisson_ratio)

    @property
    def shear_modulus(self) -> float:
        """Shear modulus ``G = E / (2 (1 + nu))`` (Pa)."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))

    @property
    def contact_modulus(self) -> float:
        """Hertz contact modulus ``E*`` (Pa) of two bodies of this material.

        ``1/E* = 2 (1 - nu^2) / E`` (Johnson 1985, eq. 4.22 with equal bodies).
        """
        return self.youngs_modulus / (2.0 * (1.0 - self.poisson_ratio**2))


@dataclass(frozen=True)
class ContactEllipse:
    """Semi-axes of an elliptical contact area.

    Attributes
    ----------
    a
        Semi-axis along the rolling direction ``t1`` (m).
    b
        Semi-axis along the lateral direction ``t2`` (m).
    """

    a: float
    b: float

    def __post_init__(self) -> None:
        for name, value in (("ellipse.a", self.a), ("ellipse.b", self.b)):
            v = _finite(name, value, error=ContactError)
            if v <= 0.0:
                raise ContactError(f"{name} = {value!r}: semi-axis must be > 0 m")

    @property
    def c(self) -> float:
        """Geometric mean radius ``c = sqrt(a b)`` (m) used by Kalker's coefficients."""
        return math.sqrt(self.a * self.b)

    @property
    def ratio(self) -> float:
        """Aspect ratio ``a / b`` (-)."""
        return self.a / self.b

    @property
    def area(self) -> float:
        """Contact area ``pi a b`` (m^2)."""
        return math.pi * self.a * self.b


@dataclass(frozen=True)
class HertzContact:
    """Result of a Hertz normal-contact evaluation.

    Attributes
    ----------
    ellipse
        The contact ellipse (a along ``t1``, b along ``t2``), m.
    normal_force
        Normal force N (N).
    peak_pressure
        Maximum pressure ``p0 = 3 N / (2 pi a b)`` (Pa).
    approach
        Approach (penetration) of distant points of the two bodies (m).
    m, n
        Hertz coefficients of the major and minor semi-axis (-).
    """

    ellipse: ContactEllipse
    normal_force: float
    peak_pressure: float
    approach: float
    m: float
    n: float


# ---------------------------------------------------------------------------
# Compiled kernels
# ---------------------------------------------------------------------------


@numba.njit(cache=True)
def elliptic_integrals(parameter: float) -> tuple:
    """Complete elliptic integrals ``(K(m), E(m))`` for parameter ``m = e^2`` in [0, 1).

    Arithmetic-geometric mean (Abramowitz & Stegun 17.6): ``K = pi / (2 a_N)``,
    ``E = K (1 - sum_n 2^(n-1) c_n^2)`` with ``c_0^2 = m``. Converges
    quadratically; 6 to 8 iterations reach round-off for ``m < 1 - 1e-12``.
    """
    a = 1.0
    b = math.sqrt(1.0 - parameter)
    total = 0.5 * parameter  # 2^(-1) c_0^2
    power = 0.5
    for _ in range(40):
        c = 0.5 * (a - b)
        a, b = 0.5 * (a + b), math.sqrt(a * b)
        power *= 2.0
        total += power * c * c
        if abs(c) < 1e-17 * a:
            break
    k_first = math.pi / (2.0 * a)
    return k_first, k_first * (1.0 - total)


@numba.njit(cache=True)
def _log_ratio_residual(log_k: float, log_rho: float) -> float:
    """``ln(B/A)(k) - ln(rho)``, the Hertz ratio equation in ``t = ln k``."""
    k = math.exp(log_k)
    first, second = elliptic_integrals(1.0 - k * k)
    return math.log((second / (k * k) - first) / (first - second)) - log_rho


@numba.njit(cache=True)
def axis_ratio_from_curvature_ratio(rho: float) -> float:
    """Minor/major axis ratio ``k`` of the Hertz ellipse for ``rho = B/A >= 1``.

    Solves ``rho = (E/k^2 - K)/(K - E)`` (formulas.md sec. 2.2) by the Illinois
    variant of regula falsi in ``t = ln k`` on the bracket
    ``[-ln rho - 1, -ln(rho)/2]``, which always contains the root
    (``k`` lies between ``1/rho`` and ``rho^(-1/2)``).
    For ``rho - 1 < 1e-9`` the ellipse is a circle to 1e-9 and ``k = 1``.
    """
    if rho - 1.0 < 1e-9:
        return 1.0
    log_rho = math.log(rho)
    lo = -log_rho - 1.0
    hi = -0.5 * log_rho
    f_lo = _log_ratio_residual(lo, log_rho)
    f_hi = _log_ratio_residual(hi, log_rho)
    side = 0
    t = hi
    for _ in range(200):
        t = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
        f_t = _log_ratio_residual(t, log_rho)
        if f_t * f_hi > 0.0:
            hi, f_hi = t, f_t
            if side == -1:
                f_lo *= 0.5
            side = -1
        else:
            lo, f_lo = t, f_t
            if side == 1:
                f_hi *= 0.5
            side = 1
        if abs(hi - lo) < 1e-14 or f_t == 0.0:
            break
    return math.exp(t)


@numba.njit(cache=True)
def hertz_coefficients_kernel(curvature_a: float, curvature_b: float) -> tuple:
    """Hertz ``(m, n, k, K(e))`` for curvature sums ``A, B > 0`` (1/m), ``m >= n``.

    ``m`` belongs to the major semi-axis, which lies along the direction of
    the smaller curvature sum.
    """
    small = min(curvature_a, curvature_b)
    large = max(curvature_a, curvature_b)
    k = axis_ratio_from_curvature_ratio(large / small)
    if k >= 1.0:
        return 1.0, 1.0, 1.0, 0.5 * math.pi
    first, second = elliptic_integrals(1.0 - k * k)
    m = (2.0 * second / (math.pi * k * k)) ** (1.0 / 3.0)
    return m, k * m, k, first


@numba.njit(cache=True)
def hertz_semi_axes(
    normal_force: float,
    curvature_a: float,
    curvature_b: float,
    m: float,
    n: float,
    contact_modulus: float,
) -> tuple:
    """Hertz semi-axes ``(a, b)`` (m) from the coefficients ``m, n`` of the curvatures.

    ``c = (3 N / (4 E* (A + B)))^(1/3)``, the major semi-axis ``m c`` lies along the
    smaller curvature sum, the minor ``n c`` (Johnson, *Contact Mechanics*, 1985,
    sec. 4.2). ``m, n`` (:func:`hertz_coefficients_kernel`) depend on the curvatures
    only, so the compiled engine computes them once per state and calls this inside
    the normal-force fixed point.
    """
    scale = (3.0 * normal_force / (4.0 * contact_modulus * (curvature_a + curvature_b))) ** (
        1.0 / 3.0
    )
    if curvature_a <= curvature_b:
        return m * scale, n * scale
    return n * scale, m * scale


@numba.njit(cache=True)
def hertz_kernel(
    normal_force: float, curvature_a: float, curvature_b: float, contact_modulus: float
) -> tuple:
    """Hertz ellipse for plain floats: returns ``(a, b, p0, approach, m, n)`` in SI.

    ``curvature_a = A`` (rolling direction) and ``curvature_b = B`` (lateral)
    are the *half* sums of principal curvatures (1/m), ``contact_modulus`` is
    ``E*`` (Pa). ``a`` is the semi-axis along the rolling direction. A zero
    normal force gives a zero ellipse. No input checks (see :func:`hertz_contact`).
    """
    m, n, _k, first = hertz_coefficients_kernel(curvature_a, curvature_b)
    if normal_force <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, m, n
    a, b = hertz_semi_axes(normal_force, curvature_a, curvature_b, m, n, contact_modulus)
    minor = min(a, b)
    p0 = 3.0 * normal_force / (2.0 * math.pi * a * b)
    approach = p0 * minor * first / contact_modulus
    return a, b, p0, approach, m, n


# ---------------------------------------------------------------------------
# Public functions with checks
# ---------------------------------------------------------------------------


def hertz_coefficients(theta: float) -> tuple[float, float]:
    """Hertz coefficients ``(m, n)`` for the auxiliary angle ``theta`` (rad).

    ``cos(theta) = |B - A| / (A + B)``; ``theta = pi/2`` is a circle
    (``m = n = 1``). Computed from the complete elliptic integrals
    (formulas.md sec. 2.2), not from the printed table.
    """
    t = _finite("theta", theta, error=ParameterError)
    if not 0.0 < t <= 0.5 * math.pi:
        raise ParameterError("theta", theta, "must be in (0, pi/2] rad")
    cos_t = math.cos(t)
    # A = 1 - cos, B = 1 + cos (any scale): B/A = (1 + cos)/(1 - cos).
    m, n, _k, _first = hertz_coefficients_kernel(1.0 - cos_t, 1.0 + cos_t)
    return float(m), float(n)


def hertz_contact(
    normal_force: float,
    rolling_curvature: float,
    lateral_curvature: float,
    material: Material | None = None,
) -> HertzContact:
    """Hertz contact ellipse, peak pressure and approach.

    Parameters
    ----------
    normal_force
        Normal force N (N), >= 0. Zero (the wheel lifts) raises, because the
        ellipse is degenerate: callers test ``N > 0`` first and treat the
        lifted wheel themselves (the creep models return zero forces for N = 0).
    rolling_curvature
        Sum of the two bodies' principal curvatures along ``t1`` (1/m), e.g.
        ``cos(gamma)/r_wheel + 0`` for a wheel of rolling radius ``r`` at
        contact angle ``gamma`` on a straight rail. Must be > 0.
    lateral_curvature
        Sum of the principal curvatures along ``t2`` (1/m),
        ``1/R_wheel_profile + 1/R_rail_profile`` (a concave wheel tread has a
        negative radius). Must be > 0.
    material
        Elastic material of both bodies (default steel, 210 GPa, 0.3).

    Returns
    -------
    HertzContact
        Semi-axes in m, pressure in Pa, approach in m.

    Raises
    ------
    ContactError
        Negative or NaN normal force, or a curvature sum that is not > 0.
    """
    material = material or Material()
    force = _finite("normal_force", normal_force, error=ContactError)
    if force <= 0.0:
        raise ContactError(
            f"normal_force = {normal_force!r} N: must be > 0 for a Hertz ellipse "
            "(a lifted wheel has no contact)"
        )
    curvature_a, curvature_b = _curvature_sums(rolling_curvature, lateral_curvature)
    a, b, p0, approach, m, n = hertz_kernel(
        force, curvature_a, curvature_b, material.contact_modulus
    )
    return HertzContact(ContactEllipse(a, b), force, p0, approach, m, n)


def hertz_normal_force(
    approach: float,
    rolling_curvature: float,
    lateral_curvature: float,
    material: Material | None = None,
) -> tuple[float, float]:
    """Normal force and contact stiffness from the approach (elastic contact option).

    Hertz: ``delta`` grows as ``N^(2/3)`` at fixed curvatures, so
    ``N = (delta / delta_1)^(3/2)`` with ``delta_1`` the approach under 1 N,
    and ``dN/d(delta) = 1.5 N / delta``.

    Parameters
    ----------
    approach
        Approach (penetration) delta (m). ``<= 0`` means no contact: (0, 0).
    rolling_curvature, lateral_curvature, material
        As in :func:`hertz_contact`.

    Returns
    -------
    (normal_force, stiffness)
        N (N) and ``dN/d(delta)`` (N/m).
    """
    material = material or Material()
    delta = _finite("approach", approach, error=ContactError)
    curvature_a, curvature_b = _curvature_sums(rolling_curvature, lateral_curvature)
    if delta <= 0.0:
        return 0.0, 0.0
    unit = hertz_kernel(1.0, curvature_a, curvature_b, material.contact_modulus)[3]
    force = (delta / unit) ** 1.5
    return float(force), float(1.5 * force / delta)


def _curvature_sums(rolling_curvature: float, lateral_curvature: float) -> tuple[float, float]:
    """Half sums ``A, B`` (1/m) after checking that both curvature sums are > 0."""
    values = []
    for name, value in (
        ("rolling_curvature", rolling_curvature),
        ("lateral_curvature", lateral_curvature),
    ):
        v = _finite(name, value, error=ContactError)
        if v <= 0.0:
            raise ContactError(
                f"{name} = {value!r} 1/m: the relative curvature must be > 0 for an "
                "elliptical (Hertz) contact (conformal or concave contact is not Hertzian)"
            )
        values.append(0.5 * v)
    return values[0], values[1]


def _finite(name: str, value: float, error: type = ParameterError) -> float:
    """``float(value)`` or raise ``error`` naming ``name`` for non-numbers and NaN/inf."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = float("nan")
        bad = True
    else:
        bad = not math.isfinite(v)
    if bad:
        if error is ParameterError:
            raise ParameterError(name, value, "must be a finite number")
        raise error(f"{name} = {value!r}: must be a finite number")
    return v
