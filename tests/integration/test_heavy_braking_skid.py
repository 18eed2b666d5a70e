"""Heavy braking with the friction brake: the run goes on after the wheel lock.

Checked against closed forms: once the wheel is locked the whole weight slides on
the rails, so the vehicle decelerates at ``mu g``; the brake holds the wheel at the
spin where its regularised torque balances the saturated creep torque,
``omega_0 atanh(mu M g r0 / T_max)``, and never turns it backwards; the run stops
cleanly at the speed floor or at the flange, keeping the results.
"""

from __future__ import annotations

import numpy as np
import pytest

import raildyn as rd
from raildyn.conventions import GRAVITY
from raildyn.multibody.forces import BRAKE_REGULARISATION_SPEED
from raildyn.scenarios.summaries import lateral_response, wheel_lock_summary
from raildyn.simulation import events_of

TOTAL_MASS = 11200.0  # kg, wheelset + frame (thesis Table 4.2)
R0 = 0.425  # m


@pytest.fixture(scope="module")
def model():
    model = rd.vehicles.wheelset_in_bogie()
    model.static_state()
    return model


def test_locked_wheel_is_held_and_the_vehicle_slides_at_mu_g(model):
    friction, brake = 0.3, 25e3
    scenario = rd.scenarios.HeavyBraking(at=0.05, friction=friction, speed_floor=22.0)
    results = rd.simulate(model, scenario, t_end=3.0)
    lock = wheel_lock_summary(results, 0.05)
    assert lock is not None
    names = [name for name, _ in events_of(results)]
    assert names == ["wheel lock", "speed floor"]  # on past the lock, stopped by the floor
    assert not results.partial
    t, speed = results.time, results.series("forward speed")
    assert speed[-1] == pytest.approx(22.0, abs=1e-6)
    skid = t > lock.lock_time + 0.2
    deceleration = -np.polyfit(t[skid], speed[skid], 1)[0]
    # sliding friction on the whole weight; the suspension's transients are 0.1 % of it
    assert deceleration == pytest.approx(friction * GRAVITY, rel=5e-3)
    spin = results.series("wheelset spin speed")[skid]
    held = BRAKE_REGULARISATION_SPEED * np.arctanh(friction * TOTAL_MASS * GRAVITY * R0 / brake)
    assert spin.min() > 0.0  # held, never turned backwards
    # the normal forces carry the load with its dynamic transfer: 1 % of the hold torque
    np.testing.assert_allclose(spin, held, rtol=2e-2)
    torque = results.series("applied torque")
    assert torque[-1] == -brake  # the commanded brake torque (its limit)


def test_skid_to_the_flange_without_oscillating(model):
    """friction 0.1 after the reference 5 mm kink: the lateral motion in progress at the
    lock runs on to the flange clearance (9 mm relative to the track) without turning."""
    scenario = rd.scenarios.HeavyBraking(
        friction=0.1, disturbance=rd.scenarios.reference_disturbance()
    )
    results = rd.simulate(model, scenario, t_end=3.5)
    lock = wheel_lock_summary(results, 2.0)
    assert [name for name, _ in events_of(results)] == ["wheel lock", "flange contact"]
    assert results.time[-1] < 3.5 and not results.partial
    relative = results.series("wheelset lateral displacement")[-1] - 0.005
    assert abs(relative) == pytest.approx(0.009, abs=1e-6)
    response = lateral_response(results, lock.lock_time)
    assert not response.oscillating and response.end_event == "flange contact"
    assert response.growth_rate > 0.0


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"points": [(0.0, -1.0)]}, r"points\[0\]\.limit"),
        ({"points": [(0.0, 1.0)], "speed_floor": 30.0}, "speed_floor"),
        ({"points": [(0.0, 1.0)], "flange_clearance": 0.0}, "flange_clearance"),
        ({"points": [(0.0, 1.0)], "regularisation_speed": -0.1}, "regularisation_speed"),
        ({"points": [(0.0, 1.0)], "friction": 0.0}, "friction"),
    ],
)
def test_bad_friction_braking_input_names_the_field(kwargs, field):
    with pytest.raises(rd.errors.ParameterError, match=field):
        rd.scenarios.FrictionBraking(25.0, **kwargs)


def test_friction_braking_configures_the_brake_and_keeps_the_static_pose(model):
    scenario = rd.scenarios.FrictionBraking(25.0, [(1.0, 0.0), (2.0, 10e3)], friction=0.2)
    configured = scenario.configure(model)
    assert configured.torque is None
    assert configured.brake(1.5) == pytest.approx(5e3)
    assert scenario.torque(1.5) == pytest.approx(-5e3)  # the commanded torque, signed
    assert configured.parameters.friction == 0.2
    np.testing.assert_array_equal(configured.static_pose[0], model.static_state()[0])
    assert len(configured.system.evaluator.brakes) == 1  # the compiled path has it
