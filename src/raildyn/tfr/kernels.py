"""Compiled right-hand side of the TFR model (the hot path of a simulation).

The same equations as :meth:`raildyn.tfr.model.TFRModel.rhs` (see that module
for the derivation), in one numba function for the two creep laws the TFR model
uses most: Kalker's linear theory and Polach's method (the creep package's
compiled :func:`raildyn.contact.creep.polach.polach_contact_kernel`, constant
friction). A test checks that both paths give the same derivatives.
"""

from __future__ import annotations

import numba
import numpy as np

from raildyn.conventions import GRAVITY
from raildyn.tfr.vehicle_kernel import KALKER_LINEAR, POLACH, wheelset_kernel

# Layout of the parameter vector of the kernel.
(
    P_MASS_W,
    P_IYAW_W,
    P_ISPIN_W,
    P_MASS_B,
    P_IYAW_B,
    P_IROLL_B,
    P_KX,
    P_CX,
    P_KY,
    P_CY,
    P_KZ,
    P_CZ,
    P_B,
    P_H,
    P_R0,
    P_Q,
    P_LOAD_SCALE,
    P_G,
    P_NU,
    P_MU,
    P_KA,
    P_KS,
    P_FRAME_FIXED,
    P_SPIN,
    P_GRAVITATIONAL,
    P_GYROSCOPIC,
    P_CREEP,
) = range(27)
N_PARAMETERS = 27

_CONTACT_PARAMETERS = np.array(
    [P_R0, P_Q, P_LOAD_SCALE, P_G, P_NU, P_MU, P_CREEP, P_KA, P_KS, P_SPIN, P_GRAVITATIONAL],
    dtype=np.int64,
)
"""Entries of ``p`` read by :func:`raildyn.tfr.vehicle_kernel.wheelset_kernel`, in its order."""


def kernel_parameters(model) -> np.ndarray:
    """The parameter vector of :func:`tfr_rhs_kernel` for a :class:`TFRModel`."""
    from raildyn.tfr.creep_laws import KalkerLinear, PolachFast

    p = model.parameters
    s = p.suspension
    out = np.zeros(N_PARAMETERS)
    out[P_MASS_W] = p.wheelset.mass
    out[P_IYAW_W] = p.wheelset.yaw_inertia
    out[P_ISPIN_W] = p.wheelset.pitch_inertia
    out[P_MASS_B] = p.bogie_frame.mass
    out[P_IYAW_B] = p.bogie_frame.yaw_inertia
    out[P_IROLL_B] = p.bogie_frame.roll_inertia
    out[P_KX], out[P_CX] = s.longitudinal.stiffness, s.longitudinal.damping
    out[P_KY], out[P_CY] = s.lateral.stiffness, s.lateral.damping
    out[P_KZ], out[P_CZ] = s.vertical.stiffness, s.vertical.damping
    out[P_B] = s.half_spacing
    out[P_H] = p.frame_height
    out[P_R0] = model.table.nominal_radius
    out[P_Q] = model.wheel_load
    out[P_LOAD_SCALE] = (model.wheel_load / model.table.wheel_load) ** (1.0 / 3.0)
    out[P_G] = model.table.shear_modulus
    out[P_NU] = model.table.poisson_ratio
    out[P_MU] = p.friction
    out[P_FRAME_FIXED] = float(model.frame_fixed)
    out[P_SPIN] = float(model.spin)
    out[P_GRAVITATIONAL] = float(model.gravitational_stiffness)
    out[P_GYROSCOPIC] = float(model.gyroscopic)
    if isinstance(model.creep, KalkerLinear):
        out[P_CREEP] = KALKER_LINEAR
    elif isinstance(model.creep, PolachFast):
        out[P_CREEP] = POLACH
        out[P_KA] = model.creep.k_adhesion
        out[P_KS] = model.creep.k_slip
    else:
        out[P_CREEP] = -1.0  # not compiled: use the Python path
    return out


@numba.njit(cache=True)
def tfr_rhs_kernel(state, speed, track_lateral, track_slope, breaks, coefficients, p, out):
    """Write ``d/dt [q, q', x]`` into ``out``; return the lateral shift used (m).

    ``track_lateral`` (m), ``track_slope`` (-): the track's lateral displacement and its
    slope at the wheelset; the contact takes the yaw and lateral velocity relative to
    the rails (``psi - y_t'``, ``y' - V y_t'``: the roll rate follows the shift's rate).
    """
    n_dof = 5
    shift = state[0] - track_lateral
    psi_w = state[1]
    vy_w = state[n_dof]
    vpsi_w = state[n_dof + 1]
    omega = speed / p[P_R0]
    # the wheelset's contact forces: the generic TFR vehicle's kernel on straight track
    contact = np.empty(4)
    wheelset_kernel(breaks, coefficients, shift, psi_w - track_slope,
                    vy_w - speed * track_slope, vpsi_w, speed, 0.0,
                    p[_CONTACT_PARAMETERS], contact)  # fmt: skip
    lateral_total, yaw_moment, roll, roll_rate = contact[0], contact[1], contact[2], contact[3]
    b2 = p[P_B] * p[P_B]
    h = p[P_H]
    f_susp = 2.0 * p[P_KY] * (state[0] - state[2] - h * state[4]) + 2.0 * p[P_CY] * (
        vy_w - state[n_dof + 2] - h * state[n_dof + 4]
    )
    m_susp = 2.0 * b2 * (p[P_KX] * (psi_w - state[3]) + p[P_CX] * (vpsi_w - state[n_dof + 3]))
    gyro = 0.0
    if p[P_GYROSCOPIC] != 0.0:
        gyro = p[P_ISPIN_W] * omega * roll_rate
    for k in range(n_dof):
        out[k] = state[n_dof + k]
    out[n_dof] = (lateral_total - f_susp) / p[P_MASS_W]
    out[n_dof + 1] = (yaw_moment - m_susp - gyro) / p[P_IYAW_W]
    if p[P_FRAME_FIXED] != 0.0:
        for k in range(2, n_dof):
            out[k] = 0.0
            out[n_dof + k] = 0.0
    else:
        out[n_dof + 2] = f_susp / p[P_MASS_B]
        out[n_dof + 3] = m_susp / p[P_IYAW_B]
        out[n_dof + 4] = (
            -2.0 * b2 * p[P_KZ] * (state[4] - roll)
            - 2.0 * b2 * p[P_CZ] * (state[n_dof + 4] - roll_rate)
            + h * f_susp
            + p[P_MASS_B] * GRAVITY * h * np.sin(state[4])
        ) / p[P_IROLL_B]
    out[2 * n_dof] = speed
    return shift
