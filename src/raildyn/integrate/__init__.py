"""raildyn.integrate: consistent initial conditions, stabilized integration, events."""

from raildyn.integrate.events import (
    Event,
    angular_velocity_event,
    coordinate_event,
    velocity_event,
)
from raildyn.integrate.initial import (
    consistent_initial_state,
    consistent_velocities,
    solve_positions,
    static_equilibrium,
)
from raildyn.integrate.projection import (
    constraint_violation,
    project_positions,
    project_velocities,
)
from raildyn.integrate.solver import METHODS, OWN_METHODS, SimulationResult, simulate

__all__ = [
    "METHODS",
    "OWN_METHODS",
    "Event",
    "SimulationResult",
    "angular_velocity_event",
    "consistent_initial_state",
    "consistent_velocities",
    "constraint_violation",
    "coordinate_event",
    "project_positions",
    "project_velocities",
    "simulate",
    "solve_positions",
    "static_equilibrium",
    "velocity_event",
]
