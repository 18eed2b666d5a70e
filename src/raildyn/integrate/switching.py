"""Automatic choice between the explicit DOP853 and a stiff method (``method="auto"``).

Why
    The creep forces make the reference model stiff in proportion to 1/V (the
    spin mode relaxes at ``(f11,R + f11,L) r0^2 / (V I_yy)``, docs/performance.md):
    at running speeds DOP853's step is set by accuracy (``h |lambda| ~ 3`` at 15 m/s),
    near standstill by stability (75 078 steps to brake from 0.25 m/s to rest,
    Radau 527, BDF 563; ``benchmarks/bench_integrators.py``). At 15 m/s Radau and
    BDF are 5-7 times slower than DOP853.

Explicit to stiff
    Hairer's stiffness test of DOP853 (Hairer & Wanner, *Solving ODEs II*,
    sec. IV.2, and the ``dop853.f`` code): after an accepted step,
    ``h |lambda| ~ h ||f(t+h, y_new) - f(t+h, Y_12)|| / ||y_new - Y_12||`` with
    ``Y_12`` the state of the 12th stage (``c = 1``). Above 6.1, about the real
    stability boundary of DOP853, the step is limited by stability; after
    :data:`STIFF_STEPS` such steps (reset by :data:`NONSTIFF_RESET` steps below in a
    row) the integration goes on with :data:`STIFF_METHOD` (ROS34PW2).

Stiff to explicit
    With the stiff method the spectral radius ``rho`` of its Jacobian (power
    iteration, each time the Jacobian is renewed) bounds the explicit step: when ``h rho`` falls
    below :data:`EXPLICIT_LIMIT` (half DOP853's boundary, so that DOP853 could take
    the same step at its accuracy limit) for :data:`EXPLICIT_STEPS` steps in a row,
    once the stiff method has settled (:data:`SETTLING_STEPS`), DOP853 takes over again.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import DOP853

#: The stiff method ``"auto"`` switches to, by name (``simulate``'s ``method``): the
#: Rosenbrock-W method ROS34PW2 (:mod:`raildyn.integrate.rosenbrock`), which on the
#: braking run is as accurate as Radau IIA at the same tolerances and several times
#: faster (``benchmarks/bench_stiff_integrator.py``). Radau replaced BDF before (BDF,
#: mostly at low order, has a 60 times larger speed error at rtol 1e-6).
STIFF_METHOD = "ROS34PW2"
#: The explicit method, by name.
EXPLICIT_METHOD = "DOP853"

#: Real stability boundary of DOP853 used by Hairer's test (dop853.f).
DOP853_BOUNDARY = 6.1
#: Stability-limited DOP853 steps before switching to the stiff method (dop853.f: 15).
STIFF_STEPS = 15
#: Non-stiff DOP853 steps in a row that reset the count (dop853.f: 6).
NONSTIFF_RESET = 6
#: ``h rho`` below which the stiff method hands back to DOP853.
EXPLICIT_LIMIT = 0.5 * DOP853_BOUNDARY
#: Stiff-method steps in a row below :data:`EXPLICIT_LIMIT` before the switch back.
EXPLICIT_STEPS = 15
#: Stiff-method steps after a switch before the switch back is considered: it starts
#: with DOP853's last step (BDF also at order 1), far below its own, so ``h rho`` is
#: small then.
SETTLING_STEPS = 20


def dop853_stiffness(solver: DOP853) -> float:
    """``h |lambda|`` of the last accepted DOP853 step (Hairer's estimate, dop853.f).

    Uses the stage derivatives scipy keeps in ``solver.K`` (``K[11]`` at the
    12th stage, ``K[12] = f(t + h, y_new)``) and the stage state rebuilt from
    ``solver.A``. Must be called before the state is projected.
    """
    h = solver.t - solver.t_old
    stage_12 = solver.y_old + h * (solver.K[:11].T @ solver.A[11, :11])
    denominator = np.linalg.norm(solver.y - stage_12)
    if denominator == 0.0:
        return 0.0
    return abs(h) * float(np.linalg.norm(solver.K[12] - solver.K[11])) / float(denominator)


def spectral_radius(jacobian: np.ndarray, iterations: int = 30, seed: int = 0) -> float:
    """Estimate of the largest ``|lambda|`` of ``jacobian`` by power iteration (1/s).

    The mean growth ``||J v|| / ||v||`` over the last third of ``iterations``
    products from a fixed random start (the first ones still carry the other
    modes); the mean of the logarithms also measures a complex dominant pair,
    for which the plain Rayleigh quotient oscillates.
    """
    vector = np.random.default_rng(seed).standard_normal(jacobian.shape[0])
    vector /= np.linalg.norm(vector)
    counted = max(1, iterations // 3)
    log_growth = 0.0
    for k in range(iterations):
        vector = jacobian @ vector
        size = float(np.linalg.norm(vector))
        if size == 0.0 or not np.isfinite(size):
            return 0.0
        if k >= iterations - counted:
            log_growth += np.log(size)
        vector /= size
    return float(np.exp(log_growth / counted))


class StiffnessSwitch:
    """Decides after each accepted step whether ``method="auto"`` changes method."""

    def __init__(self):
        self.stiff_count = 0
        self.nonstiff_count = 0
        self.explicit_count = 0
        self.stiff_steps = 0
        self._jacobian_id = None
        self._radius = np.inf
        self.last_estimate = 0.0  # h |lambda| (DOP853) or h rho (stiff) of the last step

    def after_step(self, solver) -> str | None:
        """The method name to continue with, or ``None`` to keep the current one.

        The stiff solver must have its Jacobian (or ``W``) as ``solver.J``; a new
        object there means a new matrix.
        """
        if isinstance(solver, DOP853):
            self.last_estimate = dop853_stiffness(solver)
            if self.last_estimate > DOP853_BOUNDARY:
                self.stiff_count += 1
                self.nonstiff_count = 0
                if self.stiff_count >= STIFF_STEPS:
                    self._reset()
                    return STIFF_METHOD
            else:
                self.nonstiff_count += 1
                if self.nonstiff_count >= NONSTIFF_RESET:
                    self.stiff_count = 0
            return None
        self.stiff_steps += 1
        if solver.J is not None and id(solver.J) != self._jacobian_id:
            self._jacobian_id = id(solver.J)
            self._radius = spectral_radius(np.asarray(solver.J))
        self.last_estimate = (solver.t - solver.t_old) * self._radius
        if self.stiff_steps > SETTLING_STEPS and abs(self.last_estimate) < EXPLICIT_LIMIT:
            self.explicit_count += 1
            if self.explicit_count >= EXPLICIT_STEPS:
                self._reset()
                return EXPLICIT_METHOD
        else:
            self.explicit_count = 0
        return None

    def _reset(self):
        self.stiff_count = self.nonstiff_count = self.explicit_count = self.stiff_steps = 0
        self._jacobian_id = None
        self._radius = np.inf
