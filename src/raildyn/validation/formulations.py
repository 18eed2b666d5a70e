"""The inertial-frame model against the track-following (TFR) model on one description.

Issue 10 asks that both formulations, built from the same vehicle description, agree on
the large-radius curve (wheelset lateral shifts and wheel forces within 5 %) and on the
hunting wavelength (within 3 %). Like for like needs one contact geometry in both: the
Manchester coach on the 1:20 coned stand-in of
:func:`raildyn.validation.vehicle_curving.coach_on_the_coned_stand_in` (the reference
wheel and rail, 1067 mm gauge, linear to beyond 10 mm of shift), whose tables the TFR
model takes from the same profiles' rigid contact geometry
(:func:`raildyn.tfr.tables.table_from_geometry`).

* :func:`tfr_steady_curving`: the TFR coach's steady state on the constant curve
  (Newton's method on its equations, :meth:`raildyn.tfr.vehicle.TFRVehicle.steady_state`):
  per wheelset the lateral shift, the angle of attack and the sum of ``Y``, against the
  inertial coach's state at the end of its run (``coach_curving``);
* :func:`hunting_wavelengths`: the linear hunting mode of both models at one speed,
  Kalker's linear law (the inertial model linearised by
  :func:`raildyn.studies.linear.modes`, the TFR one by :func:`raildyn.tfr.linear.modes`).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

STEADY_DISTANCE = 500.0
"""Station (m) of the TFR coach's reference point for its steady state (all bodies on
the constant curve)."""


def tfr_steady_curving(description, geometry, speed: float, tables=None) -> dict:
    """``{"shift", "attack", "Y"}`` per wheelset (m, rad, N) of the TFR model of
    ``description`` in steady curving at ``speed`` (m/s) on ``geometry`` (a constant
    curve), leading wheelset first, and ``"tables"``: the TFR contact tables, which a
    further call takes as ``tables`` instead of building them again from the geometry
    (about 16 s of CPU for the coach)."""
    from raildyn.tfr.vehicle import tfr_vehicle

    coach = tfr_vehicle(description, geometry, tables=tables)
    q = coach.steady_state(speed, STEADY_DISTANCE)
    state = coach.initial_state(STEADY_DISTANCE)
    state[: coach.n_dof] = q
    contacts = coach.contacts(state, speed)
    return {
        "shift": np.array([q[coach.index(w.name, "lateral")] for w in coach.wheelsets]),
        "attack": np.array([q[coach.index(w.name, "yaw")] for w in coach.wheelsets]),
        "Y": np.array([c.track_lateral_force for c in contacts]),
        "tables": dict(coach.tables),
    }


def largest_relative_difference(value, reference) -> float:
    """``max |value - reference| / |reference|`` over the wheelsets."""
    value, reference = np.asarray(value, float), np.asarray(reference, float)
    return float(np.max(np.abs(value - reference) / np.abs(reference)))


def hunting_wavelengths(description, speed: float, tables=None) -> tuple[float, float]:
    """``(inertial, TFR)`` wavelength (m) of the linear hunting mode of ``description``
    at ``speed`` (m/s) on straight track, both with Kalker's linear creep law (``tables``:
    the TFR contact tables, as :func:`tfr_steady_curving`)."""
    from raildyn.studies import linear
    from raildyn.tfr import linear as tfr_linear
    from raildyn.tfr.creep_laws import KalkerLinear
    from raildyn.tfr.vehicle import tfr_vehicle
    from raildyn.vehicle import build_vehicle

    kalker = description.with_changes(track=replace(description.track, creep_model="kalker_linear"))
    inertial = linear.modes(build_vehicle(kalker, constant_speed=speed))
    tfr = tfr_linear.modes(tfr_vehicle(kalker, creep=KalkerLinear(), tables=tables), speed)
    return (float(inertial.wavelength[inertial.hunting()]),
            float(tfr.wavelength[tfr.hunting()]))  # fmt: skip
