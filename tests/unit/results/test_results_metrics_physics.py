"""Metrics on integrated physical motions with closed-form answers.

The signals come from scipy's solve_ivp (not from the formulas the metrics
invert), so these tests check the metrics end to end on data shaped like a
simulation's output.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from raildyn.results import metrics

RTOL = 1e-10


def test_klingel_kinematic_wheelset_wavelength():
    # Kinematic wheelset (Klingel): y' = V psi, psi' = -V lambda y / (r0 l0), wavelength
    # 2 pi sqrt(r0 l0 / lambda). Reference case: r0 = 0.425 m, contact points 1.140 m apart,
    # conicity 0.054 (thesis ch. 4: 13.25 m <-> 0.054; 0.054 is that wavelength rounded).
    r0, l0, conicity, speed = 0.425, 0.570, 0.054, 15.0

    def kinematic(_t, state):
        y, psi = state
        return [speed * psi, -speed * conicity * y / (r0 * l0)]

    t = np.arange(0.0, 10.0, 0.002)
    solution = solve_ivp(kinematic, (0, 10.0), [0.003, 0.0], t_eval=t, rtol=RTOL, atol=1e-14)
    distance = speed * solution.t
    expected = 2 * np.pi * np.sqrt(r0 * l0 / conicity)
    assert expected == pytest.approx(13.31, abs=0.005)
    # crossing error h^2/8 |y''/y'| = 0 at a zero of an undamped sine: only the integration error
    assert metrics.wavelength(distance, solution.y[0]) == pytest.approx(expected, rel=1e-7)
    assert metrics.dominant_frequency(solution.t, solution.y[0]) == pytest.approx(
        speed / expected, rel=1e-7
    )
    verdict = metrics.stability_verdict(solution.t, solution.y[0])
    assert verdict.verdict == "limit cycle"  # neutrally stable: constant amplitude
    # yaw leads the lateral displacement by a quarter cycle: y = A cos, psi = -A' sin
    assert metrics.phase_lag(solution.t, solution.y[1], solution.y[0]) == pytest.approx(
        90.0, abs=1e-4
    )
    # the conicity back from the wavelength (Klingel), as the thesis does
    measured = metrics.wavelength(distance, solution.y[0])
    assert 2 * np.pi**2 * r0 * 2 * l0 / measured**2 == pytest.approx(conicity, rel=1e-6)


@pytest.mark.parametrize(("mass", "stiffness", "damping"), [(10000.0, 1.6e5, 1.2e4)])
def test_damped_oscillator_from_its_ode(mass, stiffness, damping):
    # m x'' + c x' + k x = 0: wn = sqrt(k/m), zeta = c / (2 sqrt(k m)), fd = wn sqrt(1-zeta^2)/2pi
    def oscillator(_t, state):
        x, v = state
        return [v, -(damping * v + stiffness * x) / mass]

    t = np.arange(0.0, 20.0, 0.005)
    solution = solve_ivp(oscillator, (0, 20.0), [0.0, 0.01], t_eval=t, rtol=RTOL, atol=1e-15)
    x = solution.y[0]
    wn = np.sqrt(stiffness / mass)
    zeta = damping / (2 * np.sqrt(stiffness * mass))
    fd = wn * np.sqrt(1 - zeta**2) / (2 * np.pi)
    h = 0.005
    # tolerances from the sampling (module docstring of test_results_metrics): crossing error
    # 1.1 h^2/8 (2a + (w^2 + a^2) h), peak error (w h)^4 relative; plus the integration
    # error of solve_ivp at rtol = 1e-10
    a = zeta * wn
    wd = 2 * np.pi * fd
    crossings = metrics.zero_crossings(t, x)
    span = crossings[-1] - crossings[0]
    assert metrics.dominant_frequency(t, x) == pytest.approx(
        fd, abs=fd * 2 * 1.1 * h**2 / 8 * (2 * a + (wd**2 + a**2) * h) / span + 1e-10 * fd
    )
    assert metrics.damping_ratio(t, x) == pytest.approx(zeta, rel=4 * (2 * np.pi * fd * h) ** 4)
    assert metrics.growth_rate(t, x) == pytest.approx(-a, rel=4 * (2 * np.pi * fd * h) ** 4)
    assert metrics.stability_verdict(t, x).verdict == "stable"
    # the velocity leads the displacement by 90 deg + the damping angle asin(zeta)
    lead = 90.0 + np.degrees(np.arcsin(zeta))
    assert metrics.phase_lag(t, solution.y[1], x) == pytest.approx(lead, abs=1e-3)
