"""Issue 12, item 2: lengths in the wrong unit and rows out of order in profile files."""

from __future__ import annotations

import numpy as np
import pytest
from typer.testing import CliRunner

from raildyn.cli import app
from raildyn.errors import ProfileError
from raildyn.profiles import library
from raildyn.profiles.io import read_profile

runner = CliRunner()


def _write(path, lateral, height, kind="wheel"):
    rows = "\n".join(f"{u:.9g},{f:.9g}" for u, f in zip(lateral, height, strict=True))
    path.write_text(f"# kind: {kind}\n{rows}\n")
    return path


def _reference(name):
    profile = library.get(name)
    step = max(1, profile.lateral.size // 200)
    return profile.lateral[::step], profile.height[::step]


def test_wheel_in_metres_read_as_mm_is_an_error_that_suggests_metres(tmp_path):
    u, f = _reference("reference_wheel")
    path = _write(tmp_path / "wheel_in_metres.csv", u, f)  # metres, read as mm by default
    with pytest.raises(ProfileError) as info:
        read_profile(path, kind="wheel")
    text = str(info.value)
    assert "0.1265 mm wide" in text and "lengths read in mm" in text
    assert "are the file's lengths in m?" in text


def test_cli_profile_show_wheel_in_metres(tmp_path):
    u, f = _reference("reference_wheel")
    path = _write(tmp_path / "wheel_in_metres.csv", u, f)
    result = runner.invoke(
        app, ["profile", "show", str(path), "--kind", "wheel", "--out", str(tmp_path)]
    )
    assert result.exit_code == 1
    assert "--units m" in result.output
    result = runner.invoke(
        app, ["profile", "show", str(path), "--units", "m", "--out", str(tmp_path / "ok")]
    )
    assert result.exit_code == 0, result.output


def test_rail_in_mm_read_as_metres_is_an_error(tmp_path):
    u, f = _reference("reference_rail")
    path = _write(tmp_path / "rail.csv", u * 1e3, f * 1e3, kind="rail")
    with pytest.raises(ProfileError, match="are the file's lengths in mm"):
        read_profile(path, units="m")
    assert read_profile(path).kind.value == "rail"  # the same file read in mm is fine


def test_points_out_of_order_are_reported_in_mm_as_written(tmp_path):
    u, f = _reference("reference_wheel")
    u_mm, f_mm = np.round(u * 1e3, 3), np.round(f * 1e3, 3)
    k = int(np.argmin(np.abs(u_mm + 15.0)))  # a tread point near -15 mm
    u_mm[[k, k + 1]] = u_mm[[k + 1, k]]
    f_mm[[k, k + 1]] = f_mm[[k + 1, k]]
    path = _write(tmp_path / "swapped.csv", u_mm, f_mm)
    with pytest.raises(ProfileError) as info:
        read_profile(path, kind="wheel")
    text = str(info.value)
    assert f"lateral coordinate {u_mm[k + 1]:.6g} mm goes backwards" in text or (
        f"lateral coordinate {u_mm[k]:.6g} mm goes backwards" in text
    )
    assert "000" not in text.split("goes backwards")[0][-12:]
