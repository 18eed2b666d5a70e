"""Steady curving of whole vehicles on a canted curve (issue 10).

Two vehicles of the description library, built on a left-hand curve of constant radius
and cant (:class:`raildyn.track.TrackGeometry`) with their suspension axes in the
bodies' frames (:mod:`raildyn.vehicle.description`), started from the straight static
equilibrium laid onto the curve (:meth:`raildyn.vehicle.build.Vehicle.curving_state`) and
run until steady:

* :func:`bogie_curving_run`: the rigid two-axle bogie of
  :func:`raildyn.vehicle.library.rigid_bogie` (Kalker's linear creep on the 1:20 coned
  reference wheel), its wheelsets' lateral shifts and angles of attack against the linear
  steady-curving theory of :mod:`raildyn.vehicle.steady_curving` with the bogie's own
  primary stiffnesses and the contact's own creep coefficients, conicity and
  gravitational stiffness (:func:`~raildyn.vehicle.steady_curving.linear_contact_parameters`);
* :func:`coach_curving_quantities`: the Manchester coach (``raildyn validate --case
  coach_curving``): per-wheelset sums of the lateral contact forces ``Y`` and their total
  against ``m (V^2/R cos(phi) - g sin(phi))`` at the balance speed and above it.

In both the total lateral force of the track on the vehicle, in the track plane, is
:func:`raildyn.vehicle.curving.unbalanced_lateral_force` in steady curving: zero at the
balance speed ``V_b^2 = g R tan(phi)`` (``g R h / s`` to first order), the unbalanced
force above it.
"""

from __future__ import annotations

import time

import numpy as np

from raildyn.conventions import GRAVITY

BOGIE_CANT = 0.02
"""Cant (m) of the bogie's curve: a balance speed of 22.8 m/s (27.4 m/s at 1.2 V_b), where
the stiff bogie's hunting is well damped and it settles within 3 s."""
BOGIE_CANT_BASE = 1.13
"""Distance (m) between the running points at the reference track's 1067 mm gauge."""
BOGIE_START = 10.0
"""Distance (m) along the curve of the bogie's centre at the start."""
BOGIE_RADIUS = 3000.0
"""Radius (m) of the bogie's curve: its leading wheelset runs 6.9-7.0 mm outwards at and
above the balance speed, inside the 9.4 mm at which the 1:20 coned wheel's flange
meets the rail. (At R 2000 m it ran at 10.4 mm, through the rail: the runs had no
penetration check. With 50 mm cant at R 3000 m the start's swing at 1.2 V_b, 43 m/s,
reaches the flange; at R 4000 m, 50 m/s, the bogie is not steady after 3 s.)"""


def _curve(radius: float, cant: float, base: float, length: float = 3000.0):
    from raildyn.track import Curve, TrackGeometry

    return TrackGeometry((Curve(length, radius, "left", cant=cant),), cant_base=base)


def balance_speed(radius: float, cant: float, base: float) -> float:
    """``sqrt(g R tan(phi))`` (m/s), ``sin(phi) = h / s``."""
    return float(np.sqrt(GRAVITY * radius * np.tan(np.arcsin(cant / base))))


def _run(vehicle, speed, duration, output_interval=0.05):
    """The run from the rolling state at ``speed``, stopped by the penetration check: the
    one-point contact cannot carry a flange, so a wheelset that reaches its flange ends
    the run (status ``"event"``) instead of passing through the rail."""
    from raildyn.integrate.solver import simulate
    from raildyn.railway.penetration import penetration_check

    y0 = vehicle.initial_state(speed)
    check = penetration_check(vehicle.system)
    clock = time.process_time()
    # LIEX4 in the compiled step loop ("auto"), rtol 1e-6: DOP853's forces to the
    # integration tolerance at a third of its CPU time (docs/validation.md, "Timing")
    result = simulate(vehicle.system, y0, duration, output_interval=output_interval,
                      method="auto", events=[check.event])  # fmt: skip
    return result, time.process_time() - clock


def bogie_curving_run(radius: float = BOGIE_RADIUS, speed_ratio: float = 1.0,
                      duration: float = 3.0) -> dict:  # fmt: skip
    """The rigid bogie on a curve of ``radius`` (m) at ``speed_ratio`` times the balance
    speed for ``duration`` (s): simulation and theory.

    Returns ``{"shift", "attack"}`` (2,) of the final state (leading wheelset first; m,
    rad), ``"theory_shift"``, ``"theory_attack"``, the wheelsets' ``"Y"`` (2,) and
    ``"Y_total"`` (N), ``"expected_total"`` (N), ``"speed"`` (m/s), ``"status"``,
    ``"cpu_s"``, ``"contact"`` (:func:`linear_contact_parameters`) and the steady-state
    drift ``"shift_change"`` (m) over the last 0.5 s (the last 10 outputs). A run that
    reaches the flange stops there with status ``"event"``.
    """
    from raildyn.vehicle import build_vehicle, rigid_bogie
    from raildyn.vehicle.curving import (
        unbalanced_lateral_force,
        wheelset_lateral_forces,
        wheelset_track_states,
    )
    from raildyn.vehicle.steady_curving import (
        RigidBogieCurving,
        linear_contact_parameters,
        rigid_bogie_steady_curving,
    )

    description = rigid_bogie()
    geometry = _curve(radius, BOGIE_CANT, BOGIE_CANT_BASE)
    vehicle = build_vehicle(description, geometry=geometry, start=BOGIE_START)
    speed = speed_ratio * balance_speed(radius, BOGIE_CANT, BOGIE_CANT_BASE)
    result, cpu = _run(vehicle, speed, duration)
    final = wheelset_track_states(vehicle, result.y[-1])
    earlier = wheelset_track_states(vehicle, result.y[max(0, result.t.size - 1 - 10)])
    lateral = wheelset_lateral_forces(vehicle, result.y[-1], result.t[-1])
    phi = float(np.arcsin(BOGIE_CANT / BOGIE_CANT_BASE))

    contact = linear_contact_parameters(vehicle, speed)
    primary = {e.name.split(".")[-1]: e for e in description.suspension if "right" in e.name}
    k_x, k_y = primary["x"].stiffness, primary["y"].stiffness
    half = abs(primary["x"].point[1])
    frame = description.bodies[0]
    wheelset = description.wheelsets[0]
    parameters = RigidBogieCurving(
        semi_wheelbase=abs(description.wheelsets[0].x - frame.position[0]),
        nominal_radius=wheelset.nominal_radius,
        half_contact_distance=contact["l0"],
        conicity=contact["conicity"],
        longitudinal_creep=contact["f11"],
        lateral_creep=contact["f22"],
        lateral_stiffness=2.0 * k_y,
        yaw_stiffness=2.0 * k_x * half**2,
        gravitational_stiffness=contact["gravitational_stiffness"],
    )
    forces = [-unbalanced_lateral_force(m, speed, radius, phi) for m in (wheelset.mass,
              description.wheelsets[1].mass, frame.mass)]  # fmt: skip
    theory = rigid_bogie_steady_curving(parameters, 1.0 / radius, (forces[0], forces[1]), forces[2])
    return {
        "shift": final["shift"],
        "attack": final["attack"],
        "theory_shift": theory["shift"],
        "theory_attack": theory["attack"],
        "Y": lateral,
        "Y_total": float(lateral.sum()),
        "expected_total": float(unbalanced_lateral_force(vehicle.total_mass, speed, radius, phi)),
        "first_order_total": float(
            vehicle.total_mass * (speed**2 / radius - GRAVITY * BOGIE_CANT / BOGIE_CANT_BASE)
        ),
        "speed": speed,
        "status": result.status,
        "cpu_s": cpu,
        "contact": contact,
        "shift_change": float(np.max(np.abs(final["shift"] - earlier["shift"]))),
    }


COACH_RADIUS = 5000.0
"""Radius (m) of the coach's curve: its leading wheelsets run 6.8 mm outwards, inside the
9.4 mm at which the stand-in's flange meets the rail (at R 3000 m they ran at 11.4 mm,
through the rail, before the runs had the penetration check; at R 4000 m the entry
reaches the flange)."""
COACH_TRANSITION = 100.0
"""Length (m) of the clothoid (cant ramp included) from the tangent the coach starts on
into the curve: laid straight onto the curve, its wheelsets swing out to the flange."""
COACH_START = 20.0
"""Station (m) of the coach's reference point at the start."""
COACH_LEAD = COACH_START + 10.78 + 5.0
"""Length (m) of the starting tangent: the leading wheelset (10.78 m ahead of the
reference point) 5 m before the transition."""
COACH_CANT = 0.05
"""Cant (m) of the coach's curve."""
COACH_CANT_BASE = BOGIE_CANT_BASE
"""Distance (m) between the running points (the stand-in's 1067 mm gauge)."""
COACH_OVERSPEED = 1.2
"""Speed of the second run as a multiple of the balance speed."""
COACH_DURATION = 12.0
"""Length (s) of each coach run."""
COACH_AVERAGE = 3.0
"""The coach's forces are averaged over the last this many seconds (s)."""


def coach_on_the_coned_stand_in():
    """The Manchester coach's bodies and suspension on the reference wheelsets' profiles.

    The coach's S1002 / UIC60 1:40 pair is nearly conformal at the centred position and
    its contact point jumps near 0.5 mm of lateral shift, which the one-point contact
    constraint cannot follow (``docs/vehicle.md``); steady curving needs millimetres. The
    stand-in keeps the coach's masses, inertias, geometry and suspension and runs its
    wheelsets on the reference case's 1:20 coned wheel and rail (1067 mm gauge, rolling
    radius 0.425 m, equivalent conicity 0.053, linear to beyond 10 mm), as the conical
    stand-in of the free-wheelset curving case.
    """
    from dataclasses import replace

    from raildyn.railway import reference_case as ref
    from raildyn.vehicle import description as vd
    from raildyn.vehicle import manchester_coach

    coach = manchester_coach()
    wheelsets = tuple(
        replace(w, wheel_profile="reference_wheel", nominal_radius=ref.REFERENCE_NOMINAL_RADIUS,
                back_to_back=ref.REFERENCE_BACK_TO_BACK)
        for w in coach.wheelsets
    )  # fmt: skip
    track = vd.TrackSpec("reference_rail", ref.REFERENCE_GAUGE, ref.REFERENCE_INCLINATION,
                         0.014, 0.3, coach.track.creep_model)  # fmt: skip
    return coach.with_changes(
        name=f"{coach.name} on the 1:20 coned stand-in", wheelsets=wheelsets, track=track
    )


def coach_entry_geometry():
    """Tangent, clothoid and the constant curve of the coach's runs."""
    from raildyn.track import Curve, Tangent, TrackGeometry, Transition

    curve = Curve(3000.0, COACH_RADIUS, "left", cant=COACH_CANT)
    return TrackGeometry((Tangent(COACH_LEAD), Transition(COACH_TRANSITION), curve),
                         cant_base=COACH_CANT_BASE)  # fmt: skip


def coach_curving_run(speed_ratio: float, duration: float = COACH_DURATION) -> dict:
    """The coach (:func:`coach_on_the_coned_stand_in`) on the canted curve at
    ``speed_ratio`` x the balance speed.

    Returns ``"Y"`` per wheelset (N, the mean over the last :data:`COACH_AVERAGE` s),
    ``"Y_total"``, ``"expected_total"`` (exact and ``"first_order_total"``), the final
    wheelset ``"shift"`` and ``"attack"`` (m, rad), the ``"speed"`` (m/s), ``"status"``,
    the CPU time ``"cpu_s"`` of the run and the change ``"total_change"`` (N) of the
    mean ``Y_total`` between the two halves of that window.
    """
    from raildyn.vehicle import build_vehicle
    from raildyn.vehicle.curving import (
        unbalanced_lateral_force,
        wheelset_lateral_forces,
        wheelset_track_states,
    )

    coach = build_vehicle(coach_on_the_coned_stand_in(), geometry=coach_entry_geometry(),
                          start=COACH_START)  # fmt: skip
    speed = speed_ratio * balance_speed(COACH_RADIUS, COACH_CANT, COACH_CANT_BASE)
    result, cpu = _run(coach, speed, duration, output_interval=0.25)
    if result.status != "completed":
        from raildyn.errors import IntegrationError

        raise IntegrationError(
            float(result.t[-1]),
            f"the coach's curving run at {speed:.2f} m/s did not complete ({result.message}): "
            "no steady curving state to compare",
        )
    late = result.t >= result.t[-1] - COACH_AVERAGE - 1e-9
    forces = np.array(
        [wheelset_lateral_forces(coach, y, t) for t, y in zip(result.t[late], result.y[late],
                                                              strict=True)]
    )  # fmt: skip
    half = forces.shape[0] // 2
    states = wheelset_track_states(coach, result.y[-1])
    phi = float(np.arcsin(COACH_CANT / COACH_CANT_BASE))
    mass = coach.total_mass
    mean = forces.mean(axis=0)
    return {
        "Y": mean,
        "Y_total": float(mean.sum()),
        "expected_total": float(unbalanced_lateral_force(mass, speed, COACH_RADIUS, phi)),
        "first_order_total": float(
            mass * (speed**2 / COACH_RADIUS - GRAVITY * COACH_CANT / COACH_CANT_BASE)
        ),
        "shift": states["shift"],
        "attack": states["attack"],
        "speed": speed,
        "status": result.status,
        "cpu_s": cpu,
        "simulated_s": float(result.t[-1]),
        "total_change": float(
            abs(forces[half:].sum(axis=1).mean() - forces[:half].sum(axis=1).mean())
        ),
    }


def coach_curving_quantities() -> tuple[dict, float]:
    """``({name: (value, unit, note, model)}, simulated seconds)`` of ``coach_curving``."""
    at = coach_curving_run(1.0)
    above = coach_curving_run(COACH_OVERSPEED)
    setting = (
        f"Manchester coach on the 1:20 coned stand-in (reference wheel/rail, 1067 mm), "
        f"R = {COACH_RADIUS:g} m left, cant {COACH_CANT * 1e3:g} mm (s = {COACH_CANT_BASE:g} "
        f"m) entered over a {COACH_TRANSITION:g} m transition, suspension axes in the bogie "
        f"frames, Polach creep, penetration check on; state after "
        f"{COACH_DURATION:g} s, forces averaged over the last {COACH_AVERAGE:g} s"
    )
    sim, closed = "inertial frame", "closed form"
    q = {
        "coach_balance_speed_ms": (at["speed"], "m/s", "sqrt(g R tan(phi))", closed),
        "coach_net_lateral_force_at_balance_n": (
            at["Y_total"], "N", f"sum of Y over the 4 wheelsets at the balance speed; {setting}",
            sim,
        ),
        "coach_curve_largest_wheelset_y_at_balance_n": (
            float(np.max(np.abs(at["Y"]))), "N",
            "largest |Y| of one wheelset (the curving forces the total is compared with)", sim,
        ),
        "coach_curve_unbalanced_force_n": (
            above["Y_total"], "N", f"sum of Y at {COACH_OVERSPEED:g} V_b; {setting}", sim,
        ),
        "coach_curve_unbalanced_force_expected_n": (
            above["expected_total"], "N",
            f"m (V^2/R cos(phi) - g sin(phi)), m = total mass; first order m (V^2/R - g h/s) = "
            f"{above['first_order_total']:.1f} N", closed,
        ),
        "coach_curve_cpu_s_per_simulated_s": (
            (at["cpu_s"] + above["cpu_s"]) / (at["simulated_s"] + above["simulated_s"]), "s/s",
            "CPU seconds of the two runs per simulated second (one core, shared machine)", sim,
        ),
    }  # fmt: skip
    for label, run in (("balance", at), ("above", above)):
        for k, value in enumerate(run["Y"]):
            q[f"coach_curve_wheelset_{k + 1}_y_{label}_n"] = (
                float(value),
                "N",
                f"sum of Y on wheelset {k + 1} (leading first)",
                sim,
            )
    q.update(_formulation_quantities(at, above))
    return q, at["simulated_s"] + above["simulated_s"]


#: Speed (m/s) of the two formulations' linear hunting modes on the stand-in.
HUNTING_SPEED = 30.0


def _formulation_quantities(at: dict, above: dict) -> dict:
    """The inertial runs ``at`` and ``above`` the balance speed against the TFR coach's
    steady states on the same curve, and both models' hunting wavelengths
    (:mod:`raildyn.validation.formulations`)."""
    from raildyn.validation import formulations as fm

    description = coach_on_the_coned_stand_in()
    geometry = _curve(COACH_RADIUS, COACH_CANT, COACH_CANT_BASE)
    tfr = "track-following"
    q = {}
    tables = None  # built once from the profiles, then reused
    for label, run in (("balance", at), ("above", above)):
        steady = fm.tfr_steady_curving(description, geometry, run["speed"], tables)
        tables = steady["tables"]
        where = (
            f"TFR steady state against the inertial run's end, {label} "
            f"({run['speed']:.2f} m/s); TFR (inertial) per wheelset, leading first: "
        )
        for key, units, scale in (("shift", "mm", 1e3), ("attack", "mrad", 1e3), ("Y", "kN", 1e-3)):
            shown = ", ".join(
                f"{a * scale:.3f} ({b * scale:.3f})"
                for a, b in zip(steady[key], run[key], strict=True)
            )
            q[f"coach_tfr_stand_in_{key.lower()}_largest_difference_{label}"] = (
                fm.largest_relative_difference(steady[key], run[key]), "-",
                f"{where}{shown} {units}", tfr,
            )  # fmt: skip
    inertial, tfr_wavelength = fm.hunting_wavelengths(description, HUNTING_SPEED, tables)
    note = f"linear hunting mode at {HUNTING_SPEED:g} m/s, Kalker linear, the coned stand-in"
    q["coach_stand_in_hunting_wavelength_m"] = (inertial, "m", note, "inertial frame")
    q["coach_stand_in_hunting_wavelength_tfr_m"] = (tfr_wavelength, "m", note, tfr)
    return q
