"""The vehicle's creep forces use the friction law of the chosen condition."""

from raildyn.contact.creep import POLACH_CONDITIONS
from raildyn.railway.vehicles import wheelset_in_bogie


def test_polach_condition_brings_its_slip_dependent_friction_law():
    model = wheelset_in_bogie(creep_condition="wet")
    assert model.creep_forces.friction == POLACH_CONDITIONS["wet"].friction
    assert model.creep_forces.friction.kinetic_ratio < 1.0  # falls with slip velocity


def test_default_friction_is_the_constant_coefficient_of_the_parameters():
    model = wheelset_in_bogie(friction=0.1)
    law = model.creep_forces.friction
    assert (law.static, law.kinetic_ratio) == (0.1, 1.0)
