"""raildyn.multibody: rigid bodies in an inertial frame, constraints, forces, the augmented system.

Railway-agnostic. Coordinates ``q = [R, theta]`` per body (Euler parameters),
massless surface parameters ``s`` owned by constraints, multipliers per
constraint. See ``docs/multibody.md`` for the formulation.
"""

from raildyn.multibody.bodies import RigidBody
from raildyn.multibody.constraints import (
    Constraint,
    EulerParameterNorm,
    FixedToGround,
    PointOnSurface,
    PrescribedVelocity,
    RotationLock,
    SphericalJoint,
)
from raildyn.multibody.finite_difference import assert_constraint_derivatives, check_constraint
from raildyn.multibody.forces import (
    AxisTorque,
    ForceElement,
    Gravity,
    LinearSpringDamper,
    PointForce,
    gravity,
    point_force_to_generalized,
)
from raildyn.multibody.system import MultibodySystem

__all__ = [
    "AxisTorque",
    "Constraint",
    "EulerParameterNorm",
    "FixedToGround",
    "ForceElement",
    "Gravity",
    "LinearSpringDamper",
    "MultibodySystem",
    "PointForce",
    "PointOnSurface",
    "PrescribedVelocity",
    "RigidBody",
    "RotationLock",
    "SphericalJoint",
    "assert_constraint_derivatives",
    "check_constraint",
    "gravity",
    "point_force_to_generalized",
]
