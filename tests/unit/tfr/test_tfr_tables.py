"""Contact tables: the conical analytical table and the quintic interpolation."""

import numpy as np
import pytest

from raildyn.errors import ContactError, ParameterError
from raildyn.tfr.tables import CHANNELS, ContactTable, conical_table


def test_conical_table_reproduces_linear_rolling_radius_difference():
    table = conical_table(0.054, nominal_radius=0.425, half_contact_distance=0.57)
    y = np.linspace(-0.009, 0.009, 37)
    # r_left - r_right = 2 lambda y exactly for a cone (the interpolant is exact on lines)
    np.testing.assert_allclose(table.rolling_radius_difference(y), 2 * 0.054 * y, atol=1e-15)
    assert table.linear_conicity() == pytest.approx(0.054, rel=1e-12)
    assert table.half_contact_distance() == pytest.approx(0.57, rel=1e-15)


def test_quintic_interpolation_of_a_smooth_channel_and_its_slope():
    # A channel varying as sin(k y) on 41 rows: a quintic spline's error is O(h^6).
    y = np.linspace(-0.01, 0.01, 41)
    k = 150.0
    values = np.ones((len(CHANNELS), y.size))
    values[0] = 0.425 + 1e-3 * np.sin(k * y)
    table = ContactTable(y, values, nominal_radius=0.425, wheel_load=5e4)
    probe = 0.00337
    value, slope = table.evaluate(probe)
    assert value[0] == pytest.approx(0.425 + 1e-3 * np.sin(k * probe), abs=1e-10)
    assert slope[0] == pytest.approx(1e-3 * k * np.cos(k * probe), rel=1e-6)


def test_shift_outside_the_table_names_the_shift():
    table = conical_table(0.05, shift_limit=0.008)
    with pytest.raises(ContactError, match=r"9\.000 mm"):
        table.evaluate(0.009)


def test_bad_tables_raise_parameter_errors_naming_the_field():
    with pytest.raises(ParameterError, match="conicity"):
        conical_table(-0.1)
    y = np.linspace(-0.01, 0.01, 11)
    values = np.ones((len(CHANNELS), y.size))
    values[3, 4] = np.nan
    with pytest.raises(ParameterError, match="contact_angle_left"):
        ContactTable(y, values, nominal_radius=0.425, wheel_load=5e4)
    with pytest.raises(ParameterError, match=r"table\.values"):
        ContactTable(y, values[:-1], nominal_radius=0.425, wheel_load=5e4)
    with pytest.raises(ParameterError, match="channel"):
        conical_table(0.05)("no_such_channel", 0.0)


def test_table_from_geometry_of_a_coned_wheel_has_its_cone_and_the_reference_contact():
    from raildyn.contact.layout import Track, WheelsetProfiles
    from raildyn.profiles.library.generators import conical_wheel, rail_head_from_arcs
    from raildyn.tfr.tables import table_from_geometry

    track = Track(rail_head_from_arcs(), gauge=1.067, inclination=1 / 20)
    wheelset = WheelsetProfiles.from_back_to_back(conical_wheel(), 1.0, nominal_radius=0.425)
    table = table_from_geometry(track, wheelset, 54_936.0, shift_limit=0.002, step=0.5e-3)
    value, _ = table.evaluate(0.0)
    index = {name: i for i, name in enumerate(CHANNELS)}
    # a 1:20 cone on a 1:20 inclined rail touches at the crown: contact angle atan(1/20)
    assert value[index["contact_angle_left"]] == pytest.approx(np.arctan(1 / 20), abs=1e-3)
    assert value[index["contact_angle_right"]] == pytest.approx(
        value[index["contact_angle_left"]], rel=1e-9
    )
    # symmetric wheelset, centred: equal radii, no roll
    assert value[index["rolling_radius_left"]] == pytest.approx(
        value[index["rolling_radius_right"]], rel=1e-12
    )
    assert abs(value[index["roll"]]) < 1e-12
    # Kalker coefficients are those of the table E.3 for this ellipse at nu = 0.3
    from raildyn.contact.kalker import kalker_coefficients

    ratio = value[index["semi_axis_a_left"]] / value[index["semi_axis_b_left"]]
    assert value[index["c11_left"]] == pytest.approx(kalker_coefficients(ratio, 0.3)[0])
