"""The animation of a run: frames, contact markers on the profiles, files, bad input."""

from __future__ import annotations

import numpy as np
import pytest

from raildyn.errors import ParameterError
from raildyn.results import Results
from raildyn.results import animation as anim
from raildyn.results.cross_section import (
    CrossSection,
    distance_to_curve,
    missing_attrs,
    required_attrs,
)
from raildyn.results.variables import CONTACTS


@pytest.fixture(scope="module")
def kinked_run():
    """0.4 s of the reference case at 25 m/s over a 5 mm kink at 2 m (reached at 0.08 s)."""
    import raildyn as rd

    scenario = rd.scenarios.ConstantSpeed(
        speed=25.0, disturbance=rd.scenarios.LateralKink(0.005, at=2.0)
    )
    return rd.simulate(rd.vehicles.wheelset_in_bogie(), scenario, t_end=0.4)


@pytest.fixture(scope="module")
def frames(kinked_run):
    return anim.WheelsetFrames(kinked_run, dpi=40)


def test_frames_have_the_size_of_the_figure(frames, kinked_run):
    width, height = (frames.fig.get_size_inches() * 40).round().astype(int)
    first, later = frames.image(0), frames.image(len(kinked_run) - 1)
    assert first.shape == later.shape == (height, width, 4)
    assert np.any(first != later)  # the wheelset, the cursor and the title moved


def test_contact_markers_sit_on_the_drawn_profiles(frames, kinked_run):
    shift = kinked_run.series("rail lateral displacement", "left")
    assert shift[-1] == pytest.approx(0.005)  # the rails have moved with the kink
    for k in (0, 10, 25, len(kinked_run) - 1):
        frames.draw(k)
        for label in CONTACTS:
            point = np.ravel(frames.zoom_contact[label].get_data())
            for curve in (frames.zoom_rail[label], frames.zoom_wheel[label]):
                y, z = curve.get_xydata().T
                assert distance_to_curve(y, z, point) < 0.01, (k, label)  # mm


def test_force_arrows_start_at_the_contact_and_scale_with_the_normal_force(frames):
    frames.draw(20)
    for j, label in enumerate(CONTACTS):
        arrows = frames.zoom_arrows[label]
        point = np.ravel(frames.zoom_contact[label].get_data())
        assert np.allclose(arrows.get_offsets(), point)
        length = np.hypot(arrows.U[0], arrows.V[0])
        assert length == pytest.approx(frames.normal[20, j] * frames.force_scale)
        assert arrows.V[0] > 0.0  # the rail pushes the wheel up


def test_frames_follow_the_stated_frame_rate():
    time = np.arange(0.0, 10.0 + 1e-9, 0.01)
    every = anim.frame_indices(time, fps=10.0)
    assert np.allclose(np.diff(time[every]), 0.1)
    assert time[every[-1]] == pytest.approx(10.0)
    assert anim.frame_indices(time, fps=10.0, playback=2.0).size == every.size // 2 + 1
    assert anim.frame_indices(time, fps=10.0, max_frames=20).size == 20
    with pytest.raises(ParameterError, match="fps"):
        anim.frame_indices(time, fps=0.0)


def test_gif_holds_the_frames(kinked_run, tmp_path):
    from PIL import Image

    out = kinked_run.animate(tmp_path / "run.gif", fps=20.0, max_frames=4, dpi=30)
    with Image.open(out) as gif:
        assert gif.n_frames == 4
        assert gif.size == tuple((np.array([12.0, 6.4]) * 30).round().astype(int))
    assert not list(tmp_path.glob(".*partial*"))


def test_profiles_and_rail_shifts_survive_the_netcdf_file(kinked_run, tmp_path):
    path = kinked_run.to_netcdf(tmp_path / "run.nc")
    back = Results.from_netcdf(path)
    assert missing_attrs(back.attrs) == []
    before = CrossSection.from_attrs(kinked_run.attrs).sides["left"]
    after = CrossSection.from_attrs(back.attrs).sides["left"]
    assert np.allclose(before.rail_y, after.rail_y) and np.allclose(before.rail_z, after.rail_z)
    assert "rail lateral displacement" in back


def _track_following_like(kinked_run) -> Results:
    """Results as the TFR model writes them: no vertical positions, no profiles."""
    dropped = ["wheelset_vertical_displacement", "contact_vertical_position"]
    dataset = kinked_run.dataset.drop_vars(dropped)
    dataset.attrs = {k: v for k, v in dataset.attrs.items() if k not in required_attrs()}
    return Results(dataset)


def test_missing_variables_and_profiles_are_named(kinked_run):
    with pytest.raises(ParameterError) as error:
        anim.WheelsetFrames(_track_following_like(kinked_run))
    message = str(error.value)
    assert "wheelset_vertical_displacement" in message
    assert "contact_vertical_position" in message
    assert "cross_section_*" in message
    assert "normal_force" not in message


def test_a_track_following_run_is_refused_naming_what_it_lacks():
    from raildyn.tfr.model import TFRModel
    from raildyn.tfr.simulate import initial_state, simulate_tfr
    from raildyn.tfr.tables import conical_table

    tfr = simulate_tfr(TFRModel(conical_table(0.054)), 15.0, 0.1, initial=initial_state(0.002))
    with pytest.raises(ParameterError, match="cannot be animated") as error:
        anim.check_animatable(tfr)
    for name in ("wheelset_vertical_displacement", "contact_vertical_position", "cross_section_"):
        assert name in str(error.value)


def test_one_missing_profile_attribute_is_named(kinked_run):
    dataset = kinked_run.dataset.copy()
    dataset.attrs = {k: v for k, v in dataset.attrs.items() if k != "cross_section_cant_angle"}
    with pytest.raises(ParameterError, match="attributes cross_section_cant_angle "):
        anim.check_animatable(Results(dataset))


def test_partial_results_missing_one_variable_name_it(kinked_run, tmp_path):
    partial = Results(kinked_run.dataset.drop_vars(["lateral_creep_force"]))
    with pytest.raises(ParameterError, match=r"missing variables lateral_creep_force \("):
        partial.animate(tmp_path / "x.gif")
    assert not (tmp_path / "x.gif").exists()


def test_mp4_without_ffmpeg_says_so_and_offers_gif(kinked_run, tmp_path, monkeypatch):
    monkeypatch.setattr(anim, "ffmpeg_executable", lambda: None)
    with pytest.raises(ParameterError, match="ffmpeg") as error:
        kinked_run.animate(tmp_path / "run.mp4")
    assert "run.gif" in str(error.value)


def test_unknown_format_and_bad_exaggeration_are_refused(kinked_run, tmp_path):
    with pytest.raises(ParameterError, match=r"\.gif, \.mp4"):
        kinked_run.animate(tmp_path / "run.avi")
    with pytest.raises(ParameterError, match="exaggeration"):
        kinked_run.animate(tmp_path / "run.gif", exaggeration=0.5)


@pytest.mark.skipif(anim.ffmpeg_executable() is None, reason="no ffmpeg on this machine")
def test_mp4_is_written_when_ffmpeg_is_there(kinked_run, tmp_path):
    out = kinked_run.animate(tmp_path / "run.mp4", max_frames=3, dpi=30)
    assert out.stat().st_size > 1000
