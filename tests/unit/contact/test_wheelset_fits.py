"""Issue 12, item 2: a wheelset whose flanges cannot pass between the rails is an error."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from raildyn.cli import app
from raildyn.contact.geometry import ContactGeometry
from raildyn.contact.layout import WheelsetProfiles, check_wheelset_fits, flange_face
from raildyn.errors import ParameterError
from raildyn.profiles import library
from raildyn.railway import reference_case as ref
from raildyn.railway.vehicles import wheelset_in_bogie


def _wheels(back_to_back):
    return WheelsetProfiles.from_back_to_back(
        library.get("reference_wheel"), back_to_back, ref.REFERENCE_NOMINAL_RADIUS
    )


def test_flange_face_of_the_reference_wheel_matches_its_flange_clearance():
    # Flange faces 2 (c + u_g) apart; half the difference to the gauge is the lateral
    # play to flange contact, 9.47 mm by the rigid geometry (the tape circle does not
    # rest exactly at the top of rail, hence the 1 mm tolerance).
    wheels = _wheels(ref.REFERENCE_BACK_TO_BACK)
    u_g = flange_face(wheels.wheel, 0.014)
    play = ref.REFERENCE_GAUGE / 2.0 - (wheels.tape_circle_offset + u_g)
    assert play == pytest.approx(9.47e-3, abs=1e-3)


def test_back_to_back_too_wide_for_the_gauge_names_both_numbers():
    with pytest.raises(ParameterError) as info:
        ContactGeometry(ref.reference_track(), _wheels(1.100))
    text = str(info.value)
    assert "wheelset.back_to_back = '1100 mm'" in text and "gauge 1067 mm" in text
    with pytest.raises(ParameterError, match="cannot sit between the rails"):
        wheelset_in_bogie(wheelset_profiles=_wheels(1.100))


def test_reference_wheelset_fits():
    check_wheelset_fits(ref.reference_track(), _wheels(ref.REFERENCE_BACK_TO_BACK))


def test_cli_geometry_back_to_back_1100_is_an_error(tmp_path):
    result = CliRunner().invoke(app, ["geometry", "--back-to-back", "1100", "--out", str(tmp_path)])
    assert result.exit_code != 0
    assert "1100 mm" in result.output and "1067 mm" in result.output
    assert not (tmp_path / "conicity.csv").exists()
