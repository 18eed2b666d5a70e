"""Reference-case parameters and their validation."""

import pytest

from raildyn.errors import ParameterError
from raildyn.railway.vehicles.parameters import (
    RigidBodyInertia,
    SpringDamper,
    Suspension,
    WheelsetInBogieParameters,
)


def test_defaults_are_tables_4_1_and_4_2():
    p = WheelsetInBogieParameters()
    assert (p.wheelset.mass, p.bogie_frame.mass) == (1200.0, 10000.0)
    assert p.wheelset.pitch_inertia == 112.0
    assert p.suspension.longitudinal == SpringDamper(20e4, 10e3)
    assert p.suspension.lateral == SpringDamper(8e4, 6e3)
    assert p.suspension.vertical == SpringDamper(5e4, 4e3)
    assert 2 * p.suspension.half_spacing == pytest.approx(0.7)
    assert p.friction == 0.3


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"wheelset": RigidBodyInertia(-1200.0, 720.0, 112.0, 720.0)}, "wheelset.mass"),
        ({"bogie_frame": RigidBodyInertia(1e4, 0.0, 1.0, 1.0)}, "bogie_frame.roll_inertia"),
        ({"wheelset": RigidBodyInertia(1200.0, 10.0, 10.0, 720.0)}, "wheelset.inertia"),
        (
            {"suspension": Suspension(lateral=SpringDamper(-8e4, 6e3))},
            "suspension.lateral.stiffness",
        ),
        ({"friction": 0.0}, "friction"),
        ({"friction": float("nan")}, "friction"),
    ],
)
def test_bad_parameters_are_named(kwargs, field):
    with pytest.raises(ParameterError) as info:
        WheelsetInBogieParameters(**kwargs)
    assert info.value.name == field


def test_with_changes_validates_and_rejects_unknown_fields():
    p = WheelsetInBogieParameters().with_changes(friction=0.1)
    assert p.friction == 0.1
    with pytest.raises(ParameterError, match="frictoin"):
        WheelsetInBogieParameters().with_changes(frictoin=0.1)
