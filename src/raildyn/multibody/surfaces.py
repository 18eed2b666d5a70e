"""Analytic parametric surfaces and curves for the point-on-surface constraint.

For :class:`~raildyn.multibody.constraints.PointOnSurface`.

A surface ``x(s)`` of ``n_s`` parameters is any callable returning ``(x (3,), x_s (3,
n_s), x_ss (3, n_s, n_s))`` in its body's frame (or the inertial frame for ground).
The classes here have that interface and also a compiled form (a type code and 12
float parameters, evaluated by :func:`surface_kernel`), so systems built with them run
through the compiled engine (:mod:`raildyn.railway.engine`) like any other element.

* :class:`Arc` (1 parameter): ``x = c + r (sin s e1 - cos s e2)``, the circle through
  ``c - r e2`` at ``s = 0`` (a pendulum's path with ``e2`` up);
* :class:`Plane` (2 parameters): ``x = o + s1 e1 + s2 e2``;
* :class:`Torus` (2 parameters): ``x = [(R + r cos v) cos u, (R + r cos v) sin u,
  r sin v] + c``, curved in both parameters.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numba
import numpy as np

from raildyn.errors import ParameterError

ARC = 0
PLANE = 1
TORUS = 2


def _vector3(name: str, value) -> np.ndarray:
    v = np.asarray(value, dtype=float).reshape(-1)
    if v.size != 3 or not np.all(np.isfinite(v)):
        raise ParameterError(name, value, "must be 3 finite numbers")
    return v


def _positive(name: str, value) -> float:
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise ParameterError(name, value, "must be a length > 0 m")
    return v


class _Surface:
    kernel_code: int
    n_parameters: int

    def kernel_parameters(self) -> np.ndarray:
        raise NotImplementedError

    def __call__(self, s):
        s = np.asarray(s, dtype=float).reshape(self.n_parameters)
        return surface_kernel(self.kernel_code, self.kernel_parameters(), s)


class Arc(_Surface):
    """Circle of ``radius`` (m) about ``centre`` in the plane of unit ``e1``, ``e2``."""

    kernel_code = ARC
    n_parameters = 1

    def __init__(self, radius: float, centre=(0.0, 0.0, 0.0), e1=(1.0, 0.0, 0.0),
                 e2=(0.0, 0.0, 1.0)):  # fmt: skip
        self.radius = _positive("arc.radius", radius)
        self.centre = _vector3("arc.centre", centre)
        self.e1 = _vector3("arc.e1", e1)
        self.e2 = _vector3("arc.e2", e2)

    def kernel_parameters(self) -> np.ndarray:
        p = np.zeros(12)
        p[0:3], p[3:6], p[6:9], p[9] = self.centre, self.e1, self.e2, self.radius
        return p


class Plane(_Surface):
    """Plane through ``origin`` spanned by ``e1``, ``e2`` (m per unit parameter)."""

    kernel_code = PLANE
    n_parameters = 2

    def __init__(self, origin=(0.0, 0.0, 0.0), e1=(1.0, 0.0, 0.0), e2=(0.0, 1.0, 0.0)):
        self.origin = _vector3("plane.origin", origin)
        self.e1 = _vector3("plane.e1", e1)
        self.e2 = _vector3("plane.e2", e2)

    def kernel_parameters(self) -> np.ndarray:
        p = np.zeros(12)
        p[0:3], p[3:6], p[6:9] = self.origin, self.e1, self.e2
        return p


class Torus(_Surface):
    """Torus of radii ``major`` and ``minor`` (m) about the ``z`` axis through ``centre``."""

    kernel_code = TORUS
    n_parameters = 2

    def __init__(self, major: float, minor: float, centre: Sequence[float] = (0.0, 0.0, 0.0)):
        self.major = _positive("torus.major", major)
        self.minor = _positive("torus.minor", minor)
        self.centre = _vector3("torus.centre", centre)

    def kernel_parameters(self) -> np.ndarray:
        p = np.zeros(12)
        p[0:3], p[9], p[10] = self.centre, self.major, self.minor
        return p


@numba.njit(cache=True)
def surface_kernel(code, p, s):
    """``(x (3,), x_s (3, n), x_ss (3, n, n))`` of an analytic surface at ``s`` (n,)."""
    n = s.size
    x = np.zeros(3)
    x_s = np.zeros((3, n))
    x_ss = np.zeros((3, n, n))
    if code == ARC:
        r, sin_s, cos_s = p[9], math.sin(s[0]), math.cos(s[0])
        for a in range(3):
            x[a] = p[a] + r * (sin_s * p[3 + a] - cos_s * p[6 + a])
            x_s[a, 0] = r * (cos_s * p[3 + a] + sin_s * p[6 + a])
            x_ss[a, 0, 0] = r * (-sin_s * p[3 + a] + cos_s * p[6 + a])
    elif code == PLANE:
        for a in range(3):
            x[a] = p[a] + s[0] * p[3 + a] + s[1] * p[6 + a]
            x_s[a, 0] = p[3 + a]
            x_s[a, 1] = p[6 + a]
    else:  # TORUS
        big, small, u, v = p[9], p[10], s[0], s[1]
        rad = big + small * math.cos(v)
        cu, su, cv, sv = math.cos(u), math.sin(u), math.cos(v), math.sin(v)
        x[0], x[1], x[2] = p[0] + rad * cu, p[1] + rad * su, p[2] + small * sv
        x_s[0, 0], x_s[1, 0] = -rad * su, rad * cu
        x_s[0, 1], x_s[1, 1], x_s[2, 1] = -small * sv * cu, -small * sv * su, small * cv
        x_ss[0, 0, 0], x_ss[1, 0, 0] = -rad * cu, -rad * su
        x_ss[0, 0, 1] = x_ss[0, 1, 0] = small * sv * su
        x_ss[1, 0, 1] = x_ss[1, 1, 0] = -small * sv * cu
        x_ss[0, 1, 1], x_ss[1, 1, 1], x_ss[2, 1, 1] = (
            -small * cv * cu,
            -small * cv * su,
            -small * sv,
        )
    return x, x_s, x_ss
