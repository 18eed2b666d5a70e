"""The Manchester coach on its own S1002 / UIC60 wheels through curves, flange contact on.

Issue 10's reference curve runs of the coach (:func:`raildyn.vehicle.library.manchester_coach`,
S1002 wheels on UIC60 1:40 rails, standard gauge) built with ``flange_contact=True``
(:mod:`raildyn.railway.flange_contact`: constrained tread points, elastic flange points
found by a search in the track's cross-section at each wheelset, contact-point jumps
handled as events, :mod:`raildyn.railway.contact_jumps`), on a left-hand curve of
constant radius, cant and gauge widening, coasting (no torque) from the straight static
equilibrium laid onto the curve (:meth:`raildyn.vehicle.build.Vehicle.curving_state`):

* :data:`LARGE_CURVE`: ``R = 1500 m``, cant 150 mm, at the balance speed
  ``V_b = sqrt(g R tan(phi))`` (``sin(phi) = h / s``, ``s = 1.5 m``) and 20 % above it;
* :data:`TIGHT_CURVE`: ``R = 250 m``, cant 50 mm, gauge widening 10 mm, at 12 m/s,
  entered over a 40 m transition, which puts the leading wheelset of each bogie against
  the outer (right) rail (``raildyn validate --case coach_tight_curve``, keys
  ``coach_tight_curve_*``: :func:`tight_curve_quantities`). It used to stop at 1.16 s
  in the transition with a contact-jump error: the jump check's merged-depth margin
  compared the search's geometry with the constraint's, which differ by about 1 um in
  a cant ramp and at a flange root with a normal offset
  (:mod:`raildyn.railway.contact_jumps`, ``docs/flange_contact.md``).

Per wheelset the forces of the rails on it, in the track frame at its station, tread
(the constraint's multipliers and creep forces) and flange (the elastic element) summed
per wheel: ``Y`` (towards the track centre positive: ``-sigma`` times the lateral
component), ``Q`` (up), ``Y/Q``, the flange normal force and contact angle, Nadal's limit
at that angle, the sum of ``Y`` per axle (along the track's lateral axis) against
Prud'homme's limit, and the angle of attack (positive when the wheelset points towards
the outer rail: the flange of the leading outer wheel runs into the rail). The physics
checked (:func:`curve_run`): the vehicle's total lateral force in the track plane
against ``m (V^2 / R cos(phi) - g sin(phi))``
(:func:`raildyn.vehicle.curving.unbalanced_lateral_force`), zero at the balance speed
within the creep forces of curving; in the tight curve the leading outer wheel in flange
contact with a positive angle of attack and ``Y/Q`` below Nadal's limit, ``|sum Y|``
below Prud'homme's, and the leading wheelsets' angle of attack against a rigid bogie's
geometric bounds, ``a / R`` on the chord and ``2 a / R`` with the trailing wheelset
radial (:data:`SEMI_WHEELBASE`; the primary yaw stiffness, 62.8 MN m/rad per wheelset,
makes the bogie nearly rigid).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from raildyn.conventions import GRAVITY

CANT_BASE = 1.5
"""Distance (m) between the running points at standard gauge."""


@dataclass(frozen=True)
class CurveRun:
    """A coach curve run: ``radius`` (m), ``cant`` (m), ``widening`` (m), ``speed`` (m/s,
    or ``None``: ``speed_ratio`` times the balance speed), ``duration`` (s), the forces
    averaged over the last ``average`` (s). ``transition`` (m): 0 starts the coach on the
    curve (the straight equilibrium laid onto it); a length starts it on a tangent
    :data:`LEAD_IN` m before a clothoid of that length into the curve."""

    name: str
    radius: float
    cant: float
    widening: float = 0.0
    speed: float | None = None
    speed_ratio: float = 1.0
    duration: float = 4.0
    average: float = 1.0
    transition: float = 0.0

    @property
    def cant_angle(self) -> float:
        return float(np.arcsin(self.cant / CANT_BASE))

    @property
    def balance_speed(self) -> float:
        """``sqrt(g R tan(phi))`` (m/s)."""
        return float(np.sqrt(GRAVITY * self.radius * np.tan(self.cant_angle)))

    @property
    def run_speed(self) -> float:
        return self.speed if self.speed is not None else self.speed_ratio * self.balance_speed


LARGE_CURVE = CurveRun("large", 1500.0, 0.150)
"""The large-radius canted curve at its balance speed (38.4 m/s)."""
LARGE_CURVE_FAST = CurveRun("large_fast", 1500.0, 0.150, speed_ratio=1.2)
"""The same curve at 1.2 times the balance speed."""
TIGHT_CURVE = CurveRun(
    "tight", 250.0, 0.050, widening=0.010, speed=12.0, duration=9.0, transition=40.0
)
"""The tight curve at low speed (balance speed 9.05 m/s), entered over a 40 m transition
(laid straight onto it, the coach meets a 250 m curve at once: its leading wheelset
strikes the outer rail with 110 kN and the inner wheel lifts within 0.1 s)."""
START = 30.0
"""Station (m) of the coach's centre at the start."""
LEAD_IN = 5.0
"""Distance (m) of the leading wheelset before the transition at the start."""
FRONT = 10.78
"""Distance (m) of the coach's leading wheelset ahead of its centre."""
SEMI_WHEELBASE = 1.28
"""The coach bogie's semi-wheelbase ``a`` (m): a rigid bogie's leading wheelset meets a
curve of radius ``R`` at ``a / R`` on the chord, ``2 a / R`` with its trailing wheelset
radial (free curving)."""


def _geometry(run: CurveRun):
    from raildyn.track import Curve, Tangent, TrackGeometry, Transition

    length = START + 40.0 + run.run_speed * run.duration + 50.0
    curve = Curve(length, run.radius, "left", cant=run.cant, gauge_widening=run.widening)
    if run.transition <= 0.0:
        return TrackGeometry((curve,), cant_base=CANT_BASE)
    lead = Tangent(START + FRONT + LEAD_IN)
    return TrackGeometry((lead, Transition(run.transition), curve), cant_base=CANT_BASE)


def coach_on_curve(run: CurveRun):
    """The coach with flange contact on the curve of ``run``."""
    from raildyn.vehicle import build_vehicle, manchester_coach

    return build_vehicle(
        manchester_coach(), geometry=_geometry(run), start=START, flange_contact=True
    )


def simulate_with_jumps(vehicle, speed: float, duration: float, output_interval: float = 0.05):
    """``(t, y, jumps, status, cpu_s)``: the run of ``vehicle`` from its rolling state at
    ``speed`` (m/s), with the events of :func:`raildyn.simulate` (penetration, wheel
    lift, contact jumps and load transfers re-seeded and gone on from). Raw states, for
    the force sums."""
    from raildyn.integrate.solver import simulate as integrate
    from raildyn.railway.contact_jumps import contact_jump_check
    from raildyn.railway.derailment import wheel_lift_check
    from raildyn.railway.penetration import penetration_check
    from raildyn.simulation import _initial_multipliers, _is_last_event, _jump, _Run, _transfer

    system = vehicle.system
    y0 = vehicle.initial_state(speed)
    jumps = contact_jump_check(system)
    lift = wheel_lift_check(system)
    checks = [penetration_check(system), lift, jumps]
    events = [c.event for c in checks if c is not None]
    run = _Run(0.0, y0, _initial_multipliers(system, y0))
    status = "completed"
    clock = time.process_time()
    while run.last[0] < duration - 1e-9:
        t, y = run.last
        chunk = integrate(
            system, y, duration, t0=t, output_interval=output_interval, events=events,
            first_step=run.step, method="DOP853", rtol=1e-6, atol=1e-9,
        )  # fmt: skip
        run.add(chunk)
        if chunk.status == "event" and _is_last_event(jumps, chunk):
            error = _jump(jumps, run)
            if error is None:
                continue
            status = f"failed: {error}"
        elif chunk.status == "event" and _is_last_event(lift, chunk):
            error = _transfer(jumps, lift, run)  # a load transfer onto a tread point
            if error is None:
                continue
            status = f"failed: {error}"
        elif chunk.status != "completed":
            status = f"{chunk.status}: {chunk.events}"
        break
    t, y, _ = run.arrays()
    n_jumps = 0 if jumps is None else len(jumps.jumps)
    return t, y, n_jumps, status, time.process_time() - clock


def wheelset_forces(vehicle, t: float, y) -> dict[str, np.ndarray]:
    """Per wheelset and wheel (right, left) at one state (module docstring, SI units).

    ``"Y", "Q"`` (n_wheelsets, 2) and ``"flange_N", "flange_angle"`` (n_wheelsets, 2);
    ``"Y_axle"`` (n_wheelsets,): the rails' force on the wheelset along the track's
    lateral axis (left positive); ``"attack"`` (rad, positive towards the outer rail of
    the left-hand curve) and ``"shift"`` (m) in the track frame.
    """
    from raildyn.vehicle.curving import wheelset_track_states

    system = vehicle.system
    geometry = vehicle.geometry
    y = np.asarray(y, dtype=float)
    q, s, qd, _ = system.unpack(y)
    tread = system.evaluator.contact_outputs(t, y)
    flange = system.evaluator.elastic_outputs(t, y)
    states = wheelset_track_states(vehicle, y)
    n = len(vehicle.wheelsets)
    out = {k: np.zeros((n, 2)) for k in ("Y", "Q", "flange_N", "flange_angle")}
    out["Y_axle"] = np.zeros(n)
    for k, contact in enumerate(vehicle.contacts):
        i = vehicle.wheelsets.index(contact.bodies[0].name)
        sigma = contact.contact.wheel.sigma
        side = 0 if sigma < 0 else 1
        rotation = geometry.frame(states["station"][i]).rotation
        kin = contact.kinematics(*vehicle._local(contact, q, s, qd))
        total = tread["normal_force"][k] * np.asarray(kin.normal)
        total = total + tread["fx"][k] * kin.longitudinal + tread["fy"][k] * kin.lateral
        lateral, vertical = total @ rotation[:, 1], total @ rotation[:, 2]
        # the element's rows follow the contacts' order, one point a wheel
        lateral += flange["force_y"][k]
        vertical += flange["force_z"][k]
        out["Y"][i, side] = -sigma * lateral
        out["Q"][i, side] = vertical
        out["flange_N"][i, side] = flange["normal_force"][k]
        out["flange_angle"][i, side] = flange["contact_angle"][k]
        out["Y_axle"][i] += lateral
    out["attack"] = -states["attack"]  # a left-hand curve: the outer rail on the right
    out["shift"] = states["shift"]
    return out


def curve_run(run: CurveRun, output_interval: float = 0.05) -> dict:
    """The coach through ``run``: the forces of :func:`wheelset_forces` averaged over the
    last ``run.average`` s, their extremes there, and the totals (module docstring)."""
    vehicle = coach_on_curve(run)
    simulated = simulate_with_jumps(vehicle, run.run_speed, run.duration, output_interval)
    return summarise(run, vehicle, *simulated)


def summarise(run: CurveRun, vehicle, t, y, jumps, status, cpu) -> dict:
    """:func:`curve_run`'s result from the run ``(t, y, jumps, status, cpu)`` of
    :func:`simulate_with_jumps` on ``vehicle``."""
    from raildyn.railway.flange_contact import nadal_limit
    from raildyn.vehicle.curving import unbalanced_lateral_force
    from raildyn.vehicle.outputs import prudhomme_limit

    speed = run.run_speed
    late = np.flatnonzero(t >= t[-1] - run.average - 1e-9)
    samples = [wheelset_forces(vehicle, t[k], y[k]) for k in late]
    mean = {key: np.mean([s[key] for s in samples], axis=0) for key in samples[0]}
    peak_yq = np.max([s["Y"] / s["Q"] for s in samples], axis=0)
    n_qs = vehicle.system.n_qs
    body = vehicle.coordinates("car_body")
    frame = vehicle.geometry.frame(vehicle.geometry.locate(y[-1, body.start : body.start + 3])[0])
    final_speed = float(frame.rotation[:, 0] @ y[-1, n_qs + body.start : n_qs + body.start + 3])
    mean_speed = 0.5 * (speed + final_speed)
    friction = vehicle.description.track.friction
    axle_load = vehicle.total_mass * GRAVITY / len(vehicle.wheelsets)  # the coach is symmetric
    angle = mean["flange_angle"]
    nadal = np.where(mean["flange_N"] > 0.0, nadal_limit(angle, friction), np.nan)
    return {
        "run": run,
        "speed": speed,
        "final_speed": final_speed,
        "balance_speed": run.balance_speed,
        "status": status,
        "simulated_s": float(t[-1]),
        "cpu_s": cpu,
        "jumps": jumps,
        "wheelsets": vehicle.wheelsets,
        "Y": mean["Y"],
        "Q": mean["Q"],
        "Y_over_Q": mean["Y"] / mean["Q"],
        "Y_over_Q_peak": peak_yq,
        "flange_N": mean["flange_N"],
        "flange_angle": angle,
        "nadal": nadal,
        "Y_axle": mean["Y_axle"],
        "prudhomme": prudhomme_limit(np.full(len(vehicle.wheelsets), axle_load)),
        "attack": mean["attack"],
        "shift": mean["shift"],
        "Y_total": float(mean["Y_axle"].sum()),
        "expected_total": float(
            unbalanced_lateral_force(vehicle.total_mass, mean_speed, run.radius, run.cant_angle)
        ),
        "total_mass": vehicle.total_mass,
    }


def describe(result: dict) -> str:
    """A text table of :func:`curve_run`'s result."""
    run = result["run"]
    lines = [
        f"{run.name}: R {run.radius:g} m, cant {run.cant * 1e3:g} mm, widening "
        f"{run.widening * 1e3:g} mm, V {result['speed']:.2f} m/s (balance "
        f"{result['balance_speed']:.2f}, final {result['final_speed']:.2f}); {result['status']}, "
        f"{result['simulated_s']:.2f} s simulated in {result['cpu_s']:.1f} s CPU, "
        f"{result['jumps']} contact jumps",
        "wheelset      attack mrad  shift mm  Y_R kN  Q_R kN  Y/Q_R  Y_L kN  Q_L kN  Y/Q_L  "
        "flange_R kN  flange_L kN  sumY kN  Prud'homme kN",
    ]
    for i, name in enumerate(result["wheelsets"]):
        y_, q_, yq, fn = (
            result["Y"][i],
            result["Q"][i],
            result["Y_over_Q"][i],
            result["flange_N"][i],
        )
        lines.append(
            f"{name:12s} {result['attack'][i] * 1e3:11.2f} {result['shift'][i] * 1e3:9.2f} "
            f"{y_[0] / 1e3:7.2f} {q_[0] / 1e3:7.2f} {yq[0]:6.3f} {y_[1] / 1e3:7.2f} "
            f"{q_[1] / 1e3:7.2f} {yq[1]:6.3f} {fn[0] / 1e3:12.2f} {fn[1] / 1e3:12.2f} "
            f"{result['Y_axle'][i] / 1e3:8.2f} {result['prudhomme'][i] / 1e3:13.2f}"
        )
    nadal = result["nadal"]
    if np.any(np.isfinite(nadal)):
        lines.append(f"Nadal limit at the flange angle: {np.nanmax(nadal):.3f}; peak Y/Q "
                     f"{np.max(result['Y_over_Q_peak']):.3f}")  # fmt: skip
    lines.append(
        f"sum Y (track plane) {result['Y_total'] / 1e3:.2f} kN against m (V^2/R cos phi - g "
        f"sin phi) = {result['expected_total'] / 1e3:.2f} kN (m = {result['total_mass']:.0f} kg)"
    )
    return "\n".join(lines)


def tight_curve_quantities(run: CurveRun = TIGHT_CURVE) -> tuple[dict, float]:
    """``({key: (value, unit, note)}, simulated_s)`` of the tight-curve run for
    ``raildyn validate --case coach_tight_curve`` (keys ``coach_tight_curve_*``)."""
    result = curve_run(run)
    lead = 0  # wheelset_1 leads; the outer rail of the left-hand curve is the right
    yq = float(result["Y_over_Q"][lead, 0])
    note = (f"R {run.radius:g} m, cant {run.cant * 1e3:g} mm, widening {run.widening * 1e3:g} mm, "
            f"{result['speed']:g} m/s, mean of the last {run.average:g} s of {run.duration:g} s; "
            f"{result['status']}")  # fmt: skip
    values = {
        "coach_tight_curve_leading_outer_flange_force_n": (
            float(result["flange_N"][lead, 0]), "N", "elastic flange point, " + note),
        "coach_tight_curve_leading_outer_flange_angle_rad": (
            float(result["flange_angle"][lead, 0]), "rad", note),
        "coach_tight_curve_leading_attack_rad": (
            float(result["attack"][lead]), "rad", "positive towards the outer rail; " + note),
        "coach_tight_curve_leading_outer_yq": (yq, "-", "tread + flange of the wheel; " + note),
        "coach_tight_curve_nadal_limit_yq": (
            float(result["nadal"][lead, 0]), "-", "at the flange angle, nominal friction"),
        "coach_tight_curve_leading_sum_y_n": (
            float(result["Y_axle"][lead]), "N", "sum of Y of the leading axle, track plane"),
        "coach_tight_curve_prudhomme_n": (float(result["prudhomme"][lead]), "N",
                                          "0.85 (10 kN + P/3)"),
        "coach_tight_curve_net_lateral_force_n": (result["Y_total"], "N", note),
        "coach_tight_curve_expected_lateral_force_n": (
            result["expected_total"], "N", "m (V^2/R cos phi - g sin phi)"),
        "coach_tight_curve_contact_jumps": (float(result["jumps"]), "-", "jumps and transfers"),
        "coach_tight_curve_trailing_attack_rad": (
            float(result["attack"][1]), "rad", "wheelset_2, the front bogie's trailing; " + note),
        "coach_tight_curve_rear_leading_attack_rad": (
            float(result["attack"][2]), "rad", "wheelset_3, the rear bogie's leading; " + note),
        "coach_tight_curve_attack_chordal_rad": (
            SEMI_WHEELBASE / run.radius, "rad", "a / R: a rigid bogie on the chord"),
        "coach_tight_curve_attack_free_rad": (
            2.0 * SEMI_WHEELBASE / run.radius, "rad",
            "2 a / R: a rigid bogie with its trailing wheelset radial"),
        "coach_tight_curve_peak_yq": (float(np.max(result["Y_over_Q_peak"])), "-",
                                      "largest Y/Q of any wheel over the last second"),
        "coach_tight_curve_completed": (result["status"] == "completed", "-", note),
        "coach_tight_curve_simulated_s": (result["simulated_s"], "s", note),
    }  # fmt: skip
    return values, result["simulated_s"]


if __name__ == "__main__":  # pragma: no cover - the reference runs, by hand
    import sys

    chosen = sys.argv[1:] or ["large", "large_fast", "tight"]
    for candidate in (LARGE_CURVE, LARGE_CURVE_FAST, TIGHT_CURVE):
        if candidate.name in chosen:
            print(describe(curve_run(candidate)), flush=True)
