"""The runs of the validation case ``flange`` (through flange contact, issue 11).

The reference wheelset in its bogie frame with the elastic flange contact
(:mod:`raildyn.railway.flange_contact`):

* **limit cycle** at 30 m/s after the reference 5 mm kink: the hunting grows into the
  flanges and is bounded there; the lateral amplitude of the wheelset relative to the
  track over the last 2 s;
* **nonlinear critical speed**: from that limit cycle, a constant brake torque
  decelerates the vehicle; the speed at which the oscillation falls below 90 % of its
  flange-bounded amplitude (:func:`raildyn.validation.flange.limit_cycle_end`) is where
  the limit cycle ceases to exist (an upper estimate: the decay lags the ramp);
* **skid**: heavy braking after the reference kink at friction 0.1 and 0.3; the locked
  wheelset skids on through flange contact (the run used to stop there);
* **flange climbing**: the wheelset held at an angle of attack (its axle locked at a yaw
  ``alpha``), rolling slowly, pushed laterally by a force that grows linearly (applied
  at rail height, so that it does not roll the wheelset over); the run stops at the wheel
  lift event (the flanging wheel's tread unloads). ``Y/Q`` of that wheel at the lift
  against Nadal's limit ``(tan d - mu) / (1 + mu tan d)`` at the flange angle ``d``, with
  ``mu`` the nominal friction. With FASTSIM (friction saturating at ``mu``) the flange
  contact uses nearly all of it; with Polach, whose friction falls with the slip speed,
  it uses about 0.19 of 0.3 and the wheel lifts at Nadal's value for that (also
  returned: ``friction_used = F_y / N`` at the lift and ``nadal`` for it).
"""

from __future__ import annotations

import math

import numpy as np

SPEED = 30.0
"""Speed (m/s) of the limit-cycle run, above the linear critical speed (22.6 m/s)."""
CLIMB_SPEED = 2.0
"""Forward speed (m/s) of the flange-climbing run: slow, so that the wheelset, steered
by its angle of attack, reaches the flange gently (``V alpha`` = 4 cm/s)."""
CLIMB_ANGLE_OF_ATTACK = 0.02
"""Yaw (rad) at which the climbing run holds the wheelset axle (20 mrad)."""
CLIMB_FORCE = 150e3
"""Lateral force (N) on the wheelset at the end of the climbing run's ramp."""
CLIMB_RAMP = 4.0
"""Duration (s) of the climbing run's linear force ramp."""


METHOD = "auto"
"""Integrator of the limit-cycle, ramp and skid runs (:func:`raildyn.simulate`, rtol
1e-6): LIEX4 in the compiled step loop, the figures of DOP853 to the integration
tolerance at a third of its CPU time (docs/validation.md, "Timing")."""


def _model(**changes):
    from raildyn.railway.vehicles import wheelset_in_bogie

    return wheelset_in_bogie(flange_contact=True, **changes)


def limit_cycle(t_end: float, output_interval: float):
    """The 30 m/s run after the reference kink with flange contact (results)."""
    from raildyn.scenarios import ConstantSpeed, reference_disturbance
    from raildyn.simulation import simulate

    scenario = ConstantSpeed(SPEED, reference_disturbance())
    return simulate(_model(), scenario, t_end, output_interval=output_interval, method=METHOD)


def amplitude(results, window: float = 2.0) -> float:
    """Half the peak-to-peak lateral displacement to the track (m) over the last ``window``."""
    t = results.time
    lateral = results.series("wheelset_lateral_displacement_to_track")
    last = t >= t[-1] - window
    return float(0.5 * (lateral[last].max() - lateral[last].min()))


def skid(friction: float, t_end: float, output_interval: float):
    """Heavy braking (25 kN m at 2 s from 25 m/s) after the reference kink, with flange
    contact: the wheel locks and the skidding wheelset runs on through flange contact."""
    from raildyn.scenarios import HeavyBraking, reference_disturbance
    from raildyn.simulation import simulate

    scenario = HeavyBraking(friction=friction, disturbance=reference_disturbance())
    return simulate(_model(), scenario, t_end, output_interval=output_interval, method=METHOD)


def ramp_down(hold: float, deceleration: float, final_speed: float, output_interval: float):
    """From the 30 m/s limit cycle (``hold`` s), a brake torque for ``deceleration``."""
    from raildyn.scenarios import TorqueSequence, reference_disturbance
    from raildyn.simulation import simulate

    model = _model()
    p = model.parameters
    radius = model.wheelset_profiles.nominal_radius
    inertia_y = float(np.asarray(p.wheelset.inertia_tensor)[1, 1])
    mass = p.wheelset.mass + p.bogie_frame.mass + inertia_y / radius**2
    torque = deceleration * radius * mass
    points = [(0.0, 0.0), (hold, 0.0), (hold + 0.01, -torque)]
    scenario = TorqueSequence(SPEED, points, disturbance=reference_disturbance())
    t_end = hold + (SPEED - final_speed) / deceleration
    return simulate(model, scenario, t_end, output_interval=output_interval, method=METHOD), hold


def limit_cycle_end(time, speed, lateral, hold: float, fraction: float = 0.9):
    """Speed (m/s) at which a decelerating run leaves its flange-bounded limit cycle.

    The peaks of ``lateral`` (:func:`raildyn.results.metrics.oscillation_peaks`) during
    the ``hold`` (s) at constant speed give the limit-cycle amplitude; the answer is the
    speed, interpolated at the peak times, of the first later peak below ``fraction`` of
    it (``None`` if the amplitude never falls that low). Also returns that amplitude (m).
    """
    from raildyn.results.metrics import oscillation_peaks

    peaks = oscillation_peaks(time, lateral)
    values = np.abs(np.asarray(peaks.values))
    times = np.asarray(peaks.times)
    before = (times > 0.5 * hold) & (times <= hold)
    plateau = float(np.median(values[before])) if before.any() else float(values.max())
    below = np.nonzero((times > hold) & (values < fraction * plateau))[0]
    if below.size == 0:
        return None, plateau
    return float(np.interp(times[below[0]], time, speed)), plateau


def _yawed_state(model, alpha):
    """The rolling state with the wheelset turned by ``alpha`` (rad) about z, spinning
    about its new axle direction (then projected onto the constraints)."""
    from raildyn.multibody.rotations import (
        from_rotation_sequence,
        g_matrix,
        rotation_matrix,
        to_rotation_sequence,
    )

    system = model.system
    y0 = model.initial_state(CLIMB_SPEED)
    q, s, qd, sd = (part.copy() for part in system.unpack(y0))
    w = model.coordinates("wheelset")
    theta0, theta_dot0 = q[w.start + 3 : w.stop].copy(), qd[w.start + 3 : w.stop].copy()
    spin = float((2.0 * g_matrix(theta0) @ theta_dot0) @ rotation_matrix(theta0)[:, 1])
    yaw, pitch, roll = to_rotation_sequence(theta0)
    theta = from_rotation_sequence(yaw + alpha, pitch, roll)
    q[w.start + 3 : w.stop] = theta
    qd[w.start + 3 : w.stop] = 0.5 * g_matrix(theta).T @ (spin * rotation_matrix(theta)[:, 1])
    return q, s, qd, sd


def flange_climb(alpha: float = CLIMB_ANGLE_OF_ATTACK, force: float = CLIMB_FORCE,
                 ramp: float = CLIMB_RAMP, creep_model: str = "polach") -> dict:  # fmt: skip
    """The flange-climbing run of the module docstring; its figures at wheel lift."""
    from raildyn.integrate.projection import project_positions, project_velocities
    from raildyn.integrate.solver import simulate as integrate
    from raildyn.multibody.constraints import RotationLock
    from raildyn.multibody.forces import PointForce
    from raildyn.railway.derailment import WHEEL_LIFT_EVENT, wheel_lift_check
    from raildyn.railway.penetration import penetration_check
    from raildyn.railway.vehicles.wheelset_in_bogie import AXES

    model = _model(constant_speed=CLIMB_SPEED, creep_model=creep_model)
    system = model.system
    wheelset = model.bodies["wheelset"]
    q, s, qd, sd = _yawed_state(model, alpha)
    height = model.wheelset_profiles.nominal_radius

    def lateral(t):
        return [0.0, force * min(t / ramp, 1.0), 0.0]

    def moment(t):  # the lateral force moved from the centre down to rail height
        return [height * force * min(t / ramp, 1.0), 0.0, 0.0]

    axis = [math.cos(alpha), math.sin(alpha), 0.0]
    system.add_constraint(RotationLock(wheelset, AXES["y"], axis, name="wheelset.yaw_lock"))
    system.add_force(PointForce(wheelset, [0.0, 0.0, 0.0], lateral, moment, name="push"))
    system.finalize()
    q, s, _ = project_positions(system, q, s, 0.0, tolerance=1e-12)
    w = model.coordinates("wheelset")
    qd, sd = project_velocities(system, q, s, qd, sd, 0.0, fixed=[w.start])
    lift = wheel_lift_check(system)
    events = [lift.event, penetration_check(system).event]
    run = integrate(system, system.pack(q, s, qd, sd), ramp, method="DOP853", rtol=1e-7,
                    atol=1e-10, output_interval=0.05, events=events)  # fmt: skip
    lifted = run.status == "event" and run.events[-1][0] == WHEEL_LIFT_EVENT
    t, y = run.t[-1], run.y[-1]
    normal = lift.normal_forces(t, y)
    wheel = int(np.argmin(normal))
    lateral_force, vertical_force = lift.wheel_forces(t, y)[wheel]
    flange = system.evaluator.elastic_outputs(t, y)
    angle = float(flange["contact_angle"][wheel])
    used = float(flange["fy"][wheel] / flange["normal_force"][wheel])
    nominal = float(model.parameters.friction)
    return {
        "lifted": lifted, "time": float(t), "wheel": model.contacts[wheel].contact.side.label,
        "y_over_q": lateral_force / vertical_force, "flange_angle": angle, "friction_used": used,
        "friction": nominal, "nadal": (math.tan(angle) - used) / (1.0 + used * math.tan(angle)),
        "nadal_nominal": (math.tan(angle) - nominal) / (1.0 + nominal * math.tan(angle)),
        "alpha": alpha, "speed": CLIMB_SPEED, "events": run.events, "force_rate": force / ramp,
    }  # fmt: skip
