"""raildyn.scenarios: what drives a run (speed, torque, disturbance) and scenario files.

* :mod:`~raildyn.scenarios.definitions`: scenario objects (:class:`ConstantSpeed`,
  :class:`TorqueSequence`, :func:`HeavyBraking`) and lateral track disturbances
  (:class:`LateralKink`, :class:`LateralBump`), the thesis's reference runs.
* :mod:`~raildyn.scenarios.summaries`: the numbers a torque or braking run is judged by.
* :mod:`~raildyn.scenarios.config`: the validated TOML scenario file.
"""

from raildyn.scenarios.definitions import (
    ConstantSpeed,
    FrictionBraking,
    HeavyBraking,
    LateralBump,
    LateralKink,
    PiecewiseLinearTorque,
    TorqueSequence,
    braking_from,
    disturbance_from_config,
    reference_disturbance,
    reference_scenarios,
    reference_traction_braking,
    scenario_from_config,
    traction_from,
)

__all__ = [
    "ConstantSpeed",
    "FrictionBraking",
    "HeavyBraking",
    "LateralBump",
    "LateralKink",
    "PiecewiseLinearTorque",
    "TorqueSequence",
    "braking_from",
    "disturbance_from_config",
    "reference_disturbance",
    "reference_scenarios",
    "reference_traction_braking",
    "scenario_from_config",
    "traction_from",
]
