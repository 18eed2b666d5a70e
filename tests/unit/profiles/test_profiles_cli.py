"""``raildyn profile show`` writes the profile and derivative figures."""

from __future__ import annotations

from typer.testing import CliRunner

from raildyn.cli import app


def test_show_writes_two_pngs(tmp_path):
    result = CliRunner().invoke(app, ["profile", "show", "S1002", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    for suffix in ("profile", "derivatives"):
        png = tmp_path / f"S1002_{suffix}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_show_inclined_rail_and_unknown_name(tmp_path):
    runner = CliRunner()
    result = runner.invoke(
        app, ["profile", "show", "60E1", "--out", str(tmp_path), "--inclination", "0.05"]
    )
    assert result.exit_code == 0, result.output
    result = runner.invoke(app, ["profile", "show", "nonsense", "--out", str(tmp_path)])
    assert result.exit_code == 1
    assert "neither a built-in profile" in result.output
