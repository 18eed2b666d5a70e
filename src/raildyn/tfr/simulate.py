"""Time integration of the TFR model with :func:`scipy.integrate.solve_ivp`.

The output is a :class:`raildyn.results.Results` with the variables of the
catalogue that the TFR model has (no wheelset pitch, spin perturbation or
vertical motion: those are absent, not zero).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.integrate import solve_ivp

from raildyn.errors import ParameterError, require_positive
from raildyn.railway.irregularities import lateral_displacement
from raildyn.results.dataset import Failure, Results
from raildyn.tfr.kernels import P_CREEP, kernel_parameters, tfr_rhs_kernel
from raildyn.tfr.model import DISTANCE, N_DOF, TFRModel, track_lateral_and_slope
from raildyn.tfr.speed import as_speed_profile
from raildyn.tfr.tables import CHANNEL_INDEX


def track_alignment(disturbance) -> Callable[[float], float] | None:
    """The lateral displacement of the track centre line (m) as a function of distance (m).

    ``disturbance`` may be ``None``, a callable ``x -> d`` (e.g. a
    :class:`raildyn.railway.irregularities.Irregularity`, applied to both rails),
    or a pair ``(right, left)`` of such callables: the TFR model follows the centre
    line, so it takes their mean (a gauge change is not represented).
    """
    if disturbance is None:
        return None
    if isinstance(disturbance, tuple | list):
        if len(disturbance) != 2:
            raise ParameterError(
                "disturbance", disturbance, "must be a callable or a (right, left) pair"
            )
        right, left = disturbance

        def mean(x: float) -> float:
            total = 0.0
            for rail in (right, left):
                if rail is not None:
                    total += float(np.asarray(rail(x)))
            return 0.5 * total

        return mean
    if not callable(disturbance):
        raise ParameterError("disturbance", disturbance, "must be callable x -> lateral (m)")
    return _Alignment(disturbance)


class _Alignment:
    """A track displacement ``x -> d`` (m) with its slope ``d'`` (-): the closed form of an
    irregularity object (its ``parameters``), else ``None`` (central differences,
    :func:`raildyn.tfr.model.track_lateral_and_slope`)."""

    def __init__(self, disturbance):
        self._disturbance = disturbance
        rows_of = getattr(disturbance, "parameters", None)
        self._rows = rows_of() if callable(rows_of) else None

    def __call__(self, x: float) -> float:
        return float(np.asarray(self._disturbance(x)))

    def slope(self, x: float) -> float | None:
        return None if self._rows is None else float(lateral_displacement(self._rows, x)[1])


def _compiled_alignment(disturbance, alignment) -> Callable[[float], tuple[float, float]]:
    """Track lateral displacement and its slope against distance: the compiled closed
    forms for irregularity objects, else central differences of ``alignment``."""
    rows_of = getattr(disturbance, "parameters", None)
    if disturbance is not None and rows_of is not None:
        rows = rows_of()
        return lambda x: lateral_displacement(rows, x)[:2]
    return lambda x: track_lateral_and_slope(alignment, x)


def _right_hand_side(model: TFRModel, profile, disturbance, alignment):
    """``f(t, x)`` for solve_ivp: the compiled kernel when the creep law allows it."""
    parameters = kernel_parameters(model)
    if parameters[P_CREEP] < 0.0:
        return lambda t, x: model.rhs(t, x, profile, alignment)
    breaks, coefficients = model.table.breaks, model.table.coefficients
    track = _compiled_alignment(disturbance, alignment)
    constant = profile.constant if profile.is_constant else None

    def rhs(t: float, x: np.ndarray) -> np.ndarray:
        y_track, slope = track(x[DISTANCE])
        out = np.empty_like(x)
        v = constant if constant is not None else profile(t)
        tfr_rhs_kernel(x, v, y_track, slope, breaks, coefficients, parameters, out)
        return out

    return rhs


def initial_state(
    lateral_displacement: float = 0.0,
    yaw_angle: float = 0.0,
    lateral_velocity: float = 0.0,
    start_distance: float = 0.0,
) -> np.ndarray:
    """State vector ``[q, q', x]`` with the wheelset displaced (m, rad, m/s, m)."""
    state = np.zeros(2 * N_DOF + 1)
    state[0] = lateral_displacement
    state[1] = yaw_angle
    state[N_DOF] = lateral_velocity
    state[DISTANCE] = start_distance
    if not np.all(np.isfinite(state)):
        raise ParameterError("initial_state", state.tolist(), "must be finite")
    return state


def simulate_tfr(
    model: TFRModel,
    speed,
    t_end: float,
    disturbance=None,
    initial: np.ndarray | None = None,
    output_step: float = 0.01,
    method: str = "LSODA",
    rtol: float = 1e-6,
    atol: float = 1e-9,
    scenario: str = "",
) -> Results:
    """Integrate the TFR model from rest in the centred position (or ``initial``).

    Parameters
    ----------
    model
        The TFR model.
    speed
        ``V(t)``: constant (m/s), callable, or samples ``(t, V)``
        (see :class:`raildyn.tfr.speed.SpeedProfile`).
    t_end
        Simulated time (s).
    disturbance
        Track lateral displacement against distance (see :func:`track_alignment`).
    initial
        Initial state ``[q, q', x]`` (see :func:`initial_state`).
    output_step
        Output interval (s).
    method, rtol, atol
        Passed to :func:`scipy.integrate.solve_ivp` (LSODA switches to a stiff
        method where the creep damping ``2 f22 / (m V)`` makes the system stiff).
    scenario
        Description stored in the results.

    Returns
    -------
    Results
        Partial (``results.partial``) if the integration stopped early, e.g. when
        the wheelset left the contact table (flange climb).
    """
    t_end = require_positive("t_end", t_end)
    output_step = require_positive("output_step", output_step)
    profile = as_speed_profile(speed)
    alignment = track_alignment(disturbance)
    state0 = initial_state() if initial is None else np.asarray(initial, dtype=float).copy()
    if state0.shape != (2 * N_DOF + 1,):
        raise ParameterError("initial", state0.shape, f"must have shape ({2 * N_DOF + 1},)")
    t_eval = np.arange(0.0, t_end + 0.5 * output_step, output_step)
    t_eval = t_eval[t_eval <= t_end]
    failure: Failure | None = None
    rhs = _right_hand_side(model, profile, disturbance, alignment)
    lo, hi = model.table.shift_range
    track = _compiled_alignment(disturbance, alignment)

    def leaves_table(t: float, x: np.ndarray) -> float:
        shift = x[0] - track(x[DISTANCE])[0]
        return min(shift - lo, hi - shift)

    leaves_table.terminal = True
    sol = solve_ivp(
        rhs,
        (0.0, t_end),
        state0,
        method=method,
        t_eval=t_eval,
        rtol=rtol,
        atol=atol,
        events=leaves_table,
    )
    times, states = sol.t, sol.y.T
    if sol.status == 1:
        t_stop = float(sol.t_events[0][0])
        x_stop = sol.y_events[0][0]
        y_stop = float(x_stop[0] - track(x_stop[DISTANCE])[0])
        failure = Failure(
            t_stop,
            f"the wheelset left the contact table ([{lo * 1e3:.2f}, {hi * 1e3:.2f}] mm) at "
            f"a shift of {y_stop * 1e3:.2f} mm relative to the track: flange contact beyond "
            "the table",
        )
    elif not sol.success:
        failure = Failure(float(times[-1]) if times.size else 0.0, sol.message)
    results = tfr_results(model, times, states, profile, alignment, scenario, failure)
    return results


def tfr_results(
    model: TFRModel,
    times: np.ndarray,
    states: np.ndarray,
    profile,
    alignment,
    scenario: str = "",
    failure: Failure | None = None,
) -> Results:
    """Build :class:`Results` from states, re-evaluating the contact quantities."""
    n = times.size
    per_contact = {
        k: np.empty((n, 2))
        for k in (
            "normal_force",
            "longitudinal_creep_force",
            "lateral_creep_force",
            "longitudinal_creepage",
            "lateral_creepage",
            "spin_creepage",
            "rolling_radius",
            "contact_angle",
            "contact_lateral_position",
        )
    }
    speed = np.empty(n)
    roll = np.empty(n)
    for k in range(n):
        v = profile(times[k])
        speed[k] = v
        y_track, slope = track_lateral_and_slope(alignment, states[k, DISTANCE])
        c = model.contact(states[k], v, y_track, track_slope=slope)
        per_contact["normal_force"][k] = c.normal_force
        per_contact["longitudinal_creep_force"][k] = c.longitudinal_force
        per_contact["lateral_creep_force"][k] = c.lateral_force
        per_contact["longitudinal_creepage"][k] = c.longitudinal_creepage
        per_contact["lateral_creepage"][k] = c.lateral_creepage
        per_contact["spin_creepage"][k] = c.spin_creepage
        value, _ = model.table.evaluate(states[k, 0] - y_track)
        per_contact["rolling_radius"][k] = value[
            [CHANNEL_INDEX["rolling_radius_right"], CHANNEL_INDEX["rolling_radius_left"]]
        ]
        per_contact["contact_angle"][k] = value[
            [CHANNEL_INDEX["contact_angle_right"], CHANNEL_INDEX["contact_angle_left"]]
        ]
        arm = value[[CHANNEL_INDEX["contact_lateral_right"], CHANNEL_INDEX["contact_lateral_left"]]]
        per_contact["contact_lateral_position"][k] = states[k, 0] + np.array([-1.0, 1.0]) * arm
        roll[k] = c.wheelset_roll
    variables = {
        "distance": states[:, DISTANCE],
        "forward_speed": speed,
        "wheelset_lateral_displacement": states[:, 0],
        "wheelset_yaw_angle": states[:, 1],
        "wheelset_roll_angle": roll,
        "bogie_frame_lateral_displacement": states[:, 2],
        "bogie_frame_yaw_angle": states[:, 3],
        "bogie_frame_roll_angle": states[:, 4],
        **per_contact,
    }
    return Results.from_arrays(
        times,
        variables,
        model="TFR wheelset in bogie frame (" + model.table.source + ")",
        scenario=scenario,
        attrs={"formulation": "track-following", "creep_law": getattr(model.creep, "name", "")},
        failure=failure,
        strict=False,
    )


__all__ = ["initial_state", "simulate_tfr", "track_alignment"]
