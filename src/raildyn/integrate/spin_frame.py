"""Stepping the Euler parameters of fast-spinning bodies in a frame that turns with them.

Why
    In Euler parameters the state of a wheelset spinning at 58 rad/s turns at half
    that rate: ``e0, e2`` of the axle are ``cos, sin`` of ``omega t / 2``. A method
    of order 3 with steps of several milliseconds must resolve that rotation, and
    its error estimate is dominated by it (``e0_dot``, ``e2_dot`` of the wheelset and
    the wheel angles, docs/performance.md), although nothing physical depends on
    the spin angle of a body of revolution.

Change of variables (within one step)
    At the start of the step the half body rate ``w = (0, omega_bar / 2)`` of each
    body is read from ``e_dot = e (x) w`` (quaternion product; ``omega_bar`` in body
    axes), and the state is written ``e = e~ (x) p(tau)``, ``e_dot = e~_dot (x)
    p(tau)`` with ``p(tau) = exp(tau w)``, the rotation at that constant body rate.
    With ``T(tau)`` the right multiplication by ``p(tau)`` on each body's ``e`` and
    ``e_dot``, and ``L`` the right multiplication by ``w``,
    ``y~' = T(tau)^-1 f(t0 + tau, T(tau) y~) - L y~`` exactly; for a steady spin
    ``y~`` is constant. Only bodies faster than :data:`SPIN_THRESHOLD` are treated.
    ``L`` is not stiff (``|w| h`` ~ 0.1), so the methods leave it out of their
    ``W`` matrix, which a W-method allows.
"""

from __future__ import annotations

import numba
import numpy as np

#: Body-frame angular speed (rad/s) above which a body is stepped in its turning frame.
SPIN_THRESHOLD = 1.0


@numba.njit(cache=True)
def _right_multiply(y, k, p0, p1, p2, p3, out):
    """``out[k:k+4] = y[k:k+4] (x) p`` (Hamilton product)."""
    e0, e1, e2, e3 = y[k], y[k + 1], y[k + 2], y[k + 3]
    out[k] = e0 * p0 - e1 * p1 - e2 * p2 - e3 * p3
    out[k + 1] = e0 * p1 + e1 * p0 + e2 * p3 - e3 * p2
    out[k + 2] = e0 * p2 - e1 * p3 + e2 * p0 + e3 * p1
    out[k + 3] = e0 * p3 + e1 * p2 - e2 * p1 + e3 * p0


@numba.njit(cache=True)
def rotate_blocks(y, blocks, rates, tau, n_z):
    """``T(tau) y``: each listed body's ``e`` and ``e_dot`` times ``exp(tau w)``."""
    out = y.copy()
    for b in range(blocks.size):
        w1, w2, w3 = rates[b, 0], rates[b, 1], rates[b, 2]
        size = np.sqrt(w1 * w1 + w2 * w2 + w3 * w3)
        c = np.cos(size * tau)
        s = np.sin(size * tau) / size
        for k in (blocks[b], n_z + blocks[b]):
            _right_multiply(y, k, c, s * w1, s * w2, s * w3, out)
    return out


@numba.njit(cache=True)
def drift(y, blocks, rates, n_z):
    """``L y``: each listed body's ``e (x) w`` and ``e_dot (x) w``, zero elsewhere."""
    out = np.zeros_like(y)
    for b in range(blocks.size):
        for k in (blocks[b], n_z + blocks[b]):
            _right_multiply(y, k, 0.0, rates[b, 0], rates[b, 1], rates[b, 2], out)
    return out


@numba.njit(cache=True)
def half_rates(y, blocks, n_z, threshold):
    """``(blocks, w)`` of the bodies whose body-frame rate ``|2 w|`` exceeds ``threshold``.

    ``w`` is the vector part of ``conj(e) (x) e_dot / |e|^2`` (rad/s), shape (m, 3).
    """
    selected = np.empty(blocks.size, dtype=np.int64)
    rates = np.empty((blocks.size, 3))
    m = 0
    for b in range(blocks.size):
        k = blocks[b]
        e0, e1, e2, e3 = y[k], y[k + 1], y[k + 2], y[k + 3]
        d0, d1, d2, d3 = y[n_z + k], y[n_z + k + 1], y[n_z + k + 2], y[n_z + k + 3]
        norm = e0 * e0 + e1 * e1 + e2 * e2 + e3 * e3
        # vector part of (e0, -e1, -e2, -e3) (x) (d0, d1, d2, d3)
        w1 = (e0 * d1 - e1 * d0 - e2 * d3 + e3 * d2) / norm
        w2 = (e0 * d2 + e1 * d3 - e2 * d0 - e3 * d1) / norm
        w3 = (e0 * d3 - e1 * d2 + e2 * d1 - e3 * d0) / norm
        if 2.0 * np.sqrt(w1 * w1 + w2 * w2 + w3 * w3) >= threshold:
            selected[m] = k
            rates[m, 0], rates[m, 1], rates[m, 2] = w1, w2, w3
            m += 1
    return selected[:m], rates[:m]


class SpinFrame:
    """The turning frame of the fast-spinning bodies of a multibody state ``[z, v]``.

    Parameters
    ----------
    n_z
        Size of ``z = [q, s]``.
    euler_blocks
        Start indices in ``z`` of each body's four Euler parameters.
    threshold
        Body-frame angular speed (rad/s) from which a body is treated.
    """

    def __init__(self, n_z, euler_blocks, threshold=SPIN_THRESHOLD):
        self.n_z = int(n_z)
        self.euler_blocks = np.asarray(list(euler_blocks), dtype=np.int64)
        self.threshold = float(threshold)

    def rates(self, y):
        """The step's frame: ``(blocks, w)`` read from ``y``, or ``None`` if nothing spins."""
        blocks, rates = half_rates(y, self.euler_blocks, self.n_z, self.threshold)
        return (blocks, rates) if blocks.size else None

    def from_frame(self, frame, tau, y):
        """``T(tau) y~`` (the identity without a frame)."""
        return y if frame is None else rotate_blocks(y, frame[0], frame[1], tau, self.n_z)

    def to_frame(self, frame, tau, y):
        """``T(tau)^-1 y`` (for a state or a derivative)."""
        return y if frame is None else rotate_blocks(y, frame[0], frame[1], -tau, self.n_z)

    def derivative(self, frame, tau, f, y_frame):
        """``y~' = T(tau)^-1 f - L y~`` from ``f = f(t0 + tau, T(tau) y~)``."""
        if frame is None:
            return f
        blocks, rates = frame
        return rotate_blocks(f, blocks, rates, -tau, self.n_z) - drift(
            y_frame, blocks, rates, self.n_z
        )
