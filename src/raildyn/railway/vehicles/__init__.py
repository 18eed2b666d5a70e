"""Vehicle models built from the multibody core and the wheel/rail contact."""

from raildyn.railway.vehicles.parameters import (
    RigidBodyInertia,
    SpringDamper,
    Suspension,
    WheelsetInBogieParameters,
)
from raildyn.railway.vehicles.wheelset_in_bogie import WheelsetInBogie, wheelset_in_bogie

__all__ = [
    "RigidBodyInertia",
    "SpringDamper",
    "Suspension",
    "WheelsetInBogie",
    "WheelsetInBogieParameters",
    "wheelset_in_bogie",
]
