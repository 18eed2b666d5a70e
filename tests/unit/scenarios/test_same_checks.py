"""Issue 12, item 5: the Python classes check what the scenario files check."""

from __future__ import annotations

import numpy as np
import pytest

import raildyn as rd
from raildyn.errors import ParameterError
from raildyn.railway.vehicles.parameters import WheelsetInBogieParameters
from raildyn.scenarios.config import ScenarioFileError, validate_scenario
from raildyn.scenarios.definitions import LateralKink, TorqueSequence
from raildyn.studies.sweep import speed_sweep

SIMULATION = {"t_end": 1.0, "output_interval": 0.01}


def _file(scenario: dict, model: dict | None = None) -> dict:
    data = {"scenario": scenario, "simulation": SIMULATION}
    if model is not None:
        data["model"] = model
    return data


def _kink(**changes) -> dict:
    return {"type": "kink", "amplitude": 0.005, "length": 2.0, "position": 2.0, **changes}


def _speed(value) -> dict:
    return _file({"type": "constant_speed", "speed": value})


def _amplitude(value) -> dict:
    return _file({"type": "constant_speed", "speed": 15.0, "disturbance": _kink(amplitude=value)})


def _length(value) -> dict:
    return _file({"type": "constant_speed", "speed": 15.0, "disturbance": _kink(length=value)})


def _friction(value) -> dict:
    return _file({"type": "constant_speed", "speed": 15.0}, model={"friction": value})


def _torque(value) -> dict:
    return _file({"type": "torque_sequence", "initial_speed": 10.0, "torque": [[0.0, value]]})


CASES = {
    # name: (file maker, Python constructor, values refused, values accepted)
    "speed": (_speed, lambda v: rd.scenarios.ConstantSpeed(v), ["15", True, 0.0, 150.5, np.inf],
              [0.1, 150.0]),
    "amplitude": (_amplitude, lambda v: LateralKink(v, at=20.0), [0.5, -0.051, 0.0, "0.005"],
                  [0.05, -0.05, 0.001]),
    "length": (_length, lambda v: LateralKink(0.005, at=20.0, length=v), [0.0, 1001.0],
               [0.1, 1000.0]),
    "friction": (_friction, lambda v: WheelsetInBogieParameters(friction=v), [1.0, 1.5, 0.0],
                 [0.05, 0.99]),
    "torque": (_torque, lambda v: TorqueSequence(10.0, [(0.0, v)]), [1.5e6, -2e6],
               [1e6, -1e6, 0.0]),
}  # fmt: skip


@pytest.mark.parametrize("name", sorted(CASES))
def test_file_and_python_refuse_and_accept_the_same_values(name):
    make_file, construct, refused, accepted = CASES[name]
    for value in refused:
        with pytest.raises(ScenarioFileError):
            validate_scenario(make_file(value))
        with pytest.raises(ParameterError):
            construct(value)
    for value in accepted:
        validate_scenario(make_file(value))
        construct(value)


def test_speed_given_as_text_is_named_not_a_format_error():
    # Before: "Unknown format code 'g' for object of type 'str'" from describe().
    with pytest.raises(ParameterError, match=r"speed = '15': must be a number in \(0, 150\] m/s"):
        rd.scenarios.ConstantSpeed(speed="15")


def test_kink_of_half_a_metre_is_refused_with_the_key_named():
    with pytest.raises(ParameterError, match=r"disturbance.amplitude = 0.5: must be in \[-0.05"):
        rd.scenarios.LateralKink(0.5, at=2.0)


def test_friction_limit_is_the_same_in_python_and_sweep():
    with pytest.raises(ParameterError, match=r"friction = 1.5: must be in \(0, 1\)"):
        rd.vehicles.wheelset_in_bogie(friction=1.5)
    with pytest.raises(ParameterError, match=r"friction = 1.5"):
        speed_sweep([15.0], t_end=1.0, model_options={"friction": 1.5})


def test_numpy_numbers_are_numbers():
    assert rd.scenarios.ConstantSpeed(np.float64(15.0)).speed == 15.0
    assert rd.scenarios.ConstantSpeed(np.int64(15)).describe() == "constant speed 15 m/s"
