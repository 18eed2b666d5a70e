"""The TFR vehicle on a laterally irregular track (``track_lateral``, both rails).

* A track laid at a small angle ``a`` (``y_t = a s``) carries the coach running along it,
  rigidly turned by ``a``, exactly as the straight track carries it straight: the
  wheelsets' contact variables are relative to the rails, so the turned state has the
  straight one's accelerations (before, the wheelsets' roll rate took the absolute
  lateral velocity ``V a``: a spurious roll rate and lateral creepage).
* The compiled right-hand side equals the Python one on a sinusoidal alignment.
* Over an alignment much longer than the hunting wavelength the wheelsets follow the
  rails: their shift relative to the rails stays a small fraction of the amplitude.
"""

from __future__ import annotations

import numpy as np
import pytest

from raildyn.tfr.creep_laws import KalkerLinear, PolachFast
from raildyn.tfr.speed import SpeedProfile
from raildyn.tfr.tables import CHANNEL_INDEX, ContactTable, conical_table
from raildyn.tfr.vehicle import tfr_vehicle
from raildyn.vehicle import manchester_coach

SPEED = 30.0


def _rolling_table() -> ContactTable:
    """A conical table whose wheelset rolls ``0.04 y`` (so the roll rate matters)."""
    cone = conical_table(0.15, nominal_radius=0.46, half_contact_distance=0.75,
                         contact_angle=0.03)  # fmt: skip
    values = cone.values.copy()
    values[CHANNEL_INDEX["roll"]] = 0.04 * cone.lateral_shift
    return ContactTable(cone.lateral_shift, values, cone.nominal_radius, cone.wheel_load)


def _coach(track_lateral=None, creep=None):
    return tfr_vehicle(manchester_coach(creep_model="kalker_linear"), tables=_rolling_table(),
                       creep=creep or KalkerLinear(), track_lateral=track_lateral)  # fmt: skip


def _turned(vehicle, state, angle, speed):
    """``state`` turned rigidly by ``angle`` about the origin of the straight track."""
    n, s = vehicle.n_dof, float(state[vehicle.distance_index])
    out = state.copy()
    for b in vehicle.bodies:
        out[b.first + b.dof.index("lateral")] += angle * (s + b.offset)
        out[n + b.first + b.dof.index("lateral")] += angle * speed
        if "yaw" in b.dof:
            out[b.first + b.dof.index("yaw")] += angle
    return out


def test_a_turned_track_carries_the_turned_coach_as_the_straight_one():
    angle = 2.0e-3
    straight, turned = _coach(), _coach(lambda s: angle * s)
    speed = SpeedProfile(SPEED)
    state = straight.initial_state(50.0)
    state[: 2 * straight.n_dof] += np.random.default_rng(3).normal(size=2 * straight.n_dof) * 1e-4
    expected = straight.rhs(0.0, state, speed)
    moved = _turned(straight, state, angle, SPEED)
    for rhs in (turned.rhs(0.0, moved, speed), turned.fast_rhs(speed)(0.0, moved)):
        n = straight.n_dof
        # the turned state's rates are the turned rates; the accelerations the same
        assert np.allclose(rhs[:n], moved[n : 2 * n], rtol=0.0, atol=1e-15)
        accelerations = rhs[n : 2 * n]
        scale = np.max(np.abs(expected[n : 2 * n]))
        assert np.max(np.abs(accelerations - expected[n : 2 * n])) < 1e-9 * scale
    contacts = turned.contacts(moved, SPEED)
    for c, d in zip(contacts, straight.contacts(state, SPEED), strict=True):
        assert np.allclose(c.lateral_creepage, d.lateral_creepage, rtol=1e-9, atol=1e-15)


@pytest.mark.parametrize("law", [KalkerLinear(), PolachFast()], ids=["kalker", "polach"])
def test_the_compiled_right_hand_side_is_the_python_one_on_an_alignment(law):
    def alignment(s):
        return 0.004 * np.sin(2.0 * np.pi * s / 23.0)

    coach = _coach(alignment, creep=law)
    assert coach.compiled()
    state = coach.initial_state(40.0)
    state[: 2 * coach.n_dof] += np.random.default_rng(1).normal(size=2 * coach.n_dof) * 1e-3
    speed = SpeedProfile(SPEED)
    python = coach.rhs(0.0, state, speed)
    compiled = coach.fast_rhs(speed)(0.0, state)
    assert np.max(np.abs(compiled - python)) < 1e-12 * np.max(np.abs(python))


def test_the_wheelsets_follow_a_long_alignment():
    from raildyn.tfr.run import simulate_vehicle

    amplitude, length = 0.005, 300.0  # 30 times the coach's hunting wavelength

    def alignment(s):
        return amplitude * np.sin(2.0 * np.pi * s / length)

    coach = _coach(alignment)
    run = simulate_vehicle(coach, SPEED, 12.0, output_step=0.02, rtol=1e-8, atol=1e-11)
    assert run.failure is None
    late = run.time > 2.0
    for b in coach.wheelsets:
        y = run.coordinate(b.name, "lateral")
        s = run.distance + b.offset
        relative = y - alignment(s)
        assert np.max(np.abs(y[late])) > 0.8 * amplitude  # it does follow the rails
        assert np.max(np.abs(relative[late])) < 0.05 * amplitude


def _reference_model():
    from raildyn.studies import compare

    table, _ = compare.reference_table()
    return compare.tfr_model_for(compare.load_case("v15"), table)


def test_the_reference_model_runs_along_a_turned_track_as_along_the_straight_one():
    from raildyn.tfr.model import N_DOF
    from raildyn.tfr.simulate import initial_state

    model, angle, x = _reference_model(), 2.0e-3, 40.0
    speed = SpeedProfile(SPEED)
    state = initial_state(0.001, 0.0005, 0.002, start_distance=x)
    expected = model.rhs(0.0, state, speed)
    turned = state.copy()
    turned[[0, 2]] += angle * x  # wheelset and frame: the same station in this model
    turned[[1, 3]] += angle
    turned[[N_DOF, N_DOF + 2]] += angle * SPEED
    rhs = model.rhs(0.0, turned, speed, lambda s: angle * s)
    scale = np.max(np.abs(expected[N_DOF : 2 * N_DOF]))
    assert np.max(np.abs(rhs[N_DOF : 2 * N_DOF] - expected[N_DOF : 2 * N_DOF])) < 1e-9 * scale


def test_the_reference_model_s_compiled_kink_is_its_python_kink():
    from raildyn.railway.irregularities import LateralRamp
    from raildyn.tfr.simulate import _right_hand_side, initial_state, track_alignment

    model = _reference_model()
    kink = LateralRamp(0.005, 10.0, 2.0)
    speed = SpeedProfile(SPEED)
    compiled = _right_hand_side(model, speed, kink, track_alignment(kink))
    for x in (10.5, 11.0, 11.7):  # on the kink: its slope at work
        state = initial_state(0.002, 0.001, 0.01, start_distance=x)
        python = model.rhs(0.0, state, speed, track_alignment(kink))
        assert np.max(np.abs(compiled(0.0, state) - python)) < 1e-9 * np.max(np.abs(python))
