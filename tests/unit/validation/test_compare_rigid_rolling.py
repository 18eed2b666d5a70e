"""studies.compare.rigid_rolling_speed follows the scenario's torque_at(t), steps included.

The reference traction/braking sequence has two points at 15 s, 21 s and 31 s; sorting the
points as (t, M) pairs used to swap them (the torque stayed on after 15 s and 31 s).
"""

import pytest

from raildyn.scenarios.config import validate_scenario
from raildyn.studies.compare import rigid_rolling_speed

ACCELERATION = 5000 / 0.425 / (11200 + 112 / 0.425**2)  # 0.99532 m/s^2


def reference_sequence():
    return validate_scenario(
        {
            "scenario": {
                "type": "torque_sequence",
                "initial_speed": 10.0,
                "torque": [
                    [0, 5000],
                    [15, 5000],
                    [15, 0],
                    [21, 0],
                    [21, -5000],
                    [31, -5000],
                    [31, 0],
                ],
            },
            "simulation": {"t_end": 35.0, "output_interval": 0.01},
        }
    )


@pytest.mark.parametrize(
    ("time", "speed"),
    [
        (7.5, 10.0 + 7.5 * ACCELERATION),
        (15.0, 10.0 + 15.0 * ACCELERATION),
        (18.0, 10.0 + 15.0 * ACCELERATION),  # coasting: no torque between 15 and 21 s
        (26.0, 10.0 + 10.0 * ACCELERATION),  # braking from 21 s
        (31.0, 10.0 + 5.0 * ACCELERATION),
        (35.0, 10.0 + 5.0 * ACCELERATION),  # no torque after 31 s
    ],
)
def test_reference_sequence_speeds(time, speed):
    import numpy as np

    t, v = rigid_rolling_speed(reference_sequence(), 35.0)
    assert np.interp(time, t, v) == pytest.approx(speed, rel=1e-9)


def test_linear_ramp_of_torque_integrates_exactly():
    import numpy as np

    config = validate_scenario(
        {
            "scenario": {
                "type": "torque_sequence",
                "initial_speed": 20.0,
                "torque": [[0, 0], [4, 4000]],
            },
            "simulation": {"t_end": 4.0, "output_interval": 0.01},
        }
    )
    _, v = rigid_rolling_speed(config, 4.0)
    # torque 1000 t (N m): V(4) = 20 + (1000 x 4^2 / 2) / (r0 M')
    expected = 20.0 + 0.5 * 4.0 * 4000.0 / (0.425 * (11200 + 112 / 0.425**2))
    assert v[-1] == pytest.approx(expected, rel=1e-12)
    assert np.all(np.diff(v) >= 0.0)
