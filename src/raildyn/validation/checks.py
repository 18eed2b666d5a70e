"""Physical cross-checks of the validation: closed forms the simulated numbers must meet.

* Klingel's kinematic wavelength ``2 pi sqrt(r0 l0 / lambda)`` from the measured
  conicity (Klingel 1883; :func:`raildyn.contact.characteristics.klingel_wavelength`);
* rigid rolling under an axle torque, the axle's spin inertia counted:
  ``a = T / r0 / (M + I_y / r0^2)`` (5000 / 0.425 / (11200 + 112 / 0.425^2) = 0.995 m/s^2);
* the adhesion-limited brake torque ``mu N r0`` with ``N`` the total weight on the
  two wheels (0.3 x 11200 x 9.81 x 0.425 = 14.0 kN m);
* the lock time of a rigid wheel braked by ``T`` against the saturated creep
  force: ``I_y omega_dot = -(T - mu N r0)`` from ``omega0 = V / r0``, so
  ``t = I_y omega0 / (T - mu N r0)`` (the vehicle's deceleration changes ``omega0``
  by nothing: the wheel's speed drops to zero long before the vehicle slows).
"""

from __future__ import annotations

from raildyn.contact.characteristics import klingel_wavelength
from raildyn.conventions import GRAVITY
from raildyn.errors import ParameterError, require_positive
from raildyn.scenarios.summaries import rigid_rolling_acceleration

__all__ = [
    "adhesion_brake_torque",
    "klingel_wavelength",
    "rigid_lock_time",
    "rigid_rolling_acceleration",
]


def adhesion_brake_torque(friction: float, total_mass: float, rolling_radius: float) -> float:
    """Largest brake torque (N m) the two contacts can react: ``mu M g r0``."""
    mu = require_positive("friction", friction)
    m = require_positive("total_mass", total_mass)
    r = require_positive("rolling_radius", rolling_radius)
    return mu * m * GRAVITY * r


def rigid_lock_time(
    brake_torque: float,
    friction: float,
    total_mass: float,
    rolling_radius: float,
    spin_inertia: float,
    speed: float,
) -> float:
    """Time (s) for a rigid wheel at ``speed`` (m/s) to stop spinning under ``brake_torque``.

    ``t = I_y (V / r0) / (T - mu M g r0)``; raises if the torque does not exceed
    the adhesion limit (the wheel then never locks).
    """
    torque = require_positive("brake_torque", brake_torque)
    limit = adhesion_brake_torque(friction, total_mass, rolling_radius)
    if torque <= limit:
        raise ParameterError(
            "brake_torque", brake_torque, f"must exceed the adhesion limit {limit:.4g} N m"
        )
    inertia = require_positive("spin_inertia", spin_inertia)
    omega = require_positive("speed", speed) / rolling_radius
    return inertia * omega / (torque - limit)
