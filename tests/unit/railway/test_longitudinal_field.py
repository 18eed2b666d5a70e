"""The longitudinal body-force field of the wheelset-in-bogie model (issue 13): a uniform
``g_x`` (m/s^2) on the wheelset and the frame accelerates both at ``g_x`` from pure
rolling (no creep force there yet), and the static equilibrium is the one without it."""

import numpy as np
import pytest

from raildyn.railway.vehicles import wheelset_in_bogie

FIELD = 1.05  # m/s^2


@pytest.fixture(scope="module")
def models():
    plain = wheelset_in_bogie()
    return plain, plain.rebuild(longitudinal_field=FIELD)


def test_field_accelerates_wheelset_and_frame_alike_from_pure_rolling(models):
    plain, pushed = models
    y0 = pushed.initial_state(20.0)
    n_q = pushed.system.n_q + pushed.system.n_s
    accel = pushed.system.rhs(0.0, y0)[n_q:]
    accel_plain = plain.system.rhs(0.0, plain.initial_state(20.0))[n_q:]
    for body in ("wheelset", "bogie_frame"):
        x = pushed.coordinates(body).start
        assert accel[x] - accel_plain[x] == pytest.approx(FIELD, rel=1e-6)


def test_static_equilibrium_is_the_one_without_the_field(models):
    plain, _ = models
    fresh = wheelset_in_bogie(longitudinal_field=FIELD)  # not rebuilt: its own equilibrium
    for a, b in zip(plain.static_state(), fresh.static_state(), strict=True):
        np.testing.assert_array_equal(a, b)
