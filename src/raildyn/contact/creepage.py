"""Creepages (longitudinal, lateral, spin) from the motion of wheel and rail at a contact.

Contact frame
    ``t1``: rolling direction, the track's ``x`` axis projected on the tangent
    plane; ``n``: contact normal, from the rail into the wheel; ``t2 = n x t1``
    (to the track's left for both wheels). The ellipse's ``a`` lies along
    ``t1``, ``b`` along ``t2``.

Sign (raildyn's convention, minus the wheel's slip)
    ``xi = (v_rail - v_wheel) . t / V_ref`` for the material points of rail
    and wheel at the contact. Traction (``omega r > V``) gives ``xi_x > 0``,
    a locked wheel ``xi_x = -1``, a wheelset moving left ``xi_y < 0``. The
    creep force *on the wheel* points along the creepage.

Spin creepage (1/m), ``phi = (omega_rail - omega_wheel) . n / V_ref``
    Derivation of the sign. Relative to the rail, the rail's material point
    at ``x t1 + y t2`` in the patch moves with
    ``v_rel(x, y) = v_rel(0) + (omega_rail - omega_wheel) x (x t1 + y t2)``;
    with ``omega_n = (omega_rail - omega_wheel) . n`` and ``n x t1 = t2``,
    ``n x t2 = -t1`` the in-plane part is ``omega_n (x t2 - y t1)``, so the
    rigid creepage field is ``(xi_x - phi y, xi_y + phi x)``. Material enters
    the patch at its leading edge ``x = +a`` (forward rolling) and the
    elastic displacement in the adhesion zone accumulates the creepage from
    there: ``u_y(x) = xi_y (a - x) + phi (a^2 - x^2) / 2`` (simplified
    theory, ``p = u / L``). Both terms are positive for positive creepages, so
    the lateral force on the wheel is ``Fy = G c^2 C22 xi_y + G c^3 C23 phi``
    with ``C23 > 0``, and the moment ``Mz = int (x p_y - y p_x)`` has the
    ``xi_y`` coupling ``-G c^3 C23 xi_y``. This is Kalker's law
    (``F = -C xi_K``, formulas.md sec. 2.1) with every creepage negated:
    Kalker's creepages are the wheel's slip, raildyn's are minus it. On a
    coned wheel (contact angle ``gamma``, rolling radius ``r``) the left
    wheel has ``phi = +sin(gamma)/r``, the right ``-sin(gamma)/r``.

Reference speed and regularisation
    ``V_ref = max(|(v_rail - v_c) . t1|, |(v_wheel - v_c) . t1|, v_min)``:
    the larger of the speeds with which the rail's and the wheel's material
    travel through the contact (``v_c`` = velocity of the contact point). A
    locked wheel at 20 m/s has ``xi_x = -20/20 = -1`` exactly; a wheel spinning
    at standstill ``xi_x = +1``; at standstill ``V_ref = v_min`` and the
    creepages are (velocity difference)/``v_min``, zero when nothing moves.
    Near pure rolling ``max`` switches branches where both speeds are equal,
    and there ``xi_x`` is continuously differentiable (both branches have
    slope ``1/V``). The rolling direction is assumed forward (``+t1``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from raildyn.errors import ContactError

MINIMUM_REFERENCE_SPEED = 0.01
"""Default ``v_min`` (m/s) of the reference speed: below it creepages become
velocity differences over ``v_min`` (a stiff viscous regularisation)."""


@dataclass(frozen=True)
class Creepage:
    """Creepages in the contact frame (raildyn's sign convention, see module docstring).

    Attributes
    ----------
    longitudinal
        ``xi_x`` along ``t1`` (-).
    lateral
        ``xi_y`` along ``t2`` (-).
    spin
        ``phi`` about ``n`` (1/m).
    """

    longitudinal: float = 0.0
    lateral: float = 0.0
    spin: float = 0.0

    def __post_init__(self) -> None:
        for name in ("longitudinal", "lateral", "spin"):
            value = getattr(self, name)
            try:
                v = float(value)
            except (TypeError, ValueError):
                raise ContactError(f"creepage.{name} = {value!r}: must be a number") from None
            if not math.isfinite(v):
                raise ContactError(f"creepage.{name} = {value!r}: must be finite (not NaN/inf)")


@dataclass(frozen=True)
class ContactFrame:
    """Orthonormal contact frame ``(t1, t2, n)`` as 3-vectors in the track frame."""

    t1: np.ndarray
    t2: np.ndarray
    n: np.ndarray


def contact_frame(normal: np.ndarray) -> ContactFrame:
    """Contact frame from the contact normal (pointing from the rail into the wheel).

    ``t1`` is the track ``x`` axis projected on the tangent plane and
    normalised, ``t2 = n x t1``.
    """
    n = np.asarray(normal, dtype=float)
    norm = float(np.linalg.norm(n))
    if not math.isfinite(norm) or norm == 0.0:
        raise ContactError(f"contact normal = {normal!r}: must be a finite non-zero vector")
    n = n / norm
    x_axis = np.array([1.0, 0.0, 0.0])
    t1 = x_axis - n[0] * n
    t1_norm = float(np.linalg.norm(t1))
    if t1_norm < 1e-9:
        raise ContactError(f"contact normal = {normal!r}: parallel to the track x axis")
    t1 = t1 / t1_norm
    return ContactFrame(t1=t1, t2=np.cross(n, t1), n=n)


@numba.njit(cache=True)
def creepage_kernel(
    t1: np.ndarray,
    t2: np.ndarray,
    n: np.ndarray,
    wheel_velocity: np.ndarray,
    wheel_angular_velocity: np.ndarray,
    rail_velocity: np.ndarray,
    rail_angular_velocity: np.ndarray,
    contact_velocity: np.ndarray,
    minimum_speed: float,
) -> tuple:
    """``(xi_x, xi_y, phi, V_ref)`` for 3-vectors in the track frame (no checks).

    ``wheel_velocity`` / ``rail_velocity`` are the velocities (m/s) of the
    bodies' *material points* at the contact, ``contact_velocity`` that of the
    contact point itself; angular velocities in rad/s.
    """
    relative = rail_velocity - wheel_velocity
    rail_speed = abs(np.dot(rail_velocity - contact_velocity, t1))
    wheel_speed = abs(np.dot(wheel_velocity - contact_velocity, t1))
    reference = max(rail_speed, wheel_speed, minimum_speed)
    xi_x = np.dot(relative, t1) / reference
    xi_y = np.dot(relative, t2) / reference
    phi = np.dot(rail_angular_velocity - wheel_angular_velocity, n) / reference
    return xi_x, xi_y, phi, reference


def creepages(
    frame: ContactFrame,
    wheel_velocity: np.ndarray,
    wheel_angular_velocity: np.ndarray,
    contact_velocity: np.ndarray,
    rail_velocity: np.ndarray | None = None,
    rail_angular_velocity: np.ndarray | None = None,
    minimum_speed: float = MINIMUM_REFERENCE_SPEED,
) -> tuple[Creepage, float]:
    """Creepages at a contact from the bodies' velocities (raildyn's sign convention).

    Parameters
    ----------
    frame
        Contact frame (:func:`contact_frame`).
    wheel_velocity
        Velocity (m/s, track frame) of the wheel's material point at the contact,
        ``v_centre + omega x (r_contact - r_centre)``.
    wheel_angular_velocity
        Wheel angular velocity (rad/s, track frame).
    contact_velocity
        Velocity (m/s) of the contact point itself (for a wheelset it is close
        to the velocity of the wheelset centre).
    rail_velocity, rail_angular_velocity
        Rail's material point velocity and angular velocity (default: fixed rail).
    minimum_speed
        ``v_min`` (m/s) of the reference speed (module docstring).

    Returns
    -------
    (Creepage, reference_speed)
        The creepages and ``V_ref`` (m/s); the slip velocity is ``V_ref`` times
        the creepage.
    """
    vectors = {
        "wheel_velocity": wheel_velocity,
        "wheel_angular_velocity": wheel_angular_velocity,
        "contact_velocity": contact_velocity,
        "rail_velocity": np.zeros(3) if rail_velocity is None else rail_velocity,
        "rail_angular_velocity": (
            np.zeros(3) if rail_angular_velocity is None else rail_angular_velocity
        ),
    }
    arrays = {}
    for name, value in vectors.items():
        array = np.asarray(value, dtype=float)
        if array.shape != (3,) or not np.all(np.isfinite(array)):
            raise ContactError(f"{name} = {value!r}: must be a finite 3-vector (m/s or rad/s)")
        arrays[name] = array
    if not (math.isfinite(minimum_speed) and minimum_speed > 0.0):
        raise ContactError(f"minimum_speed = {minimum_speed!r}: must be > 0 m/s")
    xi_x, xi_y, phi, reference = creepage_kernel(
        frame.t1,
        frame.t2,
        frame.n,
        arrays["wheel_velocity"],
        arrays["wheel_angular_velocity"],
        arrays["rail_velocity"],
        arrays["rail_angular_velocity"],
        arrays["contact_velocity"],
        float(minimum_speed),
    )
    return Creepage(float(xi_x), float(xi_y), float(phi)), float(reference)
