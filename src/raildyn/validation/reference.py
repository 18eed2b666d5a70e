"""The reference thesis's published numbers (RBD program, with VAMPIRE), by quantity name.

Source: :data:`REFERENCE_SOURCE`, the thesis's chapter 4 ("Dynamics of a wheelset
within a bogie frame"): its RBD program's results and their comparison with VAMPIRE.
``None`` where the text gives no value. Units SI (m, s, Hz, rad/s, m/s^2, N m).
"""

from __future__ import annotations

from dataclasses import dataclass

REFERENCE_SOURCE = (
    'the PhD thesis whose chapter 4, "Dynamics of a wheelset within a bogie frame", '
    "describes the Rail Bogie Dynamics (RBD) program (inertial reference frame, MATLAB) and "
    "validates it against the commercial code VAMPIRE (Evans, 1999): a narrow-gauge "
    "(1067 mm) wheelset in a bogie frame on Queensland Rail profiles"
)
"""How the report cites the published source of the reference values."""


@dataclass(frozen=True)
class Published:
    """A quantity's unit, the thesis's RBD and VAMPIRE values, and where they come from."""

    unit: str
    rbd: float | None
    vampire: float | None
    source: str


#: The thesis's published values, by quantity name.
PUBLISHED: dict[str, Published] = {
    "conicity": Published("-", 0.054, 0.049, "equivalent conicity from the Klingel wavelength"),
    "wavelength_15ms_m": Published("m", 13.25, 14.0, "15 m/s after a lateral disturbance"),
    "frequency_15ms_hz": Published("Hz", 1.13, 1.07, "15 m/s after a lateral disturbance"),
    "damping_ratio_15ms": Published("-", None, None, "damped hunting, no number given"),
    "frame_phase_lag_15ms_deg": Published("deg", 180.0, None, "frame lags by about 180 deg"),
    "frequency_25ms_hz": Published("Hz", 1.89, 1.79, "25 m/s: stable, less damped"),
    "damping_ratio_25ms": Published("-", None, None, "less damped than at 15 m/s"),
    "growth_rate_30ms_per_s": Published("1/s", None, None, "30 m/s: unstable (no number)"),
    "critical_speed_bisection_ms": Published("m/s", 27.0, 27.0, "critical speed about 27 m/s"),
    "critical_speed_ramp_ms": Published(
        "m/s", 27.0, None, "braking from 32 m/s: hunting grows until about 27 m/s, then decays"
    ),
    "critical_speed_linear_ms": Published("m/s", None, None, "no linear analysis in the thesis"),
    "hunting_frequency_linear_15ms_hz": Published("Hz", None, None, "no linear analysis"),
    "traction_acceleration_ms2": Published(
        "m/s^2", 1.0, None, "5000 N m: 10 to 25 m/s in about 15 s, about 1 m/s^2"
    ),
    "spin_speed_25ms_rads": Published("rad/s", 58.0, None, "wheelset spin at 25 m/s"),
    "braking_slip_distance_m": Published(
        "m", 0.10, None, "braking 21-31 s: 199.65 m travelled, 199.55 m rolled"
    ),
    "lock_time_mu03_s": Published("s", 1.0, None, "25 kN m brake step, friction 0.3"),
    "lock_time_mu01_s": Published("s", 0.5, None, "friction 0.1: locks in under 0.5 s"),
    "adhesion_brake_torque_nm": Published("N m", 14.0e3, None, "adhesion allows about 14 kN m"),
    "klingel_wavelength_m": Published("m", None, None, "cross-check from the conicity"),
    "rigid_rolling_acceleration_ms2": Published(
        "m/s^2", 1.05, None, "thesis's estimate without the axle's spin inertia"
    ),
    "rigid_lock_time_mu03_s": Published("s", None, None, "cross-check: rigid wheel"),
    "rigid_lock_time_mu01_s": Published("s", None, None, "cross-check: rigid wheel"),
    "kinematic_spin_speed_25ms_rads": Published("rad/s", None, None, "V / r0"),
    "hunting_turn_braking_ms": Published(
        "m/s", 27.0, None, "braking from 32 m/s at 2.5 s: hunting grows until about 27 m/s"
    ),
    "hunting_turn_traction_ms": Published(
        "m/s", 27.5, None, "traction from 20 m/s at 2.5 s: stable to about 27, unstable at 28"
    ),
    "speed_at_lock_mu03_ms": Published("m/s", None, None, "still over 20 m/s at the lock"),
    "skid_lateral_frequency_mu03_small_kink_hz": Published(
        "Hz", None, None, "lateral motion unstable with a very low frequency (no number)"
    ),
    "skid_lateral_frequency_mu01_small_kink_hz": Published(
        "Hz", None, None, "friction 0.1: lateral displacement grows without oscillating"
    ),
}

#: The names validation.json must contain (the issue's list).
REQUIRED = (
    "wavelength_15ms_m",
    "frequency_15ms_hz",
    "frequency_25ms_hz",
    "critical_speed_bisection_ms",
    "critical_speed_ramp_ms",
    "critical_speed_linear_ms",
    "traction_acceleration_ms2",
    "spin_speed_25ms_rads",
    "braking_slip_distance_m",
    "lock_time_mu03_s",
    "lock_time_mu01_s",
    "conicity",
)
