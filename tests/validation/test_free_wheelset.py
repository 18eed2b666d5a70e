"""The free wheelset of a published symbolic code, built from raildyn's elements.

Conical wheels (conicity 0.1, r0 = 0.5 m) on parabolic rail heads (R = 25 mm), no
suspension, Kalker's linear creep, 20 m/s (:mod:`raildyn.railway.vehicles.free_wheelset`).
On a pure cone the rolling-radius difference is exactly ``2 gamma y``, so the kinematic
oscillation has Klingel's wavelength ``2 pi sqrt(r0 l0 / gamma)`` (10.25 m); the
wheelset's inertia lengthens it slightly at speed (Wickens, *Fundamentals of Rail
Vehicle Dynamics*, 2003, ch. 2).
"""

from __future__ import annotations

import numpy as np
import pytest

from raildyn.integrate.solver import simulate
from raildyn.railway.engine import CompiledSystem
from raildyn.railway.vehicles.free_wheelset import free_wheelset


@pytest.fixture(scope="module")
def model():
    return free_wheelset()


def test_compiled_and_python_paths_agree(model):
    generic = free_wheelset(compiled=False)
    assert isinstance(model.system.evaluator, CompiledSystem)
    assert generic.system.evaluator is None
    y = model.initial_state(20.0, lateral_shift=0.001)
    a, b = model.system.rhs(0.0, y), generic.system.rhs(0.0, y)
    assert np.max(np.abs(a - b)) <= 1e-10 * np.max(np.abs(b))


def test_static_normal_forces_carry_the_weight(model):
    y = model.initial_state(0.0)
    normal = model.system.evaluator.contact_outputs(0.0, y)["normal_force"]
    # centred: equal loads; contact angle atan(0.1): N cos(delta) sums to m g
    np.testing.assert_allclose(normal[0], normal[1], rtol=1e-9)
    delta = np.arctan(model.conicity)
    assert 2.0 * normal[0] * np.cos(delta) == pytest.approx(1222.0 * 9.81, rel=1e-6)


def test_wavelength_is_klingels(model):
    y0 = model.initial_state(20.0, lateral_shift=0.0005)
    result = simulate(model.system, y0, 2.2, output_interval=0.002)
    assert result.status == "completed"
    ws = model.coordinates()
    lateral, x = result.y[:, ws.start + 1], result.y[:, ws.start]
    crossing = np.where(np.diff(np.sign(lateral)) != 0)[0]
    x0 = x[crossing] - lateral[crossing] * np.diff(x)[crossing] / np.diff(lateral)[crossing]
    wavelength = 2.0 * np.mean(np.diff(x0))
    assert len(crossing) >= 6
    assert wavelength == pytest.approx(model.klingel_wavelength(), rel=0.02)
    # the wheelset coasts: no prescribed speed, and only creep losses
    assert result.y[-1, model.system.n_qs + ws.start] == pytest.approx(20.0, rel=1e-3)
