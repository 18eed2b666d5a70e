"""Trial steps whose right-hand side fails are rejected and retried shorter.

Stand-in for the creep-force fixed point that does not converge far from the
accepted state: a mass on springs whose right-hand side raises ``ConstraintError``
(or returns NaN) for any stage more than ``reach`` seconds after the last
accepted state. The exact solution ``z(t) = v0 / omega sin(omega t)`` is known,
so the recovered run is checked against physics, not only for completing.
"""

import numpy as np
import pytest

from raildyn.errors import ConstraintError, IntegrationError, ParameterError
from raildyn.integrate.initial import static_equilibrium
from raildyn.integrate.solver import STEP_REDUCTION, simulate
from raildyn.multibody.bodies import RigidBody
from raildyn.multibody.constraints import RotationLock
from raildyn.multibody.forces import Gravity, LinearSpringDamper
from raildyn.multibody.system import MultibodySystem

STIFFNESS = 1e5  # N/m, vertical (two springs of 5e4)
MASS = 1200.0  # kg
OMEGA = np.sqrt(STIFFNESS / MASS)  # rad/s: 9.13, period 0.69 s
V0 = 0.01  # m/s, initial vertical velocity


class FailsForLongSteps(MultibodySystem):
    """A system whose right-hand side fails at stages too far from the accepted state.

    ``failure="raise"`` raises ``ConstraintError``, ``"nan"`` returns NaN;
    ``always_after`` makes it fail at any time after that (a real failure).
    """

    def __init__(self, *args, reach, failure="raise", always_after=np.inf, **kwargs):
        super().__init__(*args, **kwargs)
        self.reach = reach
        self.failure = failure
        self.always_after = always_after
        self.accepted_time = 0.0
        self.failures = 0

    def accept(self, t, y):
        super().accept(t, y)
        self.accepted_time = t

    def rhs(self, t, y):
        if t - self.accepted_time > self.reach + 1e-15 or t > self.always_after:
            self.failures += 1
            if self.failure == "nan":
                return np.full(y.shape, np.nan)
            raise ConstraintError(f"stand-in: fixed point did not converge at t = {t:.6g} s")
        return super().rhs(t, y)


def _mass_on_springs(**kwargs):
    body = RigidBody("m", MASS, [720.0, 112.0, 720.0])
    springs = [
        LinearSpringDamper(body, [0, y, 0], None, [0, y, 0], [0, 0, 1], STIFFNESS / 2)
        for y in (-0.35, 0.35)
    ]
    lateral = [
        LinearSpringDamper(body, [0, 0, 0], None, [0, 0, 0], axis, 1e5)
        for axis in ([1, 0, 0], [0, 1, 0])
    ]
    locks = [
        RotationLock(body, [1, 0, 0], [0, 1, 0], name="yaw"),
        RotationLock(body, [1, 0, 0], [0, 0, 1], name="pitch"),
    ]
    system = FailsForLongSteps([body], locks, [*springs, *lateral, Gravity(body)], **kwargs)
    q0, s0 = system.initial_state()
    eq = static_equilibrium(system, q0, s0)
    y0 = system.pack(eq["q"], s0, np.concatenate(([0, 0, V0], np.zeros(4))), s0)
    return system, y0, eq["q"][2]


def _vertical_error(result, z_static):
    z = result.q[:, 2] - z_static
    return float(np.max(np.abs(z - V0 / OMEGA * np.sin(OMEGA * result.t))))


@pytest.mark.parametrize("failure", ["raise", "nan"])
def test_dop853_recovers_from_failing_long_steps_and_keeps_the_exact_solution(failure):
    """Unhindered, DOP853 at rtol 1e-10 takes ~25 ms steps here; stages beyond 4 ms fail.
    The run completes, every accepted step is <= 4 ms, and z(t) matches the exact
    solution as closely as an unhindered run does."""
    reach = 4e-3
    free_system, y0, z_static = _mass_on_springs(reach=np.inf)
    free = simulate(free_system, y0, 1.0, rtol=1e-10, atol=1e-12)
    assert np.median(np.diff(free.t)) > 5 * reach  # the limit really binds
    system, y0, z_static = _mass_on_springs(reach=reach, failure=failure)
    result = simulate(system, y0, 1.0, rtol=1e-10, atol=1e-12)
    assert result.status == "completed" and result.t[-1] == pytest.approx(1.0)
    assert result.rejected_steps > 0 and system.failures > 0
    assert np.max(np.diff(result.t)) <= reach * (1 + 1e-12)
    assert _vertical_error(result, z_static) < 1e-10
    assert _vertical_error(result, z_static) < 10 * _vertical_error(free, z_static) + 1e-12
    # the step after a recovery does not grow: fewer rejections than accepted steps
    assert result.rejected_steps < result.steps


@pytest.mark.parametrize("method", ["RK45", "Radau", "BDF", "ROS34PW2", "LIEX4"])
def test_other_methods_recover_from_failing_long_steps(method):
    """Same stand-in with the other solvers (Radau and BDF reset their step history;
    raildyn's linearly implicit methods go back to the accepted state through
    ``retry_from`` of their solver contract)."""
    system, y0, z_static = _mass_on_springs(reach=4e-3)
    result = simulate(system, y0, 0.5, method=method, rtol=1e-8, atol=1e-10)
    assert result.status == "completed" and result.rejected_steps > 0
    assert np.max(np.diff(result.t)) <= 4e-3 * (1 + 1e-12)
    # 1e-8 rtol on a 1.1 mm amplitude: the low-order implicit methods err most (BDF)
    assert _vertical_error(result, z_static) < 1e-7


def test_a_failure_that_persists_fails_below_min_step_naming_time_step_and_cause():
    """After t = 0.3 s every stage fails: the run stops there, at the last accepted state,
    once the retried step is below min_step, with the partial results."""
    system, y0, _ = _mass_on_springs(reach=np.inf, always_after=0.3)
    with pytest.raises(IntegrationError) as info:
        simulate(system, y0, 1.0, output_interval=0.01, min_step=1e-8)
    err = info.value
    assert 0.3 - 1e-6 <= err.time <= 0.3
    assert "below min_step" in err.cause and "ConstraintError" in err.cause
    assert "stand-in: fixed point" in err.cause
    assert err.results.status == "failed" and err.results.t[-1] <= 0.3
    assert err.results.t[-1] == pytest.approx(0.3, abs=0.011)
    # shrinking by 4 from ms to 1e-8 s takes >= log4(1e-3 / 1e-8) ~ 8 retries; steps that
    # were accepted in between, closer and closer to 0.3 s, add a few more
    assert 8 <= err.results.rejected_steps <= 60
    assert STEP_REDUCTION == 4.0


def test_bad_min_step_is_a_parameter_error():
    system, y0, _ = _mass_on_springs(reach=np.inf)
    for bad in (0.0, -1e-6, np.nan):
        with pytest.raises(ParameterError, match="min_step"):
            simulate(system, y0, 1.0, min_step=bad)
