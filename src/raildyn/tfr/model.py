"""The conventional wheelset-in-bogie model in a track-following (TFR) frame.

The frame moves along the track at the prescribed speed ``V(t)``; the bodies
are described by small displacements relative to it (Wickens 2003, *Fundamentals
of Rail Vehicle Dynamics*, ch. 2-4; Iwnicki (ed.) 2006, *Handbook of Railway
Vehicle Dynamics*, ch. 7-8). Degrees of freedom (the VAMPIRE-like set of the
reference thesis, ch. 4.4: no wheelset pitch, no longitudinal motion):

======================  =====  ============================================
name                    unit   meaning
======================  =====  ============================================
wheelset lateral        m      ``y_w``, to the left
wheelset yaw            rad    ``psi_w``, about ``z`` (up)
frame lateral           m      ``y_b`` of the bogie frame's centre of mass
frame yaw               rad    ``psi_b``
frame roll              rad    ``phi_b``, about ``x`` (left side up)
======================  =====  ============================================

plus their rates and the distance travelled ``x`` (``dx/dt = V``). Equations
(see ``docs/tfr.md`` for the derivation and the signs)::

    m_w y_w''   = sum_s (F_eta,s / cos d_s - sigma_s Q tan d_s) - F_susp
    I_wz psi_w'' = l_R F_x,R - l_L F_x,L - I_wy Omega phi_w' - M_susp
    m_b y_b''   = F_susp
    I_bz psi_b'' = M_susp
    I_bx phi_b'' = -2 k_z b^2 (phi_b - phi_w) - 2 c_z b^2 (phi_b' - phi_w') + h F_susp
                   + m_b g h phi_b

with ``F_susp = 2 k_y (y_w - y_b - h phi_b) + 2 c_y (...)'`` and
``M_susp = 2 k_x b^2 (psi_w - psi_b) + 2 c_x b^2 (...)'`` (springs and dampers of
Table 4.1 at ``+/- b``, attached on the axle axis, which lies the height ``h``
below the frame's centre of mass), ``Q`` the static wheel load,
``sigma_R = -1, sigma_L = +1``, ``Omega = V / r0``. The creepages (rail minus
wheel material velocity over ``V``, force on the wheel along them)::

    xi_x,s   = (r_s - r0) / r0 + sigma_s l_s psi_w' / V
    xi_y,s   = (V psi_w - y_w' - r_s phi_w') / (V cos d_s)
    spin_s   = (sigma_s Omega sin d_s - psi_w' cos d_s) / V

with the contact data (``r_s, d_s, l_s``, roll ``phi_w``, ellipse, Kalker
coefficients) interpolated in ``y_w - y_track(x)`` from a
:class:`~raildyn.tfr.tables.ContactTable`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from raildyn.conventions import GRAVITY
from raildyn.railway.vehicles.parameters import WheelsetInBogieParameters
from raildyn.tfr.creep_laws import ContactState, KalkerLinear
from raildyn.tfr.speed import SpeedProfile
from raildyn.tfr.tables import CHANNEL_INDEX, ContactTable

#: Names and units of the degrees of freedom, in the order of the state vector.
COORDINATES = (
    ("wheelset lateral displacement", "m"),
    ("wheelset yaw angle", "rad"),
    ("bogie frame lateral displacement", "m"),
    ("bogie frame yaw angle", "rad"),
    ("bogie frame roll angle", "rad"),
)
N_DOF = len(COORDINATES)
#: Index of the distance travelled in the state vector (after positions and rates).
DISTANCE = 2 * N_DOF

_I = CHANNEL_INDEX
_RIGHT = 0
_LEFT = 1
_SIGMA = np.array([-1.0, 1.0])  # lateral sign of the right and the left contact


@dataclass(frozen=True)
class ContactOutput:
    """Contact quantities at one instant (index 0 right, 1 left); forces on the wheels."""

    longitudinal_creepage: np.ndarray
    lateral_creepage: np.ndarray
    spin_creepage: np.ndarray
    normal_force: np.ndarray
    longitudinal_force: np.ndarray
    lateral_force: np.ndarray
    lateral_force_track: np.ndarray
    yaw_moment: float
    wheelset_roll: float
    wheelset_roll_rate: float


TRACK_SLOPE_STEP = 1.0e-3
"""Step (m) of the central difference giving a track displacement's slope."""


def track_lateral_and_slope(track_lateral, x: float) -> tuple[float, float]:
    """``(y_t, y_t')`` (m, -) of ``track_lateral`` (a callable ``x -> y_t``, or ``None``)
    at ``x`` (m); the slope from its ``slope(x)`` method where it has one and that gives
    a number, else by central differences over :data:`TRACK_SLOPE_STEP`."""
    if track_lateral is None:
        return 0.0, 0.0
    slope_of = getattr(track_lateral, "slope", None)
    slope = slope_of(x) if callable(slope_of) else None
    if slope is None:
        h = TRACK_SLOPE_STEP
        slope = (float(track_lateral(x + h)) - float(track_lateral(x - h))) / (2.0 * h)
    return float(track_lateral(x)), float(slope)


@dataclass(frozen=True, eq=False)
class TFRModel:
    """Wheelset in a bogie frame, TFR formulation, contact data from a table.

    Parameters
    ----------
    table
        Contact table (conical for tests, or from the rigid contact geometry).
    parameters
        Inertia, suspension and friction (default: the reference case).
    creep
        Creep law (see :mod:`raildyn.tfr.creep_laws`); Kalker linear by default.
    frame_fixed
        Hold the bogie frame straight (a frame moving at constant speed along the
        centre line): the wheelset then sits on springs to a straight-moving frame,
        the model of formulas.md §5.
    spin
        Include the spin creepage (needs ``C23``; Polach uses it for the lateral force).
    gravitational_stiffness
        Include the lateral components of the normal forces (``-sigma Q tan d``).
    gyroscopic
        Include the wheelset's gyroscopic yaw moment ``-I_wy Omega phi_w'``.
    """

    table: ContactTable
    parameters: WheelsetInBogieParameters = field(default_factory=WheelsetInBogieParameters)
    creep: Callable[[ContactState], tuple[np.ndarray, np.ndarray]] = field(
        default_factory=KalkerLinear
    )
    frame_fixed: bool = False
    spin: bool = True
    gravitational_stiffness: bool = True
    gyroscopic: bool = True

    # ------------------------------------------------------------ derived data
    @property
    def wheel_load(self) -> float:
        """Static vertical load per wheel (N): half the weight of wheelset and frame."""
        p = self.parameters
        return 0.5 * (p.wheelset.mass + p.bogie_frame.mass) * GRAVITY

    @property
    def nominal_radius(self) -> float:
        """Rolling radius ``r0`` (m) in the centred position."""
        return self.table.nominal_radius

    def mass_matrix(self) -> np.ndarray:
        """Diagonal mass matrix (kg, kg m^2) of the five degrees of freedom."""
        p = self.parameters
        return np.diag(
            [
                p.wheelset.mass,
                p.wheelset.yaw_inertia,
                p.bogie_frame.mass,
                p.bogie_frame.yaw_inertia,
                p.bogie_frame.roll_inertia,
            ]
        )

    # ----------------------------------------------------------------- physics
    def contact(
        self,
        state: np.ndarray,
        speed: float,
        track_lateral: float = 0.0,
        clamp: bool = False,
        track_slope: float = 0.0,
    ) -> ContactOutput:
        """Creepages and creep forces at both wheels for one state.

        Parameters
        ----------
        state
            ``[q (5), q' (5), x]`` (SI), see :data:`COORDINATES`.
        speed
            Forward speed ``V`` (m/s).
        track_lateral
            Lateral displacement of the track centre line (m) at the wheelset.
        clamp
            Extrapolate the table instead of raising outside it (see
            :meth:`~raildyn.tfr.tables.ContactTable.evaluate`).
        track_slope
            Slope ``y_t'`` of the track's lateral displacement at the wheelset (-).
        """
        y_w, psi_w = state[0], state[1]
        vy_w, vpsi_w = state[N_DOF], state[N_DOF + 1]
        shift = y_w - track_lateral
        value, slope = self.table.evaluate(shift, clamp)
        r0 = self.table.nominal_radius
        radius = value[[_I["rolling_radius_right"], _I["rolling_radius_left"]]]
        angle = value[[_I["contact_angle_right"], _I["contact_angle_left"]]]
        arm = value[[_I["contact_lateral_right"], _I["contact_lateral_left"]]]
        roll = value[_I["roll"]]
        # The roll follows the shift relative to the rails, so its rate follows the
        # shift's rate y' - V y_t' (the wheelset runs over a displacement fixed in
        # space). In xi_y the relative yaw psi - y_t' and velocity y' - V y_t' leave
        # the absolute V psi - y': the rails do not move.
        roll_rate = slope[_I["roll"]] * (vy_w - speed * track_slope)
        spin_rate = speed / r0  # wheelset angular speed about its axle (no spin perturbation)
        cos_d = np.cos(angle)
        longitudinal = (radius - r0) / r0 + _SIGMA * arm * vpsi_w / speed
        lateral = (speed * psi_w - vy_w - radius * roll_rate) / (speed * cos_d)
        if self.spin:
            spin = (_SIGMA * spin_rate * np.sin(angle) - vpsi_w * cos_d) / speed
        else:
            spin = np.zeros(2)
        # Normal forces from vertical equilibrium of each wheel under its static load.
        q = self.wheel_load
        normal = q / cos_d
        # Hertz semi-axes scale with N^(1/3) from the table's load.
        scale = (q / self.table.wheel_load) ** (1.0 / 3.0)
        state_c = ContactState(
            normal_force=normal,
            semi_axis_a=value[[_I["semi_axis_a_right"], _I["semi_axis_a_left"]]] * scale,
            semi_axis_b=value[[_I["semi_axis_b_right"], _I["semi_axis_b_left"]]] * scale,
            c11=value[[_I["c11_right"], _I["c11_left"]]],
            c22=value[[_I["c22_right"], _I["c22_left"]]],
            c23=value[[_I["c23_right"], _I["c23_left"]]],
            longitudinal=longitudinal,
            lateral=lateral,
            spin=spin,
            speed=speed,
            shear_modulus=self.table.shear_modulus,
            poisson_ratio=self.table.poisson_ratio,
            friction=self.parameters.friction,
        )
        fx, fy = self.creep(state_c)
        fx = np.asarray(fx, dtype=float)
        fy = np.asarray(fy, dtype=float)
        # Lateral resultant on each wheel with its normal force eliminated by the
        # wheel's vertical equilibrium: F_eta / cos d - sigma Q tan d.
        lateral_track = fy / cos_d
        if self.gravitational_stiffness:
            lateral_track = lateral_track - _SIGMA * q * np.tan(angle)
        yaw_moment = float(arm[_RIGHT] * fx[_RIGHT] - arm[_LEFT] * fx[_LEFT])
        return ContactOutput(
            longitudinal_creepage=longitudinal,
            lateral_creepage=lateral,
            spin_creepage=spin,
            normal_force=normal,
            longitudinal_force=fx,
            lateral_force=fy,
            lateral_force_track=lateral_track,
            yaw_moment=yaw_moment,
            wheelset_roll=float(roll),
            wheelset_roll_rate=float(roll_rate),
        )

    def generalized_forces(
        self, contact: ContactOutput, state: np.ndarray, speed: float
    ) -> np.ndarray:
        """Right-hand sides (N, N m) of the five equations of motion (before ``M^-1``)."""
        p = self.parameters
        s = p.suspension
        b2 = s.half_spacing**2
        h = p.frame_height
        q, v = state[:N_DOF], state[N_DOF : 2 * N_DOF]
        y_w, psi_w, y_b, psi_b, phi_b = q
        vy_w, vpsi_w, vy_b, vpsi_b, vphi_b = v
        # Lateral and yaw suspension forces on the frame (equal and opposite on the wheelset).
        f_susp = 2.0 * s.lateral.stiffness * (y_w - y_b - h * phi_b) + 2.0 * s.lateral.damping * (
            vy_w - vy_b - h * vphi_b
        )
        m_susp = (
            2.0
            * b2
            * (
                s.longitudinal.stiffness * (psi_w - psi_b)
                + s.longitudinal.damping * (vpsi_w - vpsi_b)
            )
        )
        forces = np.empty(N_DOF)
        forces[0] = contact.lateral_force_track.sum() - f_susp
        gyro = 0.0
        if self.gyroscopic:
            # Gyroscopic yaw moment of the wheelset spinning at Omega = V / r0 while it
            # rolls at phi_w': M_z = -I_wy Omega phi_w' (Iwnicki 2006, ch. 8).
            omega = speed / self.table.nominal_radius
            gyro = p.wheelset.pitch_inertia * omega * contact.wheelset_roll_rate
        forces[1] = contact.yaw_moment - m_susp - gyro
        forces[2] = f_susp
        forces[3] = m_susp
        forces[4] = (
            -2.0 * b2 * s.vertical.stiffness * (phi_b - contact.wheelset_roll)
            - 2.0 * b2 * s.vertical.damping * (vphi_b - contact.wheelset_roll_rate)
            + h * f_susp
            + p.bogie_frame.mass * GRAVITY * h * np.sin(phi_b)
        )
        return forces

    def rhs(
        self,
        time: float,
        state: np.ndarray,
        speed: SpeedProfile,
        track_lateral: Callable[[float], float] | None = None,
    ) -> np.ndarray:
        """Time derivative of ``[q, q', x]`` for :func:`scipy.integrate.solve_ivp`."""
        v = speed(time)
        y_track, slope = track_lateral_and_slope(track_lateral, state[DISTANCE])
        contact = self.contact(state, v, y_track, clamp=True, track_slope=slope)
        forces = self.generalized_forces(contact, state, v)
        acc = forces / np.diag(self.mass_matrix())
        if self.frame_fixed:
            acc[2:] = 0.0
        out = np.empty_like(state)
        out[:N_DOF] = state[N_DOF : 2 * N_DOF]
        if self.frame_fixed:
            out[2:N_DOF] = 0.0
        out[N_DOF : 2 * N_DOF] = acc
        out[DISTANCE] = v
        return out
