"""raildyn: railway vehicle dynamics in an inertial frame.

Every body is described in the inertial (track) frame, so traction and braking
torques are inputs and the speed, wheel spin, slip and skid are outputs.
"""

from raildyn.conventions import GRAVITY, Side
from raildyn.errors import (
    ConstraintError,
    ContactError,
    IntegrationError,
    ParameterError,
    ProfileError,
    RaildynError,
    ScenarioError,
)

__version__ = "0.1.0"

__all__ = [
    "GRAVITY",
    "ConstraintError",
    "ContactError",
    "IntegrationError",
    "ParameterError",
    "ProfileError",
    "RaildynError",
    "ScenarioError",
    "Side",
    "__version__",
]
