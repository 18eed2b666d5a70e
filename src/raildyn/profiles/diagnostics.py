"""Checks of measured profile points: kinks and gaps, reported as warnings.

A quintic spline smooths over a kink (a jump of the slope) or bridges a gap
(missing points) without complaint, and the contact geometry then sees a
curvature that is not in the real surface. These checks name the place so the
user can look at the data. Both work on chords between consecutive points, so
they also work where the profile is steep (flange flank, rail gauge face).
"""

from __future__ import annotations

import warnings

import numpy as np

KINK_WINDOW = 0.5e-3
"""Length (m) of the chords compared on each side of a point to detect a kink."""

KINK_MIN_ANGLE = np.radians(3.0)
"""Smallest change of direction (rad) over :data:`KINK_WINDOW` reported as a kink.

A smooth profile with a radius of curvature R turns by ``KINK_WINDOW / R`` over
the window: 0.042 rad (2.4 deg) for the 12 mm flange-tip radius of S1002, the
smallest radius of the standard profiles; a turn concentrated at one point
and larger than this threshold and three times the turn of the neighbouring
windows is a kink.
"""

GAP_FACTOR = 10.0
"""A chord longer than this many times the median chord is reported as a gap."""


class ProfileWarning(UserWarning):
    """Something in profile data is suspicious but usable (kink, gap, trimmed ends)."""


def _chords(lateral: np.ndarray, height: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    du = np.diff(lateral)
    df = np.diff(height)
    return np.hypot(du, df), np.arctan2(df, du)


def find_gaps(lateral: np.ndarray, height: np.ndarray, factor: float = GAP_FACTOR) -> list:
    """Gaps in the points: chords longer than ``factor`` times the median chord.

    Returns
    -------
    list of (start, end)
        Lateral coordinates (m) of the points either side of each gap.
    """
    length, _ = _chords(lateral, height)
    if length.size < 3:
        return []
    limit = factor * float(np.median(length))
    return [(float(lateral[i]), float(lateral[i + 1])) for i in np.nonzero(length > limit)[0]]


def _turn(s: np.ndarray, lateral: np.ndarray, height: np.ndarray, window: float) -> np.ndarray:
    """Change of chord direction (rad) at every point over ``window`` of arc length each side."""
    n = s.size
    i = np.arange(n)
    back = np.minimum(np.searchsorted(s, s - window, side="right") - 1, i - 1)
    ahead = np.maximum(np.searchsorted(s, s + window, side="left"), i + 1)
    back = np.clip(back, 0, n - 1)
    ahead = np.clip(ahead, 0, n - 1)
    before = np.arctan2(height - height[back], lateral - lateral[back])
    after = np.arctan2(height[ahead] - height, lateral[ahead] - lateral)
    turn = np.abs(np.angle(np.exp(1j * (after - before))))
    # Near the ends a window is cut short and the turn means little.
    turn[(back == i) | (ahead == i) | (s < s[0] + window) | (s > s[-1] - window)] = 0.0
    return turn


def find_kinks(
    lateral: np.ndarray,
    height: np.ndarray,
    noise: float = 0.0,
    window: float = KINK_WINDOW,
    min_angle: float = KINK_MIN_ANGLE,
) -> list:
    """Kinks in the points: a change of direction concentrated at one point.

    At each point the direction of the chord over ``window`` (m of arc length)
    after it is compared with the one before it. A kink is a local maximum of
    that turn which

    * exceeds ``min_angle`` and five standard deviations of what the noise
      ``noise`` (m) alone gives (``sqrt(6) noise / window``; the window is
      widened for noisy points until that is below ``min_angle``),
    * exceeds three times the turn one window further on either side (a smooth
      curve turns about as much in every window), and
    * is mostly there at a third of the window (a corner turns at once,
      a tight but smooth arc turns in proportion to the length looked at).

    Returns
    -------
    list of (lateral, angle)
        Lateral coordinate (m) of each kink and its change of slope angle (rad).
    """
    if lateral.size < 7:
        return []
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(lateral), np.diff(height)))])
    # The turn of noisy points has a standard deviation of about sqrt(6) noise / window;
    # widen the window until min_angle is five of those, then ask for five.
    window = max(window, 5.0 * np.sqrt(6.0) * noise / min_angle)
    turn = _turn(s, lateral, height, window)
    small = _turn(s, lateral, height, window / 3.0)
    threshold = max(min_angle, 5.0 * np.sqrt(6.0) * noise / window)
    kinks = []
    for j in np.nonzero(turn > threshold)[0]:
        near = (s >= s[j] - window) & (s <= s[j] + window)
        if turn[j] < turn[near].max():
            continue  # not the local maximum
        left = np.interp(s[j] - 2.0 * window, s, turn, left=0.0)
        right = np.interp(s[j] + 2.0 * window, s, turn, right=0.0)
        if turn[j] > 3.0 * max(left, right) and small[j] > 0.6 * turn[j]:
            kinks.append((float(lateral[j]), float(turn[j])))
    return kinks


def warn_irregularities(
    lateral: np.ndarray, height: np.ndarray, source: str, noise: float = 0.0
) -> list[str]:
    """Warn (:class:`ProfileWarning`) about each kink and gap, naming its place in mm.

    Returns the messages, so that callers can keep them in metadata.
    """
    messages = []
    for position, angle in find_kinks(lateral, height, noise=noise):
        messages.append(
            f"{source}: kink at u = {position * 1e3:.2f} mm "
            f"(slope angle changes by {np.degrees(angle):.1f} deg)"
        )
    for start, end in find_gaps(lateral, height):
        messages.append(
            f"{source}: gap in the points between u = {start * 1e3:.2f} mm and {end * 1e3:.2f} mm"
        )
    for message in messages:
        warnings.warn(message, ProfileWarning, stacklevel=3)
    return messages
