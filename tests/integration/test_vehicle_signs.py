"""Independent sign anchors for the full model's creep forces.

The compiled path is tested against the generic one; a sign error shared by both would
pass those tests. These tests tie the signs to kinematics worked out by hand:

* a coned wheel rolling straight spins relative to its rail: the rail's angular velocity
  is zero, the wheel's is ``Omega`` along the axle, and the normal leans towards the track
  centre by the contact angle ``delta``; so ``phi = -omega_wheel . n / V = sigma sin(delta) / r``
  (+ on the left, - on the right; docs/creep.md);
* a wheel spinning faster than it rolls (traction) has ``xi_x > 0``; the rail then pushes
  the wheel forward (``Fx > 0``) and brakes its spin.
"""

import numpy as np
import pytest

from raildyn.multibody.rotations import g_bar_matrix
from raildyn.railway.vehicles import wheelset_in_bogie

SPEED = 15.0


@pytest.fixture(scope="module", params=[True, False], ids=["compiled", "generic"])
def model(request):
    return wheelset_in_bogie(compiled=request.param)


def _states(model, y):
    system = model.system
    q, s, qd, sd = system.unpack(y)
    _, _, multipliers = system.solve(0.0, q, s, qd, sd)
    return model.creep_forces.states(0.0, q, s, qd, sd, multipliers)


def test_spin_creepage_of_a_coned_wheelset_rolling_straight(model):
    right, left = _states(model, model.initial_state(SPEED))
    for state, sigma in ((right, -1.0), (left, 1.0)):
        kin = state.kinematics
        expected = sigma * np.sin(kin.contact_angle) / kin.rolling_radius
        assert state.creepage[2] == pytest.approx(expected, rel=1e-6)
        assert abs(state.creepage[0]) < 1e-9 and abs(state.creepage[1]) < 1e-9
        # Along the spin creepage (Kalker's C23 > 0): outwards on both wheels.
        assert np.sign(state.creep_force[1]) == sigma


def test_traction_slip_pushes_the_wheelset_forward_and_brakes_its_spin(model):
    y = model.initial_state(SPEED).copy()
    system = model.system
    n_q, n_qs = system.n_q, system.n_qs
    ws = model.coordinates("wheelset")
    # Spin 0.1 % faster than rolling: scale the spin rate and the wheel angle rate alike
    # (the contact point stays put, the velocity constraints still hold).
    theta_dot = slice(n_qs + ws.start + 3, n_qs + ws.stop)
    y[theta_dot] *= 1.001
    for contact in model.contacts:
        y[n_qs + n_q + system.surface_slice(contact).start] *= 1.001
    states = _states(model, y)
    for state in states:
        assert state.creepage[0] == pytest.approx(1e-3, rel=2e-3)
        assert state.creep_force[0] > 0.0
    q, s, qd, sd = system.unpack(y)
    qdd, _, _ = system.solve(0.0, q, s, qd, sd)
    assert qdd[ws.start] > 0.0  # forward acceleration of the wheelset
    theta = q[ws.start + 3 : ws.stop]
    spin_rate = model.spin_speed(q, qd)
    # d(spin)/dt from the Euler parameters: omega_bar = 2 G_bar theta_dot, and
    # G_bar_dot theta_dot = 0, so omega_bar_dot = 2 G_bar theta_ddot.
    spin_acceleration = 2.0 * (g_bar_matrix(theta) @ qdd[ws.start + 3 : ws.stop])[1]
    assert spin_rate > 0.0 and spin_acceleration < 0.0
