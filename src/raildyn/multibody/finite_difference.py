"""Central finite differences to check a constraint's ``C_q``, ``C_s``, ``C_t`` and ``Q_d``.

Any :class:`~raildyn.multibody.constraints.Constraint` can be checked with
:func:`check_constraint`; the wheel/rail contact constraint's tests use it too.

``Q_d`` is checked through the velocity equation: with the velocities held
fixed, ``v(q, s, t) = C_q qd + C_s sd + C_t`` and ``Q_d = -dv/dt`` along the
path ``(q + h qd, s + h sd, t + h)`` (the definition
``Q_d = -(C_q qd + C_s sd)_{q,s} [qd; sd] - 2 C_qt qd - C_tt``, Shabana eq. 7.117,
written as one directional derivative).
"""

from __future__ import annotations

import numpy as np

from raildyn.errors import ConstraintError


def _relative_error(approx: np.ndarray, exact: np.ndarray, floor: float) -> float:
    approx = np.atleast_1d(approx)
    exact = np.atleast_1d(exact)
    if approx.size == 0:
        return 0.0
    scale = max(float(np.max(np.abs(exact))), floor)
    return float(np.max(np.abs(approx - exact))) / scale


def finite_difference_blocks(constraint, q, s, qd, sd, t, step=1e-6):
    """Central-difference ``(C_q, C_s, C_t, Q_d)`` of ``constraint`` at the given state.

    Parameters
    ----------
    constraint
        Object with the :class:`~raildyn.multibody.constraints.Constraint` interface.
    q, s, qd, sd
        Local coordinates, surface parameters and their rates.
    t
        Time (s).
    step
        Difference step (same for all coordinates; they are O(1) in m and in
        Euler parameters).
    """
    q = np.asarray(q, float)
    s = np.asarray(s, float)
    qd = np.asarray(qd, float)
    sd = np.asarray(sd, float)
    m = constraint.n_equations
    cq = np.empty((m, q.size))
    for k in range(q.size):
        dq = np.zeros_like(q)
        dq[k] = step
        cq[:, k] = (constraint.residual(q + dq, s, t) - constraint.residual(q - dq, s, t)) / (
            2 * step
        )
    cs = np.empty((m, s.size))
    for k in range(s.size):
        ds = np.zeros_like(s)
        ds[k] = step
        cs[:, k] = (constraint.residual(q, s + ds, t) - constraint.residual(q, s - ds, t)) / (
            2 * step
        )
    ct = (constraint.residual(q, s, t + step) - constraint.residual(q, s, t - step)) / (2 * step)

    def velocity_residual(qq, ss, tt):
        _, jq, js, jt, _ = constraint.blocks(qq, ss, qd, sd, tt)
        return jq @ qd + js @ sd + jt

    qdd = -(
        velocity_residual(q + step * qd, s + step * sd, t + step)
        - velocity_residual(q - step * qd, s - step * sd, t - step)
    ) / (2 * step)
    return cq, cs, ct, qdd


def check_constraint(constraint, q, s, qd, sd, t=0.0, step=1e-6, floor=1e-3):
    """Relative errors of a constraint's analytic blocks against central differences.

    Returns
    -------
    dict
        ``{"C_q": err, "C_s": err, "C_t": err, "Q_d": err}``, each
        ``max|FD - analytic| / max(max|analytic|, floor)``. ``floor`` (in the
        units of the block) avoids dividing by a block that is zero.
    """
    _, cq, cs, ct, qdd = constraint.blocks(
        np.asarray(q, float),
        np.asarray(s, float),
        np.asarray(qd, float),
        np.asarray(sd, float),
        t,
    )
    fq, fs, ft, fqd = finite_difference_blocks(constraint, q, s, qd, sd, t, step)
    m = constraint.n_equations
    for label, block, shape in (
        ("C_q", cq, (m, np.size(q))),
        ("C_s", cs, (m, np.size(s))),
        ("C_t", ct, (m,)),
        ("Q_d", qdd, (m,)),
    ):
        if np.shape(block) != shape:
            raise ConstraintError(
                f"{constraint.name}: {label} has shape {np.shape(block)}, expected {shape}"
            )
    return {
        "C_q": _relative_error(fq, cq, floor),
        "C_s": _relative_error(fs, cs, floor),
        "C_t": _relative_error(ft, ct, floor),
        "Q_d": _relative_error(fqd, qdd, floor),
    }


def assert_constraint_derivatives(constraint, q, s, qd, sd, t=0.0, rtol=1e-6, step=1e-6):
    """Raise ``AssertionError`` naming the block if any relative error exceeds ``rtol``."""
    errors = check_constraint(constraint, q, s, qd, sd, t, step)
    bad = {k: v for k, v in errors.items() if not v <= rtol}
    if bad:
        raise AssertionError(f"{constraint.name}: finite-difference mismatch {bad} > {rtol}")
    return errors
