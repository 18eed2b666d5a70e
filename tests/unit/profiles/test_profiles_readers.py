"""Readers and writers: the benchmark files agree, round trips are exact, bad files are named."""

from __future__ import annotations

import numpy as np
import pytest

from raildyn.errors import ProfileError
from raildyn.profiles import library
from raildyn.profiles.io import read_profile, write_csv, write_miniprof, write_profile
from raildyn.profiles.io.miniprof import parse_miniprof
from raildyn.profiles.io.simpack import parse_simpack
from raildyn.profiles.profile import ProfileKind


def test_active_ban_points_are_the_prr_points_mirrored(data_dir):
    folder = data_dir / "contact_mbench"
    x, y, _, header = parse_miniprof(folder / "MBench_UIC60_v3.ban", "ban")
    py, pz, _, _ = parse_simpack(folder / "MBench_UIC60_v3.prr", "prr")
    assert header["XYPoints"] == "495"
    assert x.size == 476 and header["inactive_rows"] == 19
    prr = {(a, b) for a, b in zip(-py, pz, strict=True)}
    assert all((a, b) in prr for a, b in zip(x, y, strict=True))


def test_ban_and_prr_give_the_same_profile(data_dir):
    folder = data_dir / "contact_mbench"
    ban = read_profile(folder / "MBench_UIC60_v3.ban")
    prr = read_profile(folder / "MBench_UIC60_v3.prr")
    assert ban.kind == prr.kind == ProfileKind.RAIL
    np.testing.assert_array_equal(ban.lateral, prr.lateral)
    np.testing.assert_array_equal(ban.height, prr.height)
    # Internal convention: top at f = 0, gauge face (the longer side of the
    # head canted towards the track centre) at negative u, 20 mm kept below the top.
    assert prr.height.max() == 0.0
    assert prr.lateral[0] == pytest.approx(-0.04323, abs=1e-5)
    assert prr.height[0] == pytest.approx(-0.020, abs=1e-3)


def test_simpack_wheel_mirror_and_type(data_dir):
    wheel = read_profile(data_dir / "contact_mbench" / "MBench_S1002_v3.prw")
    assert wheel.kind == ProfileKind.WHEEL  # from "type = 1"
    # mirror.y = 1: the flange (file y > 0) ends at negative u; z is the radius increase.
    assert wheel.lateral[0] < -0.069 and wheel.lateral[-1] == pytest.approx(0.060, abs=1e-3)
    assert wheel.height.max() == pytest.approx(0.028, abs=1e-5)


def test_old_miniprof_wheel_parses(data_dir):
    wheel = read_profile(data_dir / "contact_mbench" / "avg_wheel_miniprof_example.whl")
    assert wheel.kind == ProfileKind.WHEEL
    assert wheel.metadata["miniprof"]["variant"] == "old"
    assert wheel.metadata["miniprof_header_lines"][0].startswith("MINIPROF")
    # A worn 1:20 tread through the tape circle 70 mm from the flange back.
    assert float(wheel(0.0)) == pytest.approx(0.0, abs=1e-4)
    assert float(wheel(0.010, 1)) == pytest.approx(-0.05, abs=0.01)
    assert 0.024 < wheel.height.max() < 0.029
    # The vertical field-side face (X = 139.7 mm repeated) is cut off.
    assert wheel.metadata["trim"]["trimmed_points"] > 0
    assert wheel.domain[1] < 0.0697


def _assert_same_points(again, original):
    assert again.kind == original.kind
    np.testing.assert_array_equal(again.lateral, original.lateral)
    np.testing.assert_array_equal(again.height, original.height)
    u = np.linspace(*original.domain, 101)
    np.testing.assert_array_equal(again(u), original(u))


@pytest.mark.parametrize("name", ["MBench_UIC60_v3", "MBench_S1002_v3", "RUIC519A", "SUIC519A"])
def test_csv_round_trip_is_exact(tmp_path, name):
    original = library.get(name)
    _assert_same_points(read_profile(write_profile(original, tmp_path / "copy.csv")), original)


@pytest.mark.parametrize("name", ["MBench_UIC60_v3", "SUIC519A"])
def test_miniprof_rail_round_trip_is_exact(tmp_path, name):
    original = library.get(name)
    _assert_same_points(read_profile(write_profile(original, tmp_path / "copy.ban")), original)


def test_miniprof_wheel_round_trip_is_exact(tmp_path, data_dir):
    original = read_profile(data_dir / "contact_mbench" / "avg_wheel_miniprof_example.whl")
    again = read_profile(write_profile(original, tmp_path / "copy.whl"))
    _assert_same_points(again, original)
    # A wheel from another datum: MiniProf measures X from the flange back, and
    # (X - 70) / 1000 cannot hit every double; the points agree to rounding.
    other = library.get("RUIC519A")
    again = read_profile(write_profile(other, tmp_path / "other.whl"), kind="wheel")
    np.testing.assert_allclose(again.lateral, other.lateral, rtol=0, atol=2e-17)
    np.testing.assert_array_equal(again.height, other.height)


def test_round_trip_of_generated_profile_is_within_rounding(tmp_path):
    original = library.get("S1002")
    again = read_profile(write_csv(original, tmp_path / "s1002.csv"))
    assert again.name == "S1002"
    assert again.metadata["flange_back_to_tape_circle"] == pytest.approx(0.070)
    np.testing.assert_allclose(again.lateral, original.lateral, rtol=3e-16, atol=0)
    np.testing.assert_allclose(again.height, original.height, rtol=3e-16, atol=1e-30)


def test_miniprof_writer_refuses_the_wrong_extension(tmp_path):
    with pytest.raises(ProfileError, match=r"\.ban"):
        write_profile(library.get("60E1"), tmp_path / "rail.whl")
    assert write_miniprof(library.get("60E1"), tmp_path / "rail.ban").is_file()


def _rows(n=20, start=-20.0, step=2.0):
    return [f"{start + i * step:.3f},{-0.001 * (start + i * step) ** 2:.6f}" for i in range(n)]


@pytest.mark.parametrize(
    ("content", "line", "message"),
    [
        ("", None, "empty|no profile points"),
        ("\n".join([*_rows(5), "1.0,abc", *_rows(10, 20.0)]), 6, "'abc' is not a number"),
        ("\n".join(_rows(8)), None, "at least 10 points"),
        ("\n".join([*_rows(12)[:7], "-5.0,nan", *_rows(12)[8:]]), 8, "finite"),
        ("\n".join([*_rows(12)[:6], "-16.0,-0.256", *_rows(12)[7:]]), 6, "line 7.*out of order"),
        ("\n".join([*_rows(5), "3.0", *_rows(10, 20.0)]), 6, "two columns"),
    ],
    ids=["empty", "non-numeric", "few-points", "nan", "out-of-order", "one-column"],
)
def test_bad_plain_files_name_the_file_and_line(tmp_path, content, line, message):
    path = tmp_path / "bad.csv"
    path.write_text(content)
    with pytest.raises(ProfileError, match=message) as caught:
        read_profile(path, kind="rail")
    assert caught.value.source == str(path)
    assert caught.value.line == line
    assert str(path) in str(caught.value)
    if line is not None:
        assert f"line {line}" in str(caught.value)


def test_bad_miniprof_and_simpack_rows_name_the_line(tmp_path, data_dir):
    text = (data_dir / "contact_mbench" / "MBench_UIC60_v3.ban").read_text().splitlines()
    text[40] = "  1.0E+01\tx.5"
    bad = tmp_path / "bad.ban"
    bad.write_text("\n".join(text))
    with pytest.raises(ProfileError, match="line 41"):
        read_profile(bad)
    text = (data_dir / "contact_mbench" / "MBench_UIC60_v3.prr").read_text().splitlines()
    row = next(i for i, t in enumerate(text) if t.startswith("-4.3704"))
    text[row + 3] = "nan 1.0"
    bad = tmp_path / "bad.prr"
    bad.write_text("\n".join(text))
    with pytest.raises(ProfileError, match=f"line {row + 4}"):
        read_profile(bad)
    empty = tmp_path / "empty.whl"
    empty.write_text("\n\n")
    with pytest.raises(ProfileError, match="empty"):
        read_profile(empty)


def test_plain_reader_orientation_and_units(tmp_path):
    u = np.linspace(-0.03, 0.03, 61)
    f = -(u**2) / 0.6  # a 300 mm crown
    path = tmp_path / "crown.txt"
    # Metres, lateral growing towards the gauge side, z down.
    path.write_text(
        "\n".join(f"{-a!r} {-b!r}" for a, b in zip(u.tolist(), f.tolist(), strict=True))
    )
    rail = read_profile(path, kind="rail", units="m", mirror_lateral=True, height_down=True)
    np.testing.assert_allclose(rail.lateral, u, atol=1e-15)
    np.testing.assert_allclose(rail.height, f, atol=1e-15)
    assert float(rail(0.01, 2)) == pytest.approx(-1 / 0.3, rel=1e-6)


def test_kind_comes_from_extension_or_argument(tmp_path):
    path = tmp_path / "p.txt"
    path.write_text("\n".join(_rows(20, step=4.0)))  # 76 mm wide: a plausible wheel
    with pytest.raises(ProfileError, match="kind='wheel'"):
        read_profile(path)
    assert read_profile(path, kind="wheel").kind == ProfileKind.WHEEL
    with pytest.raises(ProfileError, match="no such file"):
        read_profile(tmp_path / "missing.ban")


def test_simpack_flags_and_units(tmp_path):
    # A wheel in metres, mirrored and inverted: the reader must undo both.
    u = np.linspace(-0.02, 0.04, 31)
    f = -u / 20.0
    rows = "\n".join(
        f"{-a!r} {b!r}" for a, b in zip(u[::-1].tolist(), f[::-1].tolist(), strict=True)
    )
    path = tmp_path / "cone.prw"
    path.write_text(
        "header.begin\n type = 1\nheader.end\nspline.begin\n mirror.y = 1 ! comment\n"
        f" inversion = 1\n units.len.f = 1.0\n point.begin\n{rows}\n point.end\nspline.end\n"
    )
    wheel = read_profile(path)
    np.testing.assert_array_equal(wheel.lateral, u)
    np.testing.assert_array_equal(wheel.height, f)
    path.write_text(path.read_text().replace("units.len.f = 1.0", "rotate = 0.1"))
    with pytest.raises(ProfileError, match="rotate"):
        read_profile(path)
