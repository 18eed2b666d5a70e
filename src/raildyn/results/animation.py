"""An animation of a run: the wheelset on its rails, frame by frame, as a GIF or an MP4.

Each frame shows, at one output time,

* the cross-section of the wheelset on both rails with the real profiles to scale
  (the lateral motion optionally exaggerated, the factor written on the frame);
* each contact enlarged, to scale and never exaggerated: rail and wheel profiles,
  the contact point, and the normal and lateral creep forces on the wheel as arrows
  (normal along the rail's normal at the contact point, creep force along its
  tangent, positive towards +y; one force scale for both, the largest normal force
  of the run drawn :data:`ARROW_LENGTH` long);
* a plan view of the wheelset between its rails (lateral displacement and yaw,
  exaggerated by the same factor) with the path of its centre behind it;
* the forward speed and the lateral displacement against time with a cursor.

Views look in the direction of travel, so the left rail is on the left. Long runs
are subsampled: one frame every ``playback / fps`` seconds of simulated time
(nearest output time), at most ``max_frames`` frames. GIFs are written by
matplotlib's :class:`~matplotlib.animation.PillowWriter` (no other tool); MP4s by
ffmpeg, found on the ``PATH`` or given by the optional ``imageio-ffmpeg`` package.
The file is written beside its destination and renamed onto it when complete.
"""

from __future__ import annotations

import contextlib
import os
import shutil
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from raildyn.errors import ParameterError
from raildyn.results.cross_section import (
    CrossSection,
    curve_normal,
    missing_attrs,
    place,
    required_attrs,
)
from raildyn.results.variables import CONTACTS

#: Variables a results dataset must hold to be animated.
REQUIRED_VARIABLES = (
    "forward_speed",
    "wheelset_lateral_displacement",
    "wheelset_vertical_displacement",
    "wheelset_yaw_angle",
    "wheelset_roll_angle",
    "contact_lateral_position",
    "contact_vertical_position",
    "normal_force",
    "lateral_creep_force",
    "longitudinal_creep_force",
)

DEFAULT_FPS = 10.0
"""Frames per second of the animation file."""

ARROW_LENGTH = 20.0
"""Length (mm, in the contact views) of the arrow of the run's largest normal force."""

ZOOM_WIDTH = 0.09
"""Width (m) of the window of each contact view."""

FORMATS = (".gif", ".mp4")


def missing_for_animation(results) -> tuple[list[str], list[str]]:
    """``(variables, attributes)`` that ``results`` lacks for :func:`animate`."""
    dataset = results.dataset
    variables = [name for name in REQUIRED_VARIABLES if name not in dataset.variables]
    return variables, missing_attrs(dataset.attrs)


def check_animatable(results, source: str = "results") -> CrossSection:
    """The cross-section of ``results``, or a ParameterError naming what is missing.

    Parameters
    ----------
    results
        A :class:`raildyn.results.Results`.
    source
        How to name the results in the message (e.g. the file name).
    """
    variables, attrs = missing_for_animation(results)
    reasons = []
    if variables:
        reasons.append("variables " + ", ".join(variables))
    if attrs:
        every = len(attrs) == len(required_attrs())
        listed = "cross_section_* (profiles and their placement)" if every else ", ".join(attrs)
        reasons.append("attributes " + listed)
    if reasons:
        raise ParameterError(
            source,
            results.attrs.get("model", ""),
            "cannot be animated, missing " + "; ".join(reasons) + " (an inertial-frame run of "
            "raildyn.simulate stores them; track-following results do not)",
        )
    if len(results) < 1:
        raise ParameterError(source, len(results), "has no output times to animate")
    return CrossSection.from_attrs(results.attrs)


def frame_indices(
    time: np.ndarray, fps: float = DEFAULT_FPS, playback: float = 1.0, max_frames: int | None = None
) -> np.ndarray:
    """Output indices of the frames: one every ``playback / fps`` s of simulated time.

    Parameters
    ----------
    time
        Output times (s), increasing.
    fps
        Frames per second of the animation file.
    playback
        Simulated seconds shown per second of animation (1 = real time).
    max_frames
        At most this many frames (spread evenly over the run) if given.

    Returns
    -------
    numpy.ndarray
        Increasing, distinct indices into ``time`` (the nearest output to each frame time).
    """
    for name, value in (("fps", fps), ("playback", playback)):
        if not (np.isfinite(value) and value > 0.0):
            raise ParameterError(name, value, "must be a finite number > 0")
    if max_frames is not None and int(max_frames) < 1:
        raise ParameterError("max_frames", max_frames, "must be at least 1")
    time = np.asarray(time, dtype=float)
    step = playback / fps
    targets = np.arange(time[0], time[-1] + 0.5 * step, step)
    if max_frames is not None and targets.size > max_frames:
        targets = np.linspace(time[0], time[-1], int(max_frames))
    right = np.clip(np.searchsorted(time, targets), 1, max(time.size - 1, 1))
    left = right - 1
    if time.size == 1:
        return np.array([0])
    nearest = np.where(targets - time[left] <= time[right] - targets, left, right)
    return np.unique(nearest)


def ffmpeg_executable() -> str | None:
    """Path of an ffmpeg program: on the ``PATH``, else from ``imageio-ffmpeg``, else None."""
    found = shutil.which("ffmpeg")
    if found:
        return found
    try:
        import imageio_ffmpeg
    except ImportError:
        return None
    try:
        return imageio_ffmpeg.get_ffmpeg_exe()
    except RuntimeError:
        return None


def _writer(out: Path, fps: float):
    """A matplotlib movie writer for the suffix of ``out`` and the rc settings it needs."""
    from matplotlib.animation import FFMpegWriter, PillowWriter

    suffix = out.suffix.lower()
    if suffix == ".gif":
        return _canvas_writer(PillowWriter)(fps=fps), {}
    if suffix == ".mp4":
        exe = ffmpeg_executable()
        if exe is None:
            raise ParameterError(
                "out",
                str(out),
                "an MP4 needs ffmpeg and none was found (install ffmpeg or the Python "
                f"package imageio-ffmpeg); or write a GIF instead: {out.with_suffix('.gif')}",
            )
        writer = _canvas_writer(FFMpegWriter)(fps=fps, codec="libx264")
        return writer, {"animation.ffmpeg_path": exe}
    raise ParameterError("out", str(out), f"must end in one of {', '.join(FORMATS)}")


class WheelsetFrames:
    """The figure of the animation and how to draw one output time on it.

    Parameters
    ----------
    results
        A :class:`raildyn.results.Results` of an inertial-frame run (see
        :data:`REQUIRED_VARIABLES` and :mod:`raildyn.results.cross_section`).
    exaggeration
        Factor (>= 1) on the lateral displacement, roll and yaw of the wheelset in
        the whole cross-section and the plan view (the contact views stay to scale).
    figsize
        Figure size (inches).
    dpi
        Resolution (dots per inch) of the frames.
    """

    def __init__(self, results, exaggeration: float = 1.0, figsize=(12.0, 6.4), dpi: int = 80):
        if not (np.isfinite(exaggeration) and exaggeration >= 1.0):
            raise ParameterError("exaggeration", exaggeration, "must be a finite factor >= 1")
        self.section = check_animatable(results)
        self.exaggeration = float(exaggeration)
        self.dpi = int(dpi)
        self._read(results)
        self._build(figsize)

    # ------------------------------------------------------------------ data
    def _read(self, results) -> None:
        ds = results.dataset

        def values(name):
            return np.asarray(ds[name].transpose("time", ...).values, dtype=float)

        self.time = np.asarray(results.time, dtype=float)
        self.distance = np.asarray(results.distance, dtype=float)
        self.speed = values("forward_speed")
        self.lateral = values("wheelset_lateral_displacement")
        self.vertical = values("wheelset_vertical_displacement")
        self.yaw = values("wheelset_yaw_angle")
        self.roll = values("wheelset_roll_angle")
        order = [list(ds["contact"].values).index(c) for c in CONTACTS]
        self.contact_y = values("contact_lateral_position")[:, order]
        self.contact_z = values("contact_vertical_position")[:, order]
        self.normal = values("normal_force")[:, order]
        self.creep_lateral = values("lateral_creep_force")[:, order]
        self.creep_longitudinal = values("longitudinal_creep_force")[:, order]
        # The rails move with the track's lateral irregularities (a kink, a bump).
        self.rail_shift = np.zeros_like(self.contact_y)
        if "rail_lateral_displacement" in ds.variables:
            self.rail_shift = values("rail_lateral_displacement")[:, order]
        largest = np.nanmax(np.abs(self.normal)) if np.isfinite(self.normal).any() else 0.0
        self.force_scale = ARROW_LENGTH / largest if largest > 0.0 else 0.0  # mm per N

    # ------------------------------------------------------------------ layout
    def _build(self, figsize) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        fig = Figure(figsize=figsize, dpi=self.dpi, layout="constrained")
        FigureCanvasAgg(fig)
        self._rails: list = []
        grid = fig.add_gridspec(2, 3, height_ratios=(1.25, 1.0), width_ratios=(1.0, 1.6, 1.0))
        self.fig = fig
        self.ax_zoom = {"left": fig.add_subplot(grid[0, 0]), "right": fig.add_subplot(grid[0, 2])}
        self.ax_full = fig.add_subplot(grid[0, 1])
        self.ax_plan = fig.add_subplot(grid[1, 0])
        self.ax_speed = fig.add_subplot(grid[1, 1])
        self.ax_lateral = fig.add_subplot(grid[1, 2])
        self.title = fig.suptitle("", animated=True)
        self._build_full()
        for label in CONTACTS:
            self._build_zoom(label)
        self._build_plan()
        self._build_histories()
        # Blitting: lay the figure out and draw its still parts once; each frame then
        # redraws only the moving artists over that background.
        self._moving = [a for a in self._all_artists() if a.get_animated()]
        fig.canvas.draw()
        fig.set_layout_engine("none")
        self._background = fig.canvas.copy_from_bbox(fig.bbox)

    def _rail_patch(self, ax, label: str, depth: float = 0.02):
        """The rail head of ``label`` on ``ax`` (mm): a filled section and its outline."""
        side = self.section.sides[label]
        y, z = side.rail_y * 1e3, side.rail_z * 1e3
        floor = z.min() - depth * 1e3
        (patch,) = ax.fill(
            np.r_[y, y[-1], y[0]], np.r_[z, floor, floor], color="0.75", ec="0.3", lw=0.8,
            animated=True,
        )  # fmt: skip
        (line,) = ax.plot(y, z, color="0.2", lw=1.0, animated=True)
        self._rails.append((label, patch, line, patch.get_xy().copy()))
        return line

    def rail_curve(self, label: str, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Rail head curve of ``label`` at output ``k`` in the track frame (mm)."""
        side = self.section.sides[label]
        shift = self.rail_shift[k, CONTACTS.index(label)]
        return (side.rail_y + shift) * 1e3, side.rail_z * 1e3

    def _build_full(self) -> None:
        ax = self.ax_full
        self.full_wheels = {}
        for label in CONTACTS:
            self._rail_patch(ax, label, depth=0.04)
            (self.full_wheels[label],) = ax.fill(
                [], [], color="tab:blue", alpha=0.55, lw=0.8, animated=True
            )
        (self.full_axle,) = ax.plot([], [], color="tab:blue", lw=4, animated=True)
        (self.full_contacts,) = ax.plot(
            [], [], "o", color="tab:red", ms=4, ls="none", animated=True
        )
        half = self.section.tape_circle_offset + 0.12
        radius = max(s.nominal_radius for s in self.section.sides.values())
        ax.set_xlim(half * 1e3, -half * 1e3)  # looking forward: left (+y) on the left
        ax.set_ylim(-70.0, (radius + 0.09) * 1e3)
        ax.set_aspect("equal")
        ax.set_xlabel("lateral y (mm, + left)")
        ax.set_ylabel("vertical z (mm)")
        note = "to scale" if self.exaggeration == 1.0 else f"lateral motion x{self.exaggeration:g}"
        ax.set_title(f"wheelset cross-section ({note})", fontsize=10)

    def _build_zoom(self, label: str) -> None:
        ax = self.ax_zoom[label]
        side = self.section.sides[label]
        self.zoom_rail = getattr(self, "zoom_rail", {})
        self.zoom_wheel = getattr(self, "zoom_wheel", {})
        self.zoom_contact = getattr(self, "zoom_contact", {})
        self.zoom_arrows = getattr(self, "zoom_arrows", {})
        self.zoom_text = getattr(self, "zoom_text", {})
        self.zoom_rail[label] = self._rail_patch(ax, label)
        (self.zoom_wheel[label],) = ax.plot([], [], color="tab:blue", lw=1.2, animated=True)
        (self.zoom_contact[label],) = ax.plot(
            [], [], "o", color="tab:red", ms=5, ls="none", animated=True
        )
        self.zoom_arrows[label] = ax.quiver(
            np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2), color=["tab:red", "tab:green"],
            angles="xy", scale_units="xy", scale=1.0, width=0.012, zorder=5, animated=True,
        )  # fmt: skip
        crown = side.rail_y[int(np.argmax(side.rail_z))]
        centre = crown - side.sign * 0.012  # a little towards the gauge face
        half = ZOOM_WIDTH / 2.0
        ax.set_xlim((centre + half) * 1e3, (centre - half) * 1e3)
        ax.set_ylim(-35.0, 30.0)
        ax.set_aspect("equal")
        ax.set_xlabel("y (mm)")
        ax.set_title(f"{label} contact (to scale)", fontsize=10)
        self.zoom_text[label] = ax.text(
            0.03, 0.97, "", transform=ax.transAxes, va="top", fontsize=8, family="monospace",
            animated=True,
        )  # fmt: skip

    def _build_plan(self) -> None:
        ax = self.ax_plan
        for side in self.section.sides.values():
            crown = side.rail_y[int(np.argmax(side.rail_z))]
            ax.axhline(crown, color="0.4", lw=2.5)
        (self.plan_path,) = ax.plot([], [], color="tab:orange", lw=1.0, animated=True)
        (self.plan_axle,) = ax.plot([], [], color="tab:blue", lw=2.0, animated=True)
        (self.plan_wheels,) = ax.plot(
            [], [], color="tab:blue", lw=5.0, solid_capstyle="butt", animated=True
        )
        half = self.section.tape_circle_offset + 0.15
        ax.set_xlim(-2.0, 1.0)
        ax.set_ylim(-half, half)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("distance from the wheelset (m)")
        ax.set_ylabel("y (m)")
        note = "" if self.exaggeration == 1.0 else f", y and yaw x{self.exaggeration:g}"
        ax.set_title(f"plan view{note}", fontsize=10)
        self.plan_text = ax.text(0.02, 0.04, "", transform=ax.transAxes, fontsize=8, animated=True)

    def _build_histories(self) -> None:
        pairs = (
            (self.ax_speed, self.speed, "forward speed (m/s)"),
            (self.ax_lateral, self.lateral * 1e3, "wheelset lateral displacement (mm)"),
        )
        self.cursors = []
        for ax, series, label in pairs:
            ax.plot(self.time, series, color="tab:blue", lw=1.0)
            cursor = ax.axvline(self.time[0], color="tab:red", lw=1.0, animated=True)
            self.cursors.append((cursor, series))
            ax.set_xlabel("time (s)")
            ax.set_ylabel(label, fontsize=9)
            ax.grid(alpha=0.3)
        (self.speed_dot,) = self.ax_speed.plot([], [], "o", color="tab:red", ms=4, animated=True)
        (self.lateral_dot,) = self.ax_lateral.plot(
            [], [], "o", color="tab:red", ms=4, animated=True
        )

    def _all_artists(self):
        yield self.title
        for ax in self.fig.axes:
            yield from ax.get_children()

    # ------------------------------------------------------------------ frames
    def wheel_curve(self, label: str, k: int, exaggeration: float = 1.0):
        """Wheel profile of ``label`` at output ``k`` in the track frame (mm)."""
        y, z = self.section.wheel_curve(
            label, exaggeration * self.lateral[k], self.vertical[k], exaggeration * self.roll[k]
        )
        return y * 1e3, z * 1e3

    def draw(self, k: int) -> None:
        """Update every artist to output index ``k``."""
        k = int(k)
        if not 0 <= k < self.time.size:
            raise ParameterError("frame", k, f"must be an output index in [0, {self.time.size})")
        self._draw_rails(k)
        self._draw_full(k)
        for j, label in enumerate(CONTACTS):
            self._draw_zoom(label, j, k)
        self._draw_plan(k)
        for line, _series in self.cursors:
            line.set_xdata([self.time[k], self.time[k]])
        self.speed_dot.set_data([self.time[k]], [self.speed[k]])
        self.lateral_dot.set_data([self.time[k]], [self.lateral[k] * 1e3])
        self.title.set_text(
            f"t = {self.time[k]:.3f} s   distance = {self.distance[k]:.2f} m   "
            f"speed = {self.speed[k]:.2f} m/s"
        )

    def _draw_rails(self, k: int) -> None:
        for label, patch, line, xy in self._rails:
            shift = self.rail_shift[k, CONTACTS.index(label)] * 1e3
            patch.set_xy(xy + np.array([shift, 0.0]))
            line.set_data(*self.rail_curve(label, k))

    def _draw_full(self, k: int) -> None:
        f = self.exaggeration
        for label in CONTACTS:
            y, z = self.wheel_curve(label, k, f)
            y_b, _ = self.section.wheel_in_wheelset(label)
            rim_y, rim_z = place(y_b[[-1, 0]], np.full(2, -0.30), f * self.lateral[k],
                                 self.vertical[k], f * self.roll[k])  # fmt: skip
            self.full_wheels[label].set_xy(np.column_stack([np.r_[y, rim_y * 1e3],
                                                            np.r_[z, rim_z * 1e3]]))  # fmt: skip
        # Axle and the two wheel webs (rim to axle), one polyline with gaps.
        web = self.section.tape_circle_offset - 0.03
        axle_y, axle_z = place(
            [-web, web, np.nan, -web, -web, np.nan, web, web],
            [0.0, 0.0, np.nan, 0.0, -0.30, np.nan, 0.0, -0.30],
            f * self.lateral[k], self.vertical[k], f * self.roll[k],
        )  # fmt: skip
        self.full_axle.set_data(axle_y * 1e3, axle_z * 1e3)
        self.full_contacts.set_data(self.contact_y[k] * 1e3, self.contact_z[k] * 1e3)

    def _draw_zoom(self, label: str, j: int, k: int) -> None:
        self.zoom_wheel[label].set_data(*self.wheel_curve(label, k))
        point = (self.contact_y[k, j] * 1e3, self.contact_z[k, j] * 1e3)
        self.zoom_contact[label].set_data([point[0]], [point[1]])
        tangent, normal = curve_normal(*self.rail_curve(label, k), point)
        vectors = np.array([normal * self.normal[k, j], tangent * self.creep_lateral[k, j]])
        vectors = vectors * self.force_scale
        arrows = self.zoom_arrows[label]
        arrows.set_offsets(np.array([point, point]))
        arrows.set_UVC(vectors[:, 0], vectors[:, 1])
        self.zoom_text[label].set_text(
            f"N  {self.normal[k, j] / 1e3:7.2f} kN\n"
            f"Fy {self.creep_lateral[k, j] / 1e3:7.2f} kN\n"
            f"Fx {self.creep_longitudinal[k, j] / 1e3:7.2f} kN"
        )

    def _draw_plan(self, k: int) -> None:
        f = self.exaggeration
        x, y, yaw = 0.0, f * self.lateral[k], f * self.yaw[k]  # x from the wheelset
        axle = np.array([-np.sin(yaw), np.cos(yaw)])
        ahead = np.array([np.cos(yaw), np.sin(yaw)])
        half = self.section.tape_circle_offset
        ends = np.array([[x, y]]) + np.outer([-half, half], axle)
        self.plan_axle.set_data(ends[:, 0], ends[:, 1])
        wheels = []
        for end, side in zip(ends, self.section.sides.values(), strict=True):
            r = side.nominal_radius
            wheels += [end - r * ahead, end + r * ahead, [np.nan, np.nan]]
        wheels = np.array(wheels)
        self.plan_wheels.set_data(wheels[:, 0], wheels[:, 1])
        behind = self.distance[: k + 1] - self.distance[k]
        self.plan_path.set_data(behind, f * self.lateral[: k + 1])
        self.plan_text.set_text(
            f"y = {self.lateral[k] * 1e3:.2f} mm, yaw = {self.yaw[k] * 1e3:.2f} mrad"
        )

    def render(self, k: int) -> None:
        """Draw frame ``k`` on the figure's canvas (the still background, then what moves)."""
        self.draw(k)
        canvas = self.fig.canvas
        canvas.restore_region(self._background)
        for artist in self._moving:
            self.fig.draw_artist(artist)

    def image(self, k: int) -> np.ndarray:
        """Frame ``k`` rendered: an RGBA array of shape ``(height, width, 4)`` (pixels)."""
        self.render(k)
        return np.asarray(self.fig.canvas.buffer_rgba()).copy()


def _canvas_writer(base):
    """``base`` (a matplotlib movie writer) taking each frame from the drawn canvas.

    matplotlib's writers redraw the whole figure for every frame (``savefig``); the
    frames here are blitted on the canvas already, which is several times faster.
    """

    class CanvasWriter(base):
        def grab_frame(self, **savefig_kwargs):
            rgba = np.asarray(self.fig.canvas.buffer_rgba())
            if hasattr(self, "_frames"):  # PillowWriter: a list of PIL images
                from PIL import Image

                self._frames.append(Image.fromarray(rgba[..., :3].copy()))
            else:  # a pipe writer (ffmpeg) reading raw RGBA frames
                self._proc.stdin.write(rgba.tobytes())

    return CanvasWriter


@contextlib.contextmanager
def _frame_progress(enabled: bool, total: int) -> Iterator:
    if not enabled:
        yield lambda: None
        return
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    with Progress(
        TextColumn("rendering frames"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn()
    ) as bar:
        task = bar.add_task("frames", total=total)
        yield lambda: bar.advance(task)


def animate(
    results,
    out: str | os.PathLike,
    *,
    fps: float = DEFAULT_FPS,
    playback: float = 1.0,
    max_frames: int | None = None,
    exaggeration: float = 1.0,
    dpi: int = 80,
    progress: bool = False,
) -> Path:
    """Write an animation of ``results`` to ``out`` (``.gif`` or ``.mp4``).

    Parameters
    ----------
    results
        A :class:`raildyn.results.Results` of an inertial-frame run.
    out
        Destination file; ``.gif`` (PillowWriter, no other tool) or ``.mp4`` (needs
        ffmpeg, see :func:`ffmpeg_executable`).
    fps
        Frames per second of the file.
    playback
        Simulated seconds per second of animation (1 = real time); a frame is drawn
        every ``playback / fps`` s of simulated time.
    max_frames
        Draw at most this many frames (evenly spread; the playback is then faster).
    exaggeration
        Factor (>= 1) on the wheelset's lateral motion in the cross-section and plan view.
    dpi
        Resolution of the frames (the figure is 12 x 6.4 inches).
    progress
        Show a rich progress bar over the frames.

    Returns
    -------
    pathlib.Path
        ``out``.

    Raises
    ------
    ParameterError
        Results without the variables or attributes needed (named), an unknown
        format, or an MP4 asked for where no ffmpeg is found (GIF offered).
    """
    out = Path(out)
    if not out.parent.is_dir():
        raise ParameterError("out", str(out), f"folder {str(out.parent)!r} does not exist")
    writer, rc = _writer(out, fps)
    frames = WheelsetFrames(results, exaggeration=exaggeration, dpi=dpi)
    indices = frame_indices(frames.time, fps, playback, max_frames)
    tmp = out.with_name(f".{out.stem}.partial{out.suffix}")
    import matplotlib

    try:
        with (
            matplotlib.rc_context(rc),
            writer.saving(frames.fig, str(tmp), frames.fig.dpi),
            _frame_progress(progress, indices.size) as advance,
        ):
            for k in indices:
                frames.render(k)
                writer.grab_frame()
                advance()
        os.replace(tmp, out)
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
    return out
