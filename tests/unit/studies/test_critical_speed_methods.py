"""Critical speed by bisection and by the ramp (raildyn.studies.critical_speed).

Synthetic signals with a known growth rate sigma(V) = k (V - Vc) check the logic exactly;
the TFR model checks bisection against its own linear eigenvalue analysis.
"""

import numpy as np
import pytest

from raildyn.errors import ParameterError, ScenarioError
from raildyn.studies import critical_speed as cs

VC, K = 21.0, 0.05  # critical speed (m/s), growth rate slope (1/s per m/s)
FREQ = 1.5  # Hz


def synthetic_constant(speed: float) -> cs.Trace:
    t = np.linspace(0.0, 12.0, 2401)
    y = 1e-3 * np.exp(K * (speed - VC) * t) * np.sin(2 * np.pi * FREQ * t)
    return cs.Trace(t, np.full_like(t, speed), y, 12.0, 0.0)


def synthetic_ramp(v0: float, deceleration: float, t_end: float) -> cs.Trace:
    t = np.linspace(0.0, t_end, int(t_end * 200) + 1)
    v = v0 - deceleration * t
    # d ln A / dt = sigma(V(t)): ln A = k ((v0 - Vc) t - a t^2 / 2), largest at V = Vc.
    log_amplitude = K * ((v0 - VC) * t - 0.5 * deceleration * t**2)
    y = 1e-3 * np.exp(log_amplitude) * np.sin(2 * np.pi * FREQ * t)
    return cs.Trace(t, v, y, t_end, 0.0)


def test_classify_by_growth_rate():
    assert cs.classify(synthetic_constant(VC - 2.0)).stable
    unstable = cs.classify(synthetic_constant(VC + 2.0))
    assert not unstable.stable
    assert unstable.verdict.growth_rate == pytest.approx(K * 2.0, rel=1e-3)


def test_classify_refuses_a_flat_signal():
    t = np.linspace(0.0, 5.0, 501)
    with pytest.raises(ScenarioError, match="undetermined"):
        cs.classify(cs.Trace(t, np.full_like(t, 20.0), np.zeros_like(t), 5.0, 0.0))


def test_bisection_converges_on_the_known_critical_speed():
    result = cs.bisection_critical_speed(synthetic_constant, 10.0, 30.0, tolerance=0.05)
    assert result.stable_speed <= VC <= result.unstable_speed
    assert result.unstable_speed - result.stable_speed <= 0.05
    assert result.critical_speed == pytest.approx(VC, abs=0.05)
    assert len(result.runs) == 2 + int(np.ceil(np.log2(20.0 / 0.05)))


def test_bisection_checks_its_bracket():
    with pytest.raises(ScenarioError, match="already unstable"):
        cs.bisection_critical_speed(synthetic_constant, 22.0, 30.0)
    with pytest.raises(ScenarioError, match="still stable"):
        cs.bisection_critical_speed(synthetic_constant, 10.0, 20.0)
    with pytest.raises(ParameterError, match="high"):
        cs.bisection_critical_speed(synthetic_constant, 30.0, 10.0)


def test_ramp_finds_the_envelope_maximum_at_the_critical_speed():
    deceleration = 0.2
    trace = synthetic_ramp(26.0, deceleration, 60.0)
    result = cs.ramp_critical_speed(trace, threshold=0.1)
    # ln A is a parabola in V with its vertex at Vc: the fitted vertex finds it.
    assert result.critical_speed == pytest.approx(VC, abs=0.01)
    assert result.extinction_speed < result.critical_speed
    # ln(10) of decay below Vc: k (Vc - V)^2 / (2 a) = ln 10.
    expected = VC - np.sqrt(2 * deceleration * np.log(10.0) / K)
    assert result.extinction_speed == pytest.approx(expected, abs=0.1)


def test_ramp_vertex_is_robust_to_a_second_mode_on_the_peaks():
    trace = synthetic_ramp(26.0, 0.25, 50.0)
    # A small undamped frame mode at another frequency rides on the hunting.
    wobble = 2e-4 * np.sin(2 * np.pi * 0.63 * trace.time)
    noisy = cs.Trace(trace.time, trace.speed, trace.lateral + wobble, 50.0, 0.0)
    result = cs.ramp_critical_speed(noisy)
    assert result.critical_speed == pytest.approx(VC, abs=0.15)


def test_ramp_refuses_runs_that_only_decay_or_only_grow():
    with pytest.raises(ScenarioError, match="decays from the start"):
        cs.ramp_critical_speed(synthetic_ramp(20.0, 0.2, 20.0))
    with pytest.raises(ScenarioError, match="still growing"):
        cs.ramp_critical_speed(synthetic_ramp(30.0, 0.2, 10.0))
    with pytest.raises(ParameterError, match="threshold"):
        cs.ramp_critical_speed(synthetic_ramp(26.0, 0.2, 60.0), threshold=1.5)


def test_tfr_bisection_and_ramp_agree_with_its_linear_critical_speed():
    from raildyn.studies import compare
    from raildyn.tfr import linear as tfr_linear

    table, _ = compare.reference_table()
    model = compare.tfr_model_for(compare.load_case("v15"), table)
    linear_vc = tfr_linear.critical_speed(model, (15.0, 40.0), grid=26, persistent=True)
    constant, ramp = cs.tfr_runners(model, t_end=12.0, disturbance_amplitude=0.001)
    result = cs.bisection_critical_speed(constant, 18.0, 26.0, tolerance=0.5)
    # A 1 mm disturbance stays nearly linear: the bracket holds the linear onset
    # up to the growth-rate resolution of a 12 s run.
    assert result.critical_speed == pytest.approx(linear_vc, abs=0.6)
    ramp_result = cs.ramp_critical_speed(ramp(24.0, 0.1, 40.0))
    assert ramp_result.critical_speed == pytest.approx(linear_vc, abs=0.6)
