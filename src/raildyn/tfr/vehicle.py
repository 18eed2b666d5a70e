"""A generic track-following (TFR) vehicle built from a vehicle description.

:func:`tfr_vehicle` turns any :class:`~raildyn.vehicle.description.VehicleDescription`
(the same one the inertial-frame model is built from) and a track
(:class:`~raildyn.track.geometry.TrackGeometry`, curves with cant and transitions)
into the conventional equations of motion of small displacements about track-following
frames (Wickens, *Fundamentals of Rail Vehicle Dynamics*, 2003, ch. 2-5; Iwnicki (ed.),
*Handbook of Railway Vehicle Dynamics*, 2006, ch. 7-8). ``docs/tfr.md`` derives them.

Coordinates, each relative to the body's own track frame at ``s + x_b``
(:mod:`raildyn.tfr.track_frames`):

* a wheelset: lateral ``y`` and yaw ``psi`` (its roll from its contact table against
  the lateral shift; no vertical, pitch or spin perturbation, as VAMPIRE);
* any other body: lateral, vertical, roll, pitch, yaw, less the angles a
  :class:`~raildyn.vehicle.description.RotationLock` of the description locks;

plus their rates and the distance ``s`` of the vehicle's reference point
(``ds/dt = V``). The state is ``[q, q', s]``.

Equations (``F``, ``M`` the suspension's loads in the body's frame, ``a_u`` the
unbalanced lateral acceleration, ``g_n = g cos phi_t - V^2 kappa sin phi_t``)::

    m y''   = F_y - m a_u(s_b)             [+ sum of the wheels' lateral forces]
    m z''   = F_z - m g_n(s_b)
    I_x phi''   = M_x - I_x V^2 phi_t''(s_b)
    I_y theta'' = M_y
    I_z psi''   = M_z - I_z V^2 kappa'(s_b)  [+ contact yaw moment - I_wy Omega (phi_w' + V phi_t')]

and for each wheel ``s`` of a wheelset (``sigma_R = -1``, ``sigma_L = +1``) the
creepages of the reference model (:mod:`raildyn.tfr.model`) with the curving terms::

    xi_x = (r_s - r0) / r0 + sigma_s l_s (psi' / V + kappa)
    xi_y = (V psi - y' - r_s phi_w') / (V cos d_s)
    spin = (sigma_s Omega sin d_s - (psi' + V kappa) cos d_s) / V

The wheel loads follow at every evaluation from each wheelset's quasi-static vertical
and roll equilibrium (it has no vertical or roll coordinate), moments about the axle with
the contacts at ``(sigma l_s, -r0)``::

    Q_R + Q_L = m g_n - F_z
    sum_s sigma_s (l_s - r0 tan d_s) Q_s + r0 sum_s F_eta,s / cos d_s
        = -M_x + I_x V^2 phi_t'' - I_wy Omega (psi' + V kappa)

(``F_z``, ``M_x`` the suspension's loads on the wheelset; the normal force ``Q / cos d``
has the moment ``sigma Q (l - r0 tan d)``; the creep forces' lateral components act at
``r0`` below the axle; the last term is the spinning axle's gyroscopic roll moment).
The creep forces depend on the loads, so the split is solved by a fixed-point step and
a secant step (``LOAD_PASSES``). The normal forces are ``Q_s / cos d_s``.
``load_transfer=False`` keeps the static loads of level, straight track on both wheels
(the reference TFR model's).

A lateral track irregularity ``y_t(s)`` (``track_lateral``, both rails together) turns
each wheelset's contact variables into ones relative to the rails at its station
``s_w``: the shift ``y - y_t``, the yaw ``psi - y_t'`` and the lateral velocity
``y' - V y_t'``, which drives its roll rate ``phi_w' = (d phi_w / dy) (y' - V y_t')``
(a rail laid at a small angle ``a`` carries a wheelset running along it without roll
rate). In ``xi_y`` the ``y_t'`` of the yaw and of the velocity cancel, so the creepages
of the rails' rolling keep the absolute ``V psi - y'``; only the roll-rate term and the
tables' shift change. ``y_t'`` is the central difference of ``track_lateral`` over
``raildyn.tfr.model.TRACK_SLOPE_STEP`` (1 mm).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from raildyn.conventions import GRAVITY
from raildyn.errors import ParameterError, require_positive
from raildyn.tfr import suspension as sus
from raildyn.tfr.creep_laws import ContactState, KalkerLinear, LibraryCreepLaw, PolachFast
from raildyn.tfr.model import track_lateral_and_slope
from raildyn.tfr.speed import SpeedProfile
from raildyn.tfr.tables import CHANNEL_INDEX, ContactTable
from raildyn.tfr.track_frames import TrackFrames, unbalanced_acceleration
from raildyn.tfr.vehicle_kernel import LOAD_PASSES
from raildyn.vehicle import description as vd

#: The body coordinates of the full displacement vector ``u`` (translation, rotation).
FULL = ("longitudinal", "lateral", "vertical", "roll", "pitch", "yaw")
BODY_DOF = ("lateral", "vertical", "roll", "pitch", "yaw")
WHEELSET_DOF = ("lateral", "yaw")
_SIGMA = np.array([-1.0, 1.0])  # right, left

_I = CHANNEL_INDEX
_RADIUS = [_I["rolling_radius_right"], _I["rolling_radius_left"]]
_ANGLE = [_I["contact_angle_right"], _I["contact_angle_left"]]
_ARM = [_I["contact_lateral_right"], _I["contact_lateral_left"]]
_A = [_I["semi_axis_a_right"], _I["semi_axis_a_left"]]
_B = [_I["semi_axis_b_right"], _I["semi_axis_b_left"]]
_C11 = [_I["c11_right"], _I["c11_left"]]
_C22 = [_I["c22_right"], _I["c22_left"]]
_C23 = [_I["c23_right"], _I["c23_left"]]
_ROLL = _I["roll"]


def split_loads(total: float, moment: float, arms: np.ndarray) -> np.ndarray:
    """``(Q_R, Q_L)`` (N) from ``Q_R + Q_L = total`` and ``arms . Q = moment`` (N m).

    ``arms = sigma_s (l_s - r0 tan d_s)``: the roll arms about the axle of the vertical
    loads with the normal forces' lateral components at ``r0`` below it.
    """
    left = (moment - arms[0] * total) / (arms[1] - arms[0])
    return np.array([total - left, left])


@dataclass(frozen=True)
class TFRBody:
    """One body of a TFR vehicle.

    ``offset`` (m): design position ahead of the reference point (its frame is at
    ``s + offset``); ``centre`` (m): centre of mass in its frame at the design position;
    ``dof``: its free coordinates (names of :data:`FULL`), ``first``: index of the first
    in ``q``.
    """

    name: str
    mass: float
    inertia: tuple[float, float, float]
    offset: float
    centre: tuple[float, float, float]
    is_wheelset: bool
    dof: tuple[str, ...]
    first: int


@dataclass(frozen=True)
class WheelsetContact:
    """Contact quantities of one wheelset (index 0 right, 1 left; forces on the wheels).

    ``vertical_load``: the wheel loads ``Q`` (N, track-normal components of the contact
    forces); ``normal_force``: ``Q / cos d`` (N, zero on a lifted wheel).
    """

    lateral_shift: float
    longitudinal_creepage: np.ndarray
    lateral_creepage: np.ndarray
    spin_creepage: np.ndarray
    normal_force: np.ndarray
    vertical_load: np.ndarray
    longitudinal_force: np.ndarray
    lateral_force: np.ndarray
    lateral_force_track: np.ndarray
    yaw_moment: float
    roll: float
    roll_rate: float

    @property
    def track_lateral_force(self) -> float:
        """``Y`` (N): the lateral force of the rails on the wheelset in the track plane."""
        return float(self.lateral_force_track.sum())


def creep_law_of(spec: vd.TrackSpec):
    """The TFR creep law of a track description's ``creep_model`` and friction."""
    if spec.creep_model == "kalker_linear":
        return KalkerLinear()
    if spec.creep_model == "polach":
        return PolachFast()
    from raildyn.contact.creep import creep_model

    return LibraryCreepLaw(creep_model(spec.creep_model, friction=spec.friction))


@dataclass(eq=False)
class TFRVehicle:
    """A vehicle description in the TFR formulation; build it with :func:`tfr_vehicle`."""

    description: vd.VehicleDescription
    bodies: tuple[TFRBody, ...]
    tables: dict[str, ContactTable]
    wheel_loads: dict[str, float]
    creep: Callable[[ContactState], tuple[np.ndarray, np.ndarray]]
    frames: TrackFrames
    axial: sus.AxialElements
    torsion: sus.TorsionElements
    centres: np.ndarray
    friction: float
    spin: bool = True
    gravitational_stiffness: bool = True
    gyroscopic: bool = True
    track_lateral: Callable[[float], float] | None = None
    load_transfer: bool = True
    _design: dict = field(default_factory=dict, repr=False)

    # ------------------------------------------------------------ bookkeeping
    @property
    def n_dof(self) -> int:
        """Number of coordinates ``q``."""
        return sum(len(b.dof) for b in self.bodies)

    @property
    def state_size(self) -> int:
        """Length of the state ``[q, q', s]``."""
        return 2 * self.n_dof + 1

    @property
    def distance_index(self) -> int:
        return 2 * self.n_dof

    @property
    def wheelsets(self) -> tuple[TFRBody, ...]:
        return tuple(b for b in self.bodies if b.is_wheelset)

    @property
    def coordinate_names(self) -> tuple[str, ...]:
        """``"<body> <coordinate>"`` for each entry of ``q``."""
        return tuple(f"{b.name} {d}" for b in self.bodies for d in b.dof)

    def index(self, body: str, coordinate: str) -> int:
        """Index in ``q`` of a body's coordinate (e.g. ``("wheelset_1", "lateral")``)."""
        for b in self.bodies:
            if b.name == body and coordinate in b.dof:
                return b.first + b.dof.index(coordinate)
        raise ParameterError("coordinate", (body, coordinate), "is not a coordinate of the model")

    @property
    def total_mass(self) -> float:
        return float(sum(b.mass for b in self.bodies))

    def initial_state(self, start_distance: float = 0.0) -> np.ndarray:
        """The static equilibrium at rest in the frames, at ``start_distance`` (m)."""
        state = np.zeros(self.state_size)
        state[: self.n_dof] = self._design["static"]
        state[self.distance_index] = start_distance
        return state

    # ------------------------------------------------------------ kinematics
    def full_displacements(self, q: np.ndarray, qd: np.ndarray, shifts: np.ndarray,
                           shift_rates: np.ndarray | None = None):  # fmt: skip
        """``(u, u')`` of every frame ``(n_frames, 6)``, wheelset roll from the tables.

        ``shifts``: each wheelset's lateral shift relative to the track (m), in order;
        ``shift_rates`` its rate (m/s, default: the absolute lateral velocity, right
        without a track irregularity), which drives the roll rate.
        Returns also the wheelsets' table values and slopes.
        """
        n_frames = self.centres.shape[0]
        u = np.zeros((n_frames, 6))
        ud = np.zeros((n_frames, 6))
        values = []
        for k, b in enumerate(self.bodies):
            for m, name in enumerate(b.dof):
                col = FULL.index(name)
                u[k, col] = q[b.first + m]
                ud[k, col] = qd[b.first + m]
        w = 0
        for k, b in enumerate(self.bodies):
            if not b.is_wheelset:
                continue
            if b.name not in self.tables:  # while building: the static state, centred
                values.append((None, None))
                w += 1
                continue
            value, slope = self.tables[b.name].evaluate(shifts[w], clamp=True)
            rate = ud[k, 1] if shift_rates is None else shift_rates[w]
            u[k, 3] = value[_ROLL]
            ud[k, 3] = slope[_ROLL] * rate
            values.append((value, slope))
            w += 1
        return u, ud, values

    def _suspension_loads(self, u, ud, s, speed):
        """Suspension forces and moments on every frame in its own axes (N, N m)."""
        n_frames = self.centres.shape[0]
        forces = np.zeros((n_frames, 3))
        moments = np.zeros((n_frames, 3))
        poses = self.frames.at(s)
        axial = self.axial
        if axial.kind.size:
            ri0, rj0, axis0 = sus._positions(axial, self.centres, u, poses)
            delta = np.einsum("na,na->n", axis0, rj0 - ri0) - self._design["delta0"]
            rate = sus.deflection_rates(axial, ud, poses, axis0)
            if self.frames.geometry is not None:
                h = sus.FRAME_STEP
                plus = sus.deflections(axial, self.centres, u, self.frames.at(s + h))
                minus = sus.deflections(axial, self.centres, u, self.frames.at(s - h))
                rate = rate + speed * (plus - minus) / (2.0 * h)
            f = sus.axial_forces(axial, delta, rate)
            sus.add_axial_loads(axial, f, axis0, u, poses, forces, moments)
        if self.torsion.frame_i.size:
            frame_rates = np.zeros(self.torsion.frame_i.size)
            if self.frames.geometry is not None:
                h = sus.FRAME_STEP
                plus = sus.torsion_twists(self.torsion, u, self.frames.at(s + h))
                minus = sus.torsion_twists(self.torsion, u, self.frames.at(s - h))
                frame_rates = speed * (plus - minus) / (2.0 * h)
            sus.add_torsion_loads(self.torsion, u, ud, poses, frame_rates, moments)
        return forces, moments, poses

    # ------------------------------------------------------------ contact
    def wheelset_contact(
        self, body: TFRBody, value, slope, shift, psi, vy, vpsi, speed, curvature, support=None
    ) -> WheelsetContact:
        """Creepages and creep forces of one wheelset (see the module docstring).

        ``support``: ``(total, moment)`` of :meth:`wheelset_support` (N, N m), the loads
        the wheels carry together and the roll moment their contact forces balance; the
        wheel loads then follow from :func:`split_loads` with the creep forces' moment (a
        fixed-point step, then secant steps: ``LOAD_PASSES``). ``None`` or without
        ``load_transfer``: the static load on both wheels.
        """
        table = self.tables[body.name]
        r0 = table.nominal_radius
        radius, angle, arm = value[_RADIUS], value[_ANGLE], value[_ARM]
        roll_rate = slope[_ROLL] * vy
        omega = speed / r0
        cos_d = np.cos(angle)
        longitudinal = (radius - r0) / r0 + _SIGMA * arm * (vpsi / speed + curvature)
        lateral = (speed * psi - vy - radius * roll_rate) / (speed * cos_d)
        if self.spin:
            spin = (_SIGMA * omega * np.sin(angle) - (vpsi + speed * curvature) * cos_d) / speed
        else:
            spin = np.zeros(2)

        def forces(loads, scale):
            fx, fy = self.creep(
                ContactState(
                    normal_force=loads / cos_d,
                    semi_axis_a=value[_A] * scale,
                    semi_axis_b=value[_B] * scale,
                    c11=value[_C11],
                    c22=value[_C22],
                    c23=value[_C23],
                    longitudinal=longitudinal,
                    lateral=lateral,
                    spin=spin,
                    speed=speed,
                    shear_modulus=table.shear_modulus,
                    poisson_ratio=table.poisson_ratio,
                    friction=self.friction,
                )
            )
            return np.asarray(fx, dtype=float), np.asarray(fy, dtype=float)

        q = self.wheel_loads[body.name]
        if support is None or not self.load_transfer:
            loads = np.array([q, q])
            fx, fy = forces(q, (q / table.wheel_load) ** (1.0 / 3.0))
        else:
            total, moment = support
            # Roll arms of the vertical loads about the axle: the normal force N = Q/cos d
            # at (sigma l, -r0) along (-sigma sin d, cos d) has the moment sigma Q (l - r0 tan d).
            arms = _SIGMA * (arm - r0 * np.tan(angle))
            loads = split_loads(total, moment, arms)
            previous = residual_before = 0.0
            for k in range(LOAD_PASSES + 1):
                bearing = np.maximum(loads, 0.0)
                fx, fy = forces(bearing, (bearing / table.wheel_load) ** (1.0 / 3.0))
                if k == LOAD_PASSES:
                    break
                creep_moment = r0 * (fy[0] / cos_d[0] + fy[1] / cos_d[1])
                trial = split_loads(total, moment - creep_moment, arms)
                residual = loads[1] - trial[1]
                if k == 0 or residual == residual_before:
                    left = trial[1]
                else:  # secant step on Q_L - T(Q_L) = 0 (T: the split with the creep moment)
                    slope_r = (residual - residual_before) / (loads[1] - previous)
                    left = loads[1] - residual / slope_r
                previous, residual_before = loads[1], residual
                loads = np.array([total - left, left])
        lateral_track = fy / cos_d
        if self.gravitational_stiffness:
            lateral_track = lateral_track - _SIGMA * loads * np.tan(angle)
        return WheelsetContact(
            lateral_shift=float(shift),
            longitudinal_creepage=longitudinal,
            lateral_creepage=lateral,
            spin_creepage=spin,
            normal_force=np.maximum(loads, 0.0) / cos_d,
            vertical_load=loads,
            longitudinal_force=fx,
            lateral_force=fy,
            lateral_force_track=lateral_track,
            yaw_moment=float(arm[0] * fx[0] - arm[1] * fx[1]),
            roll=float(value[_ROLL]),
            roll_rate=float(roll_rate),
        )

    def wheelset_support(self, k: int, forces, moments, qd, poses, speed):
        """``(total, moment)`` of wheelset frame ``k``: the vertical load its wheels carry
        together, ``m g_n - F_z`` (N), and the roll moment about its axle their contact
        forces balance (N m), ``-M_x + I_x V^2 phi_t'' - I_wy Omega (psi' + V kappa)``.

        The wheelset has no vertical or roll coordinate: both equilibria are quasi-static
        (``z'' = 0``, the roll acceleration that of its track frame; the table roll's own
        acceleration is left out). ``F_z``, ``M_x``: the suspension's loads on it in its
        frame; ``g_n`` the weight and centrifugal terms normal to the canted track plane;
        the last term the gyroscopic roll moment of the spinning axle yawing at
        ``psi' + V kappa`` (the counterpart of the yaw equation's ``-I_wy Omega phi'``).
        """
        b = self.bodies[k]
        cant, curvature = poses.cant[k], poses.curvature[k]
        g_n = GRAVITY * np.cos(cant) - speed**2 * curvature * np.sin(cant)
        total = b.mass * g_n - forces[k, 2]
        moment = -moments[k, 0] + b.inertia[0] * speed * speed * poses.cant_second[k]
        if self.gyroscopic:
            omega = speed / self.tables[b.name].nominal_radius
            moment -= b.inertia[1] * omega * (qd[b.first + 1] + speed * poses.curvature[k])
        return total, moment

    def vertical_loads(self, state: np.ndarray, speed: float) -> np.ndarray:
        """``Q_R + Q_L`` (N) of every wheelset at ``state`` and ``speed`` (m/s, may be 0):
        its vertical equilibrium (:meth:`wheelset_support`), no contact needed."""
        n = self.n_dof
        q, qd, s = state[:n], state[n : 2 * n], float(state[2 * n])
        shifts, _, rates = self._relative_contact_motion(q, qd, s, speed)
        u, ud, _ = self.full_displacements(q, qd, shifts, rates)
        forces, moments, poses = self._suspension_loads(u, ud, s, speed)
        frames = [k for k, b in enumerate(self.bodies) if b.is_wheelset]
        return np.array([self.wheelset_support(k, forces, moments, qd, poses, speed)[0]
                         for k in frames])  # fmt: skip

    def track_alignment(self, s: float) -> tuple[np.ndarray, np.ndarray]:
        """``(y_t, y_t')`` of the lateral track irregularity at every wheelset's station
        ``s + x_w`` (m, rad): zeros without ``track_lateral``; the slope by central
        differences over 1 mm (``raildyn.tfr.model.TRACK_SLOPE_STEP``)."""
        pairs = [track_lateral_and_slope(self.track_lateral, s + b.offset)
                 for b in self.wheelsets]  # fmt: skip
        return np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])

    def _shifts(self, q: np.ndarray, s: float) -> np.ndarray:
        firsts = [b.first for b in self.wheelsets]
        return q[firsts] - self.track_alignment(s)[0]

    def _relative_contact_motion(self, q, qd, s, speed):
        """Each wheelset's ``(shift, yaw, lateral velocity)`` relative to the rails at its
        station (m, rad, m/s): the absolute ones less ``(y_t, y_t', V y_t')``."""
        value, slope = self.track_alignment(s)
        firsts = np.array([b.first for b in self.wheelsets], dtype=int)
        return q[firsts] - value, q[firsts + 1] - slope, qd[firsts] - speed * slope

    def contacts(self, state: np.ndarray, speed: float) -> list[WheelsetContact]:
        """The contact quantities of every wheelset at ``state`` and ``speed`` (m/s)."""
        return self.accelerations(state, speed)[1]

    # ------------------------------------------------------------ equations
    def accelerations(self, state: np.ndarray, speed: float, with_contact: bool = True):
        """``(q'', contacts)`` at ``state`` and forward ``speed`` (m/s)."""
        n = self.n_dof
        q, qd, s = state[:n], state[n : 2 * n], float(state[2 * n])
        shifts, yaws, rates = self._relative_contact_motion(q, qd, s, speed)
        u, ud, values = self.full_displacements(q, qd, shifts, rates)
        forces, moments, poses = self._suspension_loads(u, ud, s, speed)
        a_u = unbalanced_acceleration(speed, poses.curvature, poses.cant)
        g_n = GRAVITY * np.cos(poses.cant) - speed**2 * poses.curvature * np.sin(poses.cant)
        acc = np.empty(n)
        contacts = []
        w = 0
        for k, b in enumerate(self.bodies):
            m = b.mass
            ix, iy, iz = b.inertia
            load = {
                "lateral": forces[k, 1] - m * a_u[k],
                "vertical": forces[k, 2] - m * g_n[k],
                "roll": moments[k, 0] - ix * speed**2 * poses.cant_second[k],
                "pitch": moments[k, 1],
                "yaw": moments[k, 2] - iz * speed**2 * poses.curvature_rate[k],
            }
            if b.is_wheelset:
                if with_contact:
                    value, slope = values[w]
                    psi, vy, vpsi = yaws[w], rates[w], qd[b.first + 1]
                    support = self.wheelset_support(k, forces, moments, qd, poses, speed)
                    c = self.wheelset_contact(
                        b, value, slope, shifts[w], psi, vy, vpsi, speed, poses.curvature[k],
                        support,
                    )  # fmt: skip
                    contacts.append(c)
                    load["lateral"] += c.track_lateral_force
                    load["yaw"] += c.yaw_moment
                if self.gyroscopic and with_contact:
                    # Gyroscopic yaw moment of the axle spinning at Omega = V / r0 while it
                    # rolls (relative roll from the table plus the track's cant rate).
                    omega = speed / self.tables[b.name].nominal_radius
                    roll_rate = ud[k, 3] + speed * poses.cant_rate[k]
                    load["yaw"] -= iy * omega * roll_rate
                w += 1
            inertia = {"lateral": m, "vertical": m, "roll": ix, "pitch": iy, "yaw": iz}
            for j, name in enumerate(b.dof):
                acc[b.first + j] = load[name] / inertia[name]
        return acc, contacts

    def rhs(self, time: float, state: np.ndarray, speed: SpeedProfile) -> np.ndarray:
        """Time derivative of ``[q, q', s]`` for :func:`scipy.integrate.solve_ivp`."""
        v = speed(time)
        n = self.n_dof
        acc, _ = self.accelerations(state, v)
        out = np.empty_like(state)
        out[:n] = state[n : 2 * n]
        out[n : 2 * n] = acc
        out[2 * n] = v
        return out

    # ------------------------------------------------------------ compiled path
    def compiled(self) -> bool:
        """Whether :meth:`fast_rhs` uses the compiled kernels (Kalker linear or Polach, no
        anti-roll bar; a ``track_lateral`` irregularity is evaluated in Python, three
        calls per wheelset and evaluation); else it is :meth:`rhs`."""
        return isinstance(self.creep, KalkerLinear | PolachFast) and self.torsion.frame_i.size == 0

    def fast_rhs(self, speed: SpeedProfile):
        """``f(t, x)`` for :func:`scipy.integrate.solve_ivp`: the compiled kernels of
        :mod:`raildyn.tfr.vehicle_kernel` when :meth:`compiled`, else :meth:`rhs`."""
        if not self.compiled():
            return lambda t, x: self.rhs(t, x, speed)
        from raildyn.tfr import vehicle_kernel as vk

        arrays = self._kernel_arrays()
        n = self.n_dof
        n_frames = self.centres.shape[0]
        wheelset_frames = arrays["wheelset_frames"]
        full_index = arrays["full_index"]
        has_track = self.frames.geometry is not None
        h = sus.FRAME_STEP
        contact = np.empty((len(wheelset_frames), 6))
        n_rows = arrays["coefficients"].shape[2]
        values = np.empty((len(wheelset_frames), n_rows))
        slopes = np.empty((len(wheelset_frames), n_rows))
        shifts = np.empty(len(wheelset_frames))
        wheelset_ints = arrays["wheelset_ints"]
        firsts = wheelset_ints[:, 1]
        irregular = self.track_lateral is not None
        roll = vk.ROLL
        constant = speed.constant if speed.is_constant else None
        straight = self.frames.straight
        rot = np.stack([straight.rotation] * 3)
        origin = np.stack([straight.origin] * 3)
        jets = np.zeros((3, n_frames, 5))

        def rhs(t: float, x: np.ndarray) -> np.ndarray:
            v = constant if constant is not None else speed(t)
            s = float(x[2 * n])
            u = np.zeros((n_frames, 6))
            ud = np.zeros((n_frames, 6))
            u.ravel()[full_index] = x[:n]
            ud.ravel()[full_index] = x[n : 2 * n]
            if has_track:
                for k, at in enumerate((s, s + h, s - h)):
                    self.frames.poses_into(at, rot[k], origin[k], jets[k])
            # The tables first (the wheelsets' roll enters the suspension), then the
            # suspension, then the contacts with the loads the suspension leaves.
            relative = x
            if irregular:  # the wheelsets' contact variables relative to the rails
                value, slope = self.track_alignment(s)
                relative = x.copy()
                relative[firsts] -= value
                relative[firsts + 1] -= slope
                relative[n + firsts] -= v * slope
            shifts[:] = relative[firsts]
            vk.tables_kernel(
                arrays["breaks"], arrays["coefficients"], arrays["table_slices"], shifts,
                values, slopes,
            )  # fmt: skip
            for w, k in enumerate(wheelset_frames):
                u[k, 3] = values[w, roll]
                ud[k, 3] = slopes[w, roll] * relative[n + firsts[w]]
            forces = np.zeros((n_frames, 3))
            moments = np.zeros((n_frames, 3))
            vk.suspension_kernel(
                arrays["element_ints"], arrays["element_reals"], self.centres, u, ud, rot,
                origin, has_track, v, h, forces, moments,
            )  # fmt: skip
            vk.contacts_kernel(
                relative, n, v, wheelset_ints, arrays["body_reals"], jets[0], forces, moments,
                values, slopes, arrays["wheelset_parameters"], self.gyroscopic, contact,
            )  # fmt: skip
            out = np.empty_like(x)
            out[:n] = x[n : 2 * n]
            acc = out[n : 2 * n]
            vk.bodies_kernel(
                x, v, arrays["body_ints"], arrays["body_reals"], jets[0], forces, moments,
                contact, self.gyroscopic, acc,
            )  # fmt: skip
            out[2 * n] = v
            return out

        return rhs

    def _kernel_arrays(self) -> dict:
        if "kernel" in self._design:
            return self._design["kernel"]
        a = self.axial
        reals = np.column_stack(
            (a.point_i, a.point_j, a.axis, a.stiffness, a.damping, a.preload, a.clearance,
             np.where(a.force_limit > 0.0, a.force_limit, 1.0), self._design["delta0"])
        ).reshape(-1, 15)  # fmt: skip
        ints = np.column_stack((a.kind, a.frame_i, a.frame_j)).reshape(-1, 3).astype(np.int64)
        body_ints = np.full((len(self.bodies), 8), -1, dtype=np.int64)
        body_reals = np.zeros((len(self.bodies), 5))
        full_index, wheelset_frames, wheelset_first = [], [], []
        breaks, coefficients, slices, parameters = [], [], [], []
        nb = nc = 0
        for k, b in enumerate(self.bodies):
            cols = [FULL.index(d) for d in b.dof]
            full_index += [6 * k + c for c in cols]
            body_ints[k, :3] = (b.first, len(b.dof), -1)
            body_ints[k, 3 : 3 + len(cols)] = cols
            body_reals[k, :4] = (b.mass, *b.inertia)
            if not b.is_wheelset:
                continue
            body_ints[k, 2] = len(wheelset_frames)
            wheelset_frames.append(k)
            wheelset_first.append(b.first)
            table = self.tables[b.name]
            body_reals[k, 4] = table.nominal_radius
            breaks.append(table.breaks)
            coefficients.append(table.coefficients)
            slices.append((nb, nb + table.breaks.size, nc, nc + table.coefficients.shape[1]))
            nb += table.breaks.size
            nc += table.coefficients.shape[1]
            q = self.wheel_loads[b.name]
            polach = isinstance(self.creep, PolachFast)
            parameters.append(
                np.array([
                    table.nominal_radius, q, (q / table.wheel_load) ** (1.0 / 3.0),
                    table.shear_modulus, table.poisson_ratio, self.friction, float(polach),
                    self.creep.k_adhesion if polach else 1.0,
                    self.creep.k_slip if polach else 1.0,
                    float(self.spin), float(self.gravitational_stiffness), table.wheel_load,
                    float(self.load_transfer),
                ])
            )  # fmt: skip
        out = {
            "element_ints": np.ascontiguousarray(ints),
            "element_reals": np.ascontiguousarray(reals),
            "body_ints": body_ints,
            "body_reals": body_reals,
            "full_index": np.array(full_index, dtype=np.int64),
            "wheelset_frames": wheelset_frames,
            "wheelset_ints": np.array([wheelset_frames, wheelset_first], dtype=np.int64).T.copy(),
            "breaks": np.ascontiguousarray(np.concatenate(breaks)),
            "coefficients": np.ascontiguousarray(np.concatenate(coefficients, axis=1)),
            "table_slices": np.array(slices, dtype=np.int64).reshape(-1, 4),
            "wheelset_parameters": np.ascontiguousarray(np.array(parameters)),
        }
        self._design["kernel"] = out
        return out

    # ------------------------------------------------------------ steady states
    def steady_state(self, speed: float, distance: float, guess: np.ndarray | None = None):
        """Positions ``q`` (SI) of steady running at ``speed`` with the reference point at
        ``distance`` (m): ``q'' = 0`` with ``q' = 0`` (a steady state on a constant curve,
        where the frames' poses do not change with ``s``).

        Newton's method on the generalised forces, to 1e-12 of the vehicle's weight.
        """
        n = self.n_dof
        inertia = self._inertias()
        state = np.zeros(self.state_size)
        state[2 * n] = distance

        def residual(q):
            state[:n] = q
            acc, _ = self.accelerations(state, speed)
            return acc * inertia / self._force_scale

        q0 = self._design["static"] if guess is None else np.asarray(guess, dtype=float)
        return newton(residual, q0, f"steady state at {speed} m/s, s = {distance} m")

    @property
    def _force_scale(self) -> float:
        return self.total_mass * GRAVITY

    def _inertias(self) -> np.ndarray:
        out = np.empty(self.n_dof)
        for b in self.bodies:
            inertia = {"lateral": b.mass, "vertical": b.mass, "roll": b.inertia[0]}
            inertia.update(pitch=b.inertia[1], yaw=b.inertia[2])
            for j, name in enumerate(b.dof):
                out[b.first + j] = inertia[name]
        return out

    # ------------------------------------------------------------ linear analysis
    def state_matrix(self, speed: float, relative_step: float = 1e-6) -> np.ndarray:
        """Jacobian of ``[q', q'']`` about the static state on straight track at ``speed``.

        Central differences of :meth:`fast_rhs` (the distance ``s`` is not a state of
        the linear model), ``(2n, 2n)``.
        """
        v = require_positive("speed", speed)
        rhs = self.fast_rhs(SpeedProfile(v))
        size = 2 * self.n_dof
        base = self.initial_state()
        a = np.empty((size, size))
        for col in range(size):
            plus = base.copy()
            minus = base.copy()
            plus[col] += relative_step
            minus[col] -= relative_step
            df = rhs(0.0, plus) - rhs(0.0, minus)
            a[:, col] = df[:size] / (2.0 * relative_step)
        return a

    def describe(self) -> str:
        d = self.description
        return (
            f"{d.name} (vehicle description, track-following frame): {len(self.wheelsets)} "
            f"wheelsets, {len(self.bodies) - len(self.wheelsets)} bodies, {self.n_dof} DOF"
        )


# ------------------------------------------------------------------ building
def newton(residual, x0, what: str, tolerance: float = 1e-12, steps: int = 30) -> np.ndarray:
    """Newton's method with a central-difference Jacobian (step 1e-7 in SI units)."""
    x = np.array(x0, dtype=float)
    r = residual(x)
    for _ in range(steps):
        if np.max(np.abs(r)) < tolerance:
            return x
        jac = np.empty((r.size, x.size))
        for k in range(x.size):
            e = np.zeros_like(x)
            e[k] = 1e-7
            jac[:, k] = (residual(x + e) - residual(x - e)) / 2e-7
        x = x - np.linalg.solve(jac, r)
        r = residual(x)
    if np.max(np.abs(r)) < 1e3 * tolerance:
        return x
    raise ParameterError(what, float(np.max(np.abs(r))), "Newton's method did not converge")


def _bodies(description: vd.VehicleDescription) -> list[TFRBody]:
    locked = {(j.body, j.angle) for j in description.joints}  # "roll", "pitch", "yaw"
    out = []
    first = 0
    for w in description.wheelsets:
        out.append(
            TFRBody(w.name, w.mass, tuple(w.inertia), w.x, (0.0, 0.0, 0.0), True,
                    WHEELSET_DOF, first)
        )  # fmt: skip
        first += len(WHEELSET_DOF)
    for b in description.bodies:
        dof = tuple(d for d in BODY_DOF if (b.name, d) not in locked)
        centre = (0.0, float(b.position[1]), float(b.position[2]))
        out.append(
            TFRBody(b.name, b.mass, tuple(b.inertia), float(b.position[0]), centre, False,
                    dof, first)
        )  # fmt: skip
        first += len(dof)
    return out


def _tables(description, tables, wheel_loads, shift_limit) -> dict[str, ContactTable]:
    """Each wheelset's own table: given, or from the rigid contact geometry of its
    profiles on the description's rails (one table per distinct profile pair and load)."""
    from raildyn.tfr.tables import table_from_geometry
    from raildyn.vehicle.build import track_of, wheelset_profiles_of

    if isinstance(tables, ContactTable):
        return {w.name: tables for w in description.wheelsets}
    given = dict(tables or {})
    unknown = set(given) - {w.name for w in description.wheelsets}
    if unknown:
        raise ParameterError("tables", sorted(unknown), "are not wheelsets of the vehicle")
    cache: dict = {}
    out = {}
    for w in description.wheelsets:
        if w.name in given:
            if not isinstance(given[w.name], ContactTable):
                raise ParameterError(f"tables[{w.name!r}]", given[w.name], "must be a ContactTable")
            out[w.name] = given[w.name]
            continue
        key = (w.wheel_profile, w.nominal_radius, w.back_to_back,
               round(wheel_loads[w.name], 3))  # fmt: skip
        if key not in cache:
            track = track_of(description.track, description.source)
            profiles = wheelset_profiles_of(w, description.source)
            cache[key] = table_from_geometry(track, profiles, wheel_loads[w.name],
                                             shift_limit=shift_limit)  # fmt: skip
        out[w.name] = cache[key]
    return out


def _static_equilibrium(vehicle: TFRVehicle) -> np.ndarray:
    """Static positions of the non-wheelset bodies (wheelsets centred) on straight track,
    by Newton's method on the suspension and gravity loads; and the wheel loads from the
    suspension's vertical forces on each wheelset."""
    n = vehicle.n_dof
    free = [b.first + j for b in vehicle.bodies if not b.is_wheelset for j in range(len(b.dof))]
    inertia = vehicle._inertias()
    state = np.zeros(vehicle.state_size)
    state[2 * n] = 0.0
    frames = vehicle.frames
    vehicle.frames = TrackFrames(None, frames.offsets)  # straight, level
    try:

        def residual(x):
            state[free] = x
            acc, _ = vehicle.accelerations(state, 1.0, with_contact=False)
            return acc[free] * inertia[free] / vehicle._force_scale

        q = np.zeros(n)
        if free:
            q[free] = newton(residual, np.zeros(len(free)), "static equilibrium")
        state[:n] = q
        shifts = np.zeros(len(vehicle.wheelsets))
        u, ud, _ = vehicle.full_displacements(state[:n], state[n : 2 * n], shifts)
        forces, _, _ = vehicle._suspension_loads(u, ud, 0.0, 1.0)
    finally:
        vehicle.frames = frames
    loads = {}
    for k, b in enumerate(vehicle.bodies):
        if b.is_wheelset:
            total = b.mass * GRAVITY - forces[k, 2]
            if total <= 0.0:
                raise ParameterError(
                    f"wheelset {b.name!r}", total, "carries no load in static equilibrium (N)"
                )
            loads[b.name] = 0.5 * total
    return q, loads


def tfr_vehicle(
    description: vd.VehicleDescription,
    track=None,
    *,
    tables: ContactTable | dict[str, ContactTable] | None = None,
    creep=None,
    spin: bool = True,
    gravitational_stiffness: bool = True,
    gyroscopic: bool = True,
    track_lateral: Callable[[float], float] | None = None,
    load_transfer: bool = True,
    table_shift_limit: float = 0.009,
) -> TFRVehicle:
    """The TFR model of a vehicle description on a track.

    Parameters
    ----------
    description
        The vehicle (checked first); drives are not used (the speed is prescribed).
    track
        :class:`~raildyn.track.geometry.TrackGeometry` (curves, transitions, cant), or
        ``None`` for an endless straight track. The reference point (``x = 0`` of the
        description) is at the state's distance ``s``; every body must stay on the track.
    tables
        One :class:`ContactTable` for every wheelset, a dict ``{wheelset: table}``, or
        ``None``: each wheelset's table from the rigid contact geometry of its wheel
        profile on the description's rail (:func:`raildyn.tfr.tables.table_from_geometry`)
        at its static wheel load.
    creep
        Creep law (:mod:`raildyn.tfr.creep_laws`); default from the description's
        ``creep_model`` and friction.
    spin, gravitational_stiffness, gyroscopic
        Terms of the wheelset equations, as :class:`raildyn.tfr.model.TFRModel`.
    track_lateral
        Lateral displacement (m) of the track centre line against distance (m), e.g. an
        irregularity of both rails (the contact tables are read at ``y - y_track``).
    load_transfer
        Wheel loads from each wheelset's quasi-static vertical and roll equilibrium at
        every evaluation (default); ``False``: the static loads of straight level track
        on both wheels (the hand-written reference model's).
    table_shift_limit
        Half the range of lateral shift (m) the tables made from the contact geometry
        cover (``tables=None``); beyond it a run stops (the wheelset left its table) and
        a steady state extrapolates.
    """
    description.check()
    table_shift_limit = require_positive("table_shift_limit", table_shift_limit)
    bodies = _bodies(description)
    frame_of = {b.name: k for k, b in enumerate(bodies)}
    axial, torsion, ground_offsets = sus.collect_elements(description, frame_of, len(bodies))
    offsets = [b.offset for b in bodies] + ground_offsets
    centres = np.array([b.centre for b in bodies] + [(0.0, 0.0, 0.0)] * len(ground_offsets))
    if creep is None:
        creep = creep_law_of(description.track)
    if track_lateral is not None and not callable(track_lateral):
        raise ParameterError("track_lateral", track_lateral, "must be callable s -> y (m)")
    vehicle = TFRVehicle(
        description=description,
        bodies=tuple(bodies),
        tables={},
        wheel_loads={},
        creep=creep,
        frames=TrackFrames(track, offsets),
        axial=axial,
        torsion=torsion,
        centres=centres,
        friction=description.track.friction,
        spin=spin,
        gravitational_stiffness=gravitational_stiffness,
        gyroscopic=gyroscopic,
        track_lateral=track_lateral,
        load_transfer=bool(load_transfer),
    )
    # Design deflections on straight track with every body at rest in its frame.
    straight = TrackFrames(None, offsets).straight
    zero = np.zeros((centres.shape[0], 6))
    vehicle._design["delta0"] = (
        sus.deflections(axial, centres, zero, straight) if axial.kind.size else np.zeros(0)
    )
    static, loads = _static_equilibrium(vehicle)
    vehicle._design["static"] = static
    vehicle.wheel_loads.update(loads)
    vehicle.tables.update(_tables(description, tables, loads, table_shift_limit))
    return vehicle


__all__ = ["TFRBody", "TFRVehicle", "WheelsetContact", "creep_law_of", "tfr_vehicle"]
