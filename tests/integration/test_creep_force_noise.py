"""Issue 12, item 6: the longitudinal creep force's scatter while coasting is integrator noise.

After a torque step the creep force settles smoothly (a decaying oscillation of the
frame's longitudinal mode). With the spin free the creep forces follow the creepage with
a time constant of about 1 ms, and at rtol = 1e-6 the explicit DOP853 integrator leaves
an error of ~1e-5 in the creepage in that fast mode: the force scatters by tens of N from
one 1 ms sample to the next, while DOP853 at 1e-8 and the implicit Radau at 1e-6 agree on
a smooth signal. The traction/braking example runs
at the tolerance that shows what is true.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np

import raildyn as rd

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "scenarios" / "traction_braking.toml"


def _coasting_force(rtol: float) -> np.ndarray:
    scenario = rd.scenarios.TorqueSequence(24.0, [(0.0, 5000.0), (0.3, 5000.0), (0.3, 0.0)])
    results = rd.simulate(
        rd.vehicles.wheelset_in_bogie(), scenario, t_end=0.7, output_interval=0.001, rtol=rtol
    )
    keep = results.time > 0.5  # coasting, 0.2 s after the torque was removed
    return results.series("longitudinal creep force", "right")[keep]


def test_traction_braking_example_resolves_the_creep_force_while_coasting():
    rtol = tomllib.loads(EXAMPLE.read_text())["simulation"].get("rtol", 1e-6)
    force = _coasting_force(rtol)
    # second differences: a smooth signal (the 24 Hz frame mode, tens of N) changes them
    # by ~(2 pi 24 Hz)^2 A dt^2 < 1 N; noise at the sampling rate by about its amplitude
    roughness = np.sqrt(np.mean(np.diff(force, 2) ** 2))
    assert roughness < 2.0  # N; 17 N at rtol = 1e-6
