"""Elastic contact of further wheel points (the flange): the hybrid two-point contact.

A :class:`~raildyn.railway.wheel_rail.WheelRailConstraint` holds one point of each wheel
on its rail (the tread), followed continuously. Any other part of the wheel that
reaches the rail (the flange on the gauge face) is, here, an *elastic* contact: at every
evaluation of the equations of motion each wheel is searched against its rail, away from
the constrained point, for the deepest interpenetration, and the contact forces there are
functions of the state. This is the hybrid of constrained and elastic wheel/rail contact
of Shabana, Zaazaa & Sugiyama (*Railroad Vehicle Dynamics*, 2008, ch. 5: the constraint
formulation for the tread, the elastic formulation for further points; also Shabana,
Zaazaa, Escalona & Sany, *J. Sound Vib.* 269, 2004, on two-point contact).

For each wheel (element row), at each right-hand side:

1. **Search** (:func:`elastic_points`): the wheel profile is sampled on its contact locus
   against the rail (:func:`raildyn.contact.geometry.sampled_gaps`, exact for a straight
   rail at any yaw); the basin of vertical gap around the constrained point's profile
   coordinate ``u_w`` is set aside (from the sample nearest it, downhill to its minimum,
   then uphill on both sides as far as the gap keeps rising); every other local minimum
   of the gap is refined to the equal-slope point with the exact splines
   (``raildyn.contact.geometry._refine``). Those that overlap are contact points,
   the deepest ``points_per_wheel`` kept.
2. **Penetration** ``delta = -g cos(gamma)`` (m), ``g`` the vertical gap at the
   equal-slope point, ``gamma`` the contact angle (first order in ``delta``); its rate
   ``delta_dot = (v_rail - v_wheel) . n`` from the material-point velocities.
3. **Normal force**, Hertz with Hunt & Crossley damping::

       N = max(0, K_h delta^(3/2) (1 + alpha delta_dot))

   ``K_h`` from the Hertz solution for the local curvature sums ``A, B``: the approach
   of a Hertz ellipse under ``N`` is ``delta = p0 b K(e) / E*`` with ``p0 = 3N/(2 pi a
   b)``, ``a, b ∝ N^(1/3)`` (Johnson, *Contact Mechanics*, 1985, sec. 4.2), so
   ``delta = delta_1 N^(2/3)`` and ``K_h = delta_1^(-3/2)`` with ``delta_1`` the
   approach under 1 N (:func:`raildyn.contact.normal.hertz_kernel`). The damping law is
   Hunt & Crossley (*J. Appl. Mech.* 42, 1975): for small losses the coefficient of
   restitution at impact speed ``v`` is ``e = 1 - 2 alpha v / 3``
   (``alpha = 3 (1 - e) / (2 v)``); the exact energy balance of a mass on this law,
   used by the tests, is ``F(-w_out) = F(w_in)`` for the approach rate ``w`` (positive
   closing) with ``F(w) = w / alpha - ln(1 + alpha w) / alpha^2``.
4. **Creep forces** at that point from the same creep model as the constrained contact
   (:func:`raildyn.contact.creep.compiled.creep_forces_kernel`), the creepages by
   :func:`raildyn.contact.creepage.creepage_kernel` with the contact frame, in the
   track frame ``A_t`` at the wheelset's station, ``t1 = e_x`` (the rail's tangent),
   ``n = (0, -sigma sin gamma, cos gamma)`` (from the rail into the wheel, the cant in
   ``A_t``), ``t2 = n x t1`` (:func:`contact_frame`).
5. The force ``N n + Fx t1 + Fy t2`` and moment ``Mz n`` act on the wheelset at the
   contact point, the opposite on the rail body (nothing when the rail is ground).

**Track geometry.** On a track with geometry (curves, transitions, cant, gauge widening,
irregularities; :mod:`raildyn.track`) the search runs in the track's cross-section at
the wheelset's station: :func:`raildyn.railway.wheel_pose.wheel_frame` gives the
wheelset's pose in the track frame ``A_t = R_z(psi) R_x(phi)`` at the foot point of its
centre (the constrained point's ``x`` starts that search), relative to the rail at its
placement (widening and irregularities subtracted). The rigid-geometry search takes the
rail straight along the local tangent over the contact's longitudinal lead ``X``
(millimetres): the rail's curve is left out to ``kappa X^2 / 2``, below 1e-7 m for
``X = 5 mm`` at ``R = 150 m``. In a cant ramp the rail is also taken level in the
section, although in the section's frame each rail is graded by ``g = h dphi/ds`` (``h``
its distance from the centre line, ``dphi/ds`` the cant gradient): a wheel yawed by
``psi``, its centre ``l0 sin(psi)`` off the section, is placed ``l0 psi g + r0 g^2 / 2``
too far from (or into) its rail, about 1.5 um at the most in the coach's 40 m ramp of
50 mm (``g = 6.3e-4``; ``tests/unit/railway/test_contact_jumps_transition.py``), against
a flange approach of tens of micrometres. The point maps back as ``r_w + A_t (X, Y - y, Z - z)``,
and its material velocities follow from the bodies' motion at that inertial point. The
contact point itself (its ``t1`` velocity, for the reference speed of the creepages)
travels with the wheelset along the track: ``s_dot (1 - kappa h)`` for a point at
horizontal offset ``h`` from the centre line (:func:`contact_placement`). The rail's
own lateral slope (a gauge-widening ramp, an irregularity's slope, about 1e-3 or less)
is not in ``t1``, as it is not in the search's yaw. Not supported: a vertical
alignment (:func:`supported_geometry`).

Non-convex points (the flange root of a worn wheel, ``B <= 0``) are not Hertzian; the
curvature sums are bounded below at ``CONFORMAL_RATIO`` times the larger one so that
the ellipse stays finite (a documented approximation of a conformal contact).

Why hybrid: the constraint keeps the tread contact exact (no stiff normal mode in the
tread, the normal force from the multipliers); until the flange touches, the element
costs its search only. A fully elastic model carries the tread's normal contact mode
throughout (about 220 Hz for the reference wheelset: 1200 kg on two treads with
``K_h = 9.2e10 N/m^1.5`` at 55 kN, ``delta = 0.07 mm``). Measurements in
``docs/flange_contact.md``.

:class:`ElasticWheelRailContact` is the element (a state force of
:class:`~raildyn.multibody.system.MultibodySystem`, Python reference path);
:mod:`raildyn.railway.engine` packs it and evaluates the same physics compiled
(:func:`elastic_forces_into`).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from raildyn.contact.creep.compiled import creep_forces_kernel
from raildyn.contact.creepage import MINIMUM_REFERENCE_SPEED, Creepage, creepage_kernel
from raildyn.contact.geometry import (
    _ANGLE,
    _GAP,
    _KRY,
    _KWX,
    _KWY,
    _NFIELD,
    _U_R,
    _U_W,
    _X,
    _Y,
    _Z,
    DEFAULT_SAMPLE_STEP,
    _fill_point,
    _refine,
    sampled_gaps,
    side_arrays,
)
from raildyn.contact.normal import ContactEllipse, Material, hertz_kernel
from raildyn.errors import ParameterError
from raildyn.multibody import kernels as mbk
from raildyn.multibody.rotations import g_matrix, rotation_matrix
from raildyn.railway.wheel_pose import wheel_frame

DEFAULT_DAMPING = 1.0
"""Hunt-Crossley damping factor ``alpha`` (s/m): restitution ``e ~ 1 - 2 alpha v / 3``,
0.93 at a 0.1 m/s flange impact."""

CONFORMAL_RATIO = 0.01
"""Lower bound of each Hertz curvature sum as a fraction of the other (-)."""

BASIN_CLEARANCE = 1.0e-4
"""Distance (m) along the wheel profile within which a refined minimum counts as the
constrained point itself."""

ELASTIC_FIELDS = (
    "normal_force", "penetration", "penetration_rate", "a", "b", "xi_x", "xi_y", "spin",
    "v_ref", "fx", "fy", "mz", "contact_angle", "wheel_u", "rail_u", "x", "y", "z",
    "force_y", "force_z",
)  # fmt: skip
"""Columns of an elastic contact point's output row (SI units, forces on the wheel,
``force_y, force_z`` its total contact force's lateral and vertical components in the
track frame, ``x, y, z`` the contact point)."""
N_ELASTIC = len(ELASTIC_FIELDS)
"""Length of an elastic contact point's output row."""
(E_N, E_DELTA, E_RATE, E_A, E_B, E_XIX, E_XIY, E_SPIN, E_VREF, E_FX, E_FY, E_MZ, E_ANGLE,
 E_UW, E_UR, E_PX, E_PY, E_PZ, E_FORCE_Y, E_FORCE_Z) = range(N_ELASTIC)  # fmt: skip


# --------------------------------------------------------------------------- search
@numba.njit(cache=True)
def _basin(gaps, ug, u_constrained):
    """``[lo, hi]``: the samples of the gap basin around ``u_constrained`` (module doc)."""
    n = ug.size
    i = min(max(np.searchsorted(ug, u_constrained), 0), n - 1)
    if gaps[i] == np.inf:
        return i, i
    while i > 0 and gaps[i - 1] < gaps[i]:
        i -= 1
    while i < n - 1 and gaps[i + 1] < gaps[i]:
        i += 1
    lo = i
    while lo > 0 and gaps[lo - 1] != np.inf and gaps[lo - 1] >= gaps[lo]:
        lo -= 1
    hi = i
    while hi < n - 1 and gaps[hi + 1] != np.inf and gaps[hi + 1] >= gaps[hi]:
        hi += 1
    return lo, hi


@numba.njit(cache=True)
def elastic_points(points, work, sigma, y, z, roll, yaw, tape, r0, wb, wc, ug, fg, f1g, rb, rc,
                   lo, vo, cc, sc, eta_t, z_t, u_t, u_constrained, constrained,
                   clearance=0.0):  # fmt: skip
    """Overlapping contact points of one wheel away from its constrained point.

    The pose and side data are those of :func:`raildyn.contact.geometry.deepest_overlap`
    (:func:`raildyn.contact.geometry.side_arrays`); ``u_constrained`` (m) the
    constrained point's wheel profile coordinate (ignored unless ``constrained``).
    ``points`` (P, 13) receives the geometry rows (layout of
    :mod:`raildyn.contact.geometry`), deepest first; ``work`` (2, samples). Returns the
    number found (at most P). ``clearance`` (m, default 0): also keep the minima whose
    normal gap is at most this (they have ``delta < 0``; the targets of a contact jump,
    :mod:`raildyn.railway.contact_jumps`).
    """
    gaps, guesses = work[0], work[1]
    cr, sr, cy, sy = math.cos(roll), math.sin(roll), math.cos(yaw), math.sin(yaw)
    sampled_gaps(gaps, guesses, sigma, y, z, cr, sr, cy, sy, tape, r0, ug, fg, f1g, eta_t, z_t, u_t)
    n = ug.size
    lo_b, hi_b = (-1, -1)
    if constrained:
        lo_b, hi_b = _basin(gaps, ug, u_constrained)
    depths = np.full(points.shape[0], -np.inf)
    row = np.empty(_NFIELD)
    found = 0
    for i in range(1, n - 1):
        # vertical gap of a sample; a normal gap up to clearance is vertical up to
        # clearance / cos(gamma), below 4 clearance for contact angles to 75 deg
        if lo_b <= i <= hi_b or gaps[i] == np.inf or gaps[i] > 1e-5 + 4.0 * clearance:
            continue
        if not (gaps[i] <= gaps[i - 1] and gaps[i] < gaps[i + 1]):
            continue
        u, ur, ok = _refine(i, ug, sigma, y, z, cr, sr, cy, sy, tape, r0, wb, wc, rb, rc, lo, vo,
                            cc, sc, guesses[i])  # fmt: skip
        if not ok or (constrained and abs(u - u_constrained) < BASIN_CLEARANCE):
            continue
        if not _fill_point(row, u, sigma, y, z, cr, sr, cy, sy, tape, r0, wb, wc, rb, rc, lo, vo,
                           cc, sc, ur):  # fmt: skip
            continue
        depth = -row[_GAP] * math.cos(row[_ANGLE])
        if depth <= -clearance:
            continue
        # insertion into the deepest-first list
        k = min(found, points.shape[0] - 1)
        if found == points.shape[0] and depth <= depths[k]:
            continue
        while k > 0 and depths[k - 1] < depth:
            depths[k] = depths[k - 1]
            points[k, :] = points[k - 1, :]
            k -= 1
        depths[k] = depth
        points[k, :] = row
        found = min(found + 1, points.shape[0])
    return found


# --------------------------------------------------------------------------- normal law
@numba.njit(cache=True)
def curvature_sums(row):
    """Hertz half sums ``(A, B)`` (1/m) of a geometry row, bounded (module docstring)."""
    a = 0.5 * row[_KWX]
    b = 0.5 * (row[_KWY] + row[_KRY])
    a = max(a, CONFORMAL_RATIO * b)
    b = max(b, CONFORMAL_RATIO * a)
    return a, b


@numba.njit(cache=True)
def hertz_stiffness(curvature_a, curvature_b, contact_modulus):
    """``K_h`` (N/m^1.5) of ``N = K_h delta^1.5`` for curvature sums ``A, B`` (1/m)."""
    approach_1 = hertz_kernel(1.0, curvature_a, curvature_b, contact_modulus)[3]
    return approach_1**-1.5


@numba.njit(cache=True)
def hunt_crossley(stiffness, delta, delta_dot, damping):
    """``N = max(0, K delta^1.5 (1 + alpha delta_dot))`` (N); zero for ``delta <= 0``."""
    if delta <= 0.0:
        return 0.0
    return max(0.0, stiffness * delta**1.5 * (1.0 + damping * delta_dot))


def nadal_limit(flange_angle, friction):
    """Nadal's limit ``Y/Q = (tan d - mu) / (1 + mu tan d)`` (-) of flange climbing.

    ``flange_angle`` ``d`` (rad), ``friction`` ``mu`` (-): the largest ratio of lateral
    to vertical force a wheel in single-point flange contact, sliding up the flange,
    holds before it climbs (Nadal, *Locomotives a vapeur*, 1908; Iwnicki (ed.),
    *Handbook of Railway Vehicle Dynamics*, 2006, sec. 8.2).
    """
    tan_d = np.tan(flange_angle)
    return (tan_d - friction) / (1.0 + friction * tan_d)


# --------------------------------------------------------------------------- compiled
@numba.njit(cache=True)
def contact_frame(sigma, angle, rotation):
    """``(t1, t2, n)`` (inertial) of a point at contact angle ``angle`` (rad).

    In the track frame ``A_t`` (``rotation``, columns tangent, lateral, normal;
    :func:`raildyn.railway.wheel_pose.wheel_frame`): ``t1 = e_x`` along the rail,
    ``n = (0, -sigma sin(angle), cos(angle))`` from the rail into the wheel (the cant is
    in ``A_t``), ``t2 = n x t1 = (0, cos(angle), sigma sin(angle))``.
    """
    sin_a = math.sin(angle)
    cos_a = math.cos(angle)
    t1 = rotation[:, 0].copy()
    n = -sigma * sin_a * rotation[:, 1] + cos_a * rotation[:, 2]
    t2 = cos_a * rotation[:, 1] + sigma * sin_a * rotation[:, 2]
    return t1, t2, n


@numba.njit(cache=True)
def contact_placement(qw, qwd, row, track, rotation, t1):
    """The inertial contact point (3,) of a geometry ``row`` and the velocity (3,) of the
    contact point itself along ``t1`` (it moves with the wheelset along the track).

    ``track = (y_rel, z_rel, kappa, offset)``: the pose of the search (the wheelset centre
    in the track frame relative to the rail placement), the curvature (1/m) of the centre
    line and the centre's horizontal offset (m) from it
    (:func:`raildyn.railway.wheel_pose.wheel_frame`). The point is
    ``r_w + A_t (X, Y - y_rel, Z - z_rel)``. A point held in the cross-section that
    travels with the wheelset moves along the track at ``s_dot (1 - kappa h)`` (``h`` its
    horizontal offset from the centre line), and ``s_dot = (v_w . t1) / (1 - kappa
    h_w)`` from the wheelset centre's velocity; on a straight track this is ``v_w . e_x``.
    """
    y_rel, z_rel, kappa, offset = track
    local = np.empty(3)
    local[0] = row[_X]
    local[1] = row[_Y] - y_rel
    local[2] = row[_Z] - z_rel
    point = qw[0:3] + mbk.mv(rotation, local)
    # horizontal offset of the point: its lateral cos(phi) minus its vertical sin(phi)
    h = offset + local[1] * rotation[2, 2] - local[2] * rotation[2, 1]
    along = mbk.dot(qwd[0:3], t1) * (1.0 - kappa * h) / (1.0 - kappa * offset)
    return point, along * t1


@numba.njit(cache=True)
def point_forces(qw, qwd, qr, qrd, track, rotation, sigma, row, damping, contact_modulus,
                 minimum_speed, p, has_creep, out, gen_w, gen_r):  # fmt: skip
    """Forces of one elastic contact point (geometry ``row``) on wheel and rail.

    ``qw, qwd`` the wheelset's 7 coordinates and rates, ``qr, qrd`` the rail's (the
    ground placement and zeros for a ground rail); ``track`` and ``rotation`` the pose
    of the search and the track frame there (:func:`contact_placement`). Fills ``out``
    (:data:`ELASTIC_FIELDS`) and the generalised forces ``gen_w`` (7), ``gen_r`` (7).
    """
    t1, t2, n = contact_frame(sigma, row[_ANGLE], rotation)
    point, contact_velocity = contact_placement(qw, qwd, row, track, rotation, t1)
    arm_w = mbk.rotate_transpose(qw[3:7], point - qw[0:3])
    arm_r = mbk.rotate_transpose(qr[3:7], point - qr[0:3])
    v_w = mbk.point_velocity(qw, qwd, arm_w)
    v_r = mbk.point_velocity(qr, qrd, arm_r)
    omega_w = 2.0 * mbk.mv(mbk.g_mat(qw[3:7]), qwd[3:7])
    omega_r = 2.0 * mbk.mv(mbk.g_mat(qr[3:7]), qrd[3:7])
    delta = -row[_GAP] * math.cos(row[_ANGLE])
    rate = mbk.dot(v_r - v_w, n)
    ca, cb = curvature_sums(row)
    stiffness = hertz_stiffness(ca, cb, contact_modulus)
    normal = hunt_crossley(stiffness, delta, rate, damping)
    xi_x, xi_y, spin, v_ref = creepage_kernel(
        t1, t2, n, v_w, omega_w, v_r, omega_r, contact_velocity, max(minimum_speed, 1e-300)
    )
    a = b = fx = fy = mz = 0.0
    if has_creep:
        _, _, _, _, m_h, n_h = hertz_kernel(1.0, ca, cb, contact_modulus)
        a, b, fx, fy, mz = creep_forces_kernel(normal, ca, cb, m_h, n_h, xi_x, xi_y, spin,
                                               v_ref, p)  # fmt: skip
    elif normal > 0.0:
        a, b = hertz_kernel(normal, ca, cb, contact_modulus)[0:2]
    force = normal * n + fx * t1 + fy * t2
    moment = mz * n
    gen_w[:] = mbk.point_force_generalized(qw[3:7], arm_w, force)
    gen_w[3:7] += mbk.moment_generalized(qw[3:7], moment)
    gen_r[:] = mbk.point_force_generalized(qr[3:7], arm_r, -force)
    gen_r[3:7] += mbk.moment_generalized(qr[3:7], -moment)
    lateral = mbk.dot(force, rotation[:, 1])  # the track frame's components
    vertical = mbk.dot(force, rotation[:, 2])
    values = (normal, delta, rate, a, b, xi_x, xi_y, spin, v_ref, fx, fy, mz, row[_ANGLE],
              row[_U_W], row[_U_R], point[0], point[1], point[2], lateral, vertical)  # fmt: skip
    for j in range(N_ELASTIC):
        out[j] = values[j]


# Columns of the element index table (one row per wheel) and its number table.
X_WHEEL, X_RAIL, X_U_CONSTRAINED, X_CREEP, X_POINTS, X_OUT = range(6)
X_SAMPLES, X_WB, X_WC, X_RB, X_RC, X_TABLE, X_IRR = 6, 8, 10, 12, 14, 16, 18
N_ELASTIC_INDEX = 20
(Y_SIGMA, Y_TAPE, Y_R0, Y_LO, Y_VO, Y_CC, Y_SC, Y_DAMPING, Y_MODULUS, Y_MINIMUM_SPEED,
 Y_RAIL) = range(11)  # fmt: skip
N_ELASTIC_NUMBERS = Y_RAIL + 7


@numba.njit(cache=True)
def elastic_forces_into(q, s, qd, tables, creep, rhs, out):
    """Generalised forces of every elastic wheel/rail contact into ``rhs`` (n_q part).

    ``tables = (index, numbers, samples, breaks, coefficients, rail_tables,
    irregularities)`` as packed by :mod:`raildyn.railway.engine`; ``out`` (n_points,
    :data:`N_ELASTIC`) receives every point's row (zeros where no point is in contact).
    """
    index, numbers, samples, breaks, coefficients, rail_tables, irregularities = tables
    zero7 = np.zeros(7)
    gen_w = np.empty(7)
    gen_r = np.empty(7)
    out[:, :] = 0.0
    for k in range(index.shape[0]):
        row = index[k]
        nu = numbers[k]
        w, r = row[X_WHEEL], row[X_RAIL]
        qw, qwd = q[7 * w : 7 * w + 7], qd[7 * w : 7 * w + 7]
        ground = nu[Y_RAIL : Y_RAIL + 7].copy()
        qr = ground if r < 0 else q[7 * r : 7 * r + 7]
        qrd = zero7 if r < 0 else qd[7 * r : 7 * r + 7]
        irr = irregularities[row[X_IRR] : row[X_IRR + 1]]
        constrained = row[X_U_CONSTRAINED] >= 0
        # the foot-point search starts at the constrained point's x (surface [phi, u_w, x, u_r])
        guess = s[row[X_U_CONSTRAINED] + 1] if constrained else np.nan
        pose, rotation, curve = wheel_frame(q, 7 * w, -1 if r < 0 else 7 * r, ground, irr, guess)
        y_rel, z_rel, roll, yaw = pose
        track = (y_rel, z_rel, curve[0], curve[1])
        s0, s1 = row[X_SAMPLES], row[X_SAMPLES + 1]
        t0, t1 = row[X_TABLE], row[X_TABLE + 1]
        n_points = row[X_POINTS]
        points = np.empty((n_points, _NFIELD))
        work = np.empty((2, s1 - s0))
        u_c = s[row[X_U_CONSTRAINED]] if constrained else 0.0
        found = elastic_points(
            points, work, nu[Y_SIGMA], y_rel, z_rel, roll, yaw, nu[Y_TAPE], nu[Y_R0],
            breaks[row[X_WB] : row[X_WB + 1]], coefficients[:, row[X_WC] : row[X_WC + 1]],
            samples[0, s0:s1], samples[1, s0:s1], samples[2, s0:s1],
            breaks[row[X_RB] : row[X_RB + 1]], coefficients[:, row[X_RC] : row[X_RC + 1]],
            nu[Y_LO], nu[Y_VO], nu[Y_CC], nu[Y_SC], rail_tables[0, t0:t1], rail_tables[1, t0:t1],
            rail_tables[2, t0:t1], u_c, constrained,
        )  # fmt: skip
        cr = row[X_CREEP]
        p = creep[max(cr, 0)]
        for j in range(found):
            point_forces(qw, qwd, qr, qrd, track, rotation, nu[Y_SIGMA], points[j],
                         nu[Y_DAMPING], nu[Y_MODULUS], nu[Y_MINIMUM_SPEED], p, cr >= 0,
                         out[row[X_OUT] + j], gen_w, gen_r)  # fmt: skip
            rhs[7 * w : 7 * w + 7] += gen_w
            if r >= 0:
                rhs[7 * r : 7 * r + 7] += gen_r


# --------------------------------------------------------------------------- element
class ElasticWheel:
    """A wheel in elastic contact only (no contact constraint): the fully elastic option.

    Parameters
    ----------
    contact
        The :class:`~raildyn.railway.wheel_rail.WheelRailContact` (profiles, placement).
    wheelset
        The wheelset body.
    rail
        The rail body, or ``None`` (ground at the rail's placement).
    name
        Label (default ``"<side>_elastic"``).
    """

    def __init__(self, contact, wheelset, rail=None, name: str | None = None):
        self.contact = contact
        self.bodies = (wheelset,) if rail is None else (wheelset, rail)
        self.name = name or f"{contact.side.label}_elastic"
        self._ground_rail = contact.rail.body_coordinates()


def _constrained(wheel) -> bool:
    return not isinstance(wheel, ElasticWheel)


def supported_geometry(geometry) -> bool:
    """True if the elastic search and contact frame hold on ``geometry``: ``None`` (the
    straight track along ``x``) or any level track (tangents, transitions, curves, cant,
    gauge widening, irregularities). A vertical alignment is not: the track frame is not
    pitched (:class:`raildyn.track.TrackGeometry`), so on a grade the elastic normal would
    lie off the rail's tangent plane by the grade angle."""
    return geometry is None or not geometry.vertical


def check_geometry(geometry, name) -> None:
    """Refuse, naming ``name`` (the element or option), a track geometry with a vertical
    alignment (:func:`supported_geometry`)."""
    if not supported_geometry(geometry):
        raise ParameterError(
            "geometry.vertical", name,
            "flange_contact is not available on a graded track (vertical alignment): the "
            "elastic contact frame is not pitched with the rail",
        )  # fmt: skip


class ElasticWheelRailContact:
    """Elastic contact of further points of each wheel on its rail (module docstring).

    A state force of a :class:`~raildyn.multibody.system.MultibodySystem` (no
    multipliers); the compiled engine evaluates it with :func:`elastic_forces_into`.
    This class is the Python reference implementation.

    Parameters
    ----------
    system
        The multibody system.
    constraints
        Per wheel, its :class:`~raildyn.railway.wheel_rail.WheelRailConstraint` (hybrid:
        the search leaves out the basin of the constrained point) or an
        :class:`ElasticWheel` (fully elastic: the whole profile is searched, use
        ``points_per_wheel >= 2`` for tread and flange).
    creep_forces
        The constrained contacts' :class:`~raildyn.railway.contact_forces.WheelRailCreepForces`:
        its creep model, friction, material and minimum speed serve the elastic points
        too. ``None``: normal forces only (material ``material``).
    damping
        Hunt-Crossley factor ``alpha`` (s/m, >= 0, below 100).
    points_per_wheel
        Elastic points kept per wheel (deepest first; 1 to 4).
    sample_step
        Spacing (m) of the wheel samples of the search.
    material
        Elastic constants when ``creep_forces`` is ``None``.
    """

    def __init__(self, system, constraints, creep_forces=None, damping: float = DEFAULT_DAMPING,
                 points_per_wheel: int = 1, sample_step: float = DEFAULT_SAMPLE_STEP,
                 material: Material | None = None):  # fmt: skip
        damping = float(damping)
        if not (math.isfinite(damping) and 0.0 <= damping < 100.0):
            raise ParameterError(
                "flange_contact.damping", damping, "must be a Hunt-Crossley factor in [0, 100) s/m"
            )
        if int(points_per_wheel) != points_per_wheel or not 1 <= points_per_wheel <= 4:
            raise ParameterError(
                "flange_contact.points_per_wheel", points_per_wheel, "must be 1, 2, 3 or 4"
            )
        if not (math.isfinite(sample_step) and 1e-5 <= sample_step <= 2e-3):
            raise ParameterError(
                "flange_contact.sample_step", sample_step, "must be in [1e-5, 2e-3] m"
            )
        for wheel in constraints:
            check_geometry(wheel.contact.rail.geometry, wheel.name)
        self.system = system
        self.constraints = tuple(constraints)
        self.creep_forces = creep_forces
        self.damping = damping
        self.points_per_wheel = int(points_per_wheel)
        self.sample_step = float(sample_step)
        if creep_forces is not None:
            material = creep_forces.material
        self.material = material or Material()
        self.minimum_speed = (
            MINIMUM_REFERENCE_SPEED if creep_forces is None else creep_forces.minimum_speed
        )
        self.sides = [self._side(c) for c in self.constraints]
        self.values = np.zeros((len(self.constraints) * self.points_per_wheel, N_ELASTIC))

    @property
    def name(self) -> str:
        return "elastic contact of " + ", ".join(c.name for c in self.constraints)

    def _side(self, constraint):
        wheel, rail = constraint.contact.wheel, constraint.contact.rail
        arrays = side_arrays(
            wheel.profile, rail.profile, rail.placement, wheel.sigma,
            wheel.tape_circle_offset, wheel.nominal_radius, self.sample_step,
        )  # fmt: skip
        if arrays[14].size < 3:
            raise ParameterError(
                f"{constraint.name}.rail_profile", rail.profile,
                "has no rising stretch for a second contact point",
            )  # fmt: skip
        return arrays

    def _bodies(self, constraint, q, qd):
        sys_ = self.system
        w = sys_.coordinate_slice(constraint.bodies[0])
        if len(constraint.bodies) == 1:
            return q[w], qd[w], constraint._ground_rail.copy(), np.zeros(7), None, w
        r = sys_.coordinate_slice(constraint.bodies[1])
        return q[w], qd[w], q[r], qd[r], r, w

    def points(self, q, s, k, clearance: float = 0.0, whole: bool = False):
        """Geometry rows (count, 13) of the elastic points of wheel ``k`` and the pose
        ``(y_rel, z_rel, kappa, offset, A_t)`` (:func:`contact_placement`).

        ``clearance`` (m): also the minima of the gap clear of the rail by up to this;
        ``whole``: search the whole profile (the constrained basin too).
        """
        constraint = self.constraints[k]
        arrays = self.sides[k]
        w = self.system.coordinate_slice(constraint.bodies[0]).start
        r = -1
        if len(constraint.bodies) > 1:
            r = self.system.coordinate_slice(constraint.bodies[1]).start
        rail = constraint.contact.rail
        surface = s[self.system.surface_slice(constraint)] if _constrained(constraint) else None
        guess = np.nan if surface is None else float(surface[2])  # the constrained point's x
        pose, rotation, curve = wheel_frame(
            np.ascontiguousarray(q, dtype=float), w, r, rail.body_coordinates(), rail.table(), guess
        )
        constrained = surface is not None and not whole
        u_c = float(surface[1]) if constrained else 0.0
        points = np.empty((max(self.points_per_wheel, 4 if whole else 1), _NFIELD))
        work = np.empty((2, arrays[5].size))
        sigma, tape, r0, wb, wc, ug, fg, f1g, rb, rc, lo, vo, cc, sc, eta, zt, ut = arrays
        found = elastic_points(points, work, sigma, pose[0], pose[1], pose[2], pose[3], tape, r0,
                               wb, wc, ug, fg, f1g, rb, rc, lo, vo, cc, sc, eta, zt, ut, u_c,
                               constrained, float(clearance))  # fmt: skip
        return points[:found], (pose[0], pose[1], curve[0], curve[1], rotation)

    def point_state(self, constraint, row, pose, q, qd):
        """``(values (N_ELASTIC,), force, moment, point)`` of one point (Python path)."""
        qw, qwd, qr, qrd, _, _ = self._bodies(constraint, q, qd)
        sigma = constraint.contact.wheel.sigma
        angle = row[_ANGLE]
        y_rel, z_rel, kappa, offset, rotation = pose
        local = np.array([0.0, -sigma * math.sin(angle), math.cos(angle)])
        t1, n = np.ascontiguousarray(rotation[:, 0]), rotation @ local  # the track frame there
        t2 = np.cross(n, t1)
        point = qw[0:3] + rotation @ np.array([row[_X], row[_Y] - y_rel, row[_Z] - z_rel])
        # the contact point travels with the wheelset along the track (contact_placement)
        h = offset + (row[_Y] - y_rel) * rotation[2, 2] - (row[_Z] - z_rel) * rotation[2, 1]
        along = float(qwd[0:3] @ t1) * (1.0 - kappa * h) / (1.0 - kappa * offset)
        a_w, a_r = rotation_matrix(qw[3:7]), rotation_matrix(qr[3:7])
        omega_w = 2.0 * g_matrix(qw[3:7]) @ qwd[3:7]
        omega_r = 2.0 * g_matrix(qr[3:7]) @ qrd[3:7]
        a_dot_w = _rotation_rate(a_w, omega_w)
        a_dot_r = _rotation_rate(a_r, omega_r)
        v_w = qwd[0:3] + a_dot_w @ (a_w.T @ (point - qw[0:3]))
        v_r = qrd[0:3] + a_dot_r @ (a_r.T @ (point - qr[0:3]))
        delta = -row[_GAP] * math.cos(angle)
        rate = float(np.dot(v_r - v_w, n))
        ca, cb = curvature_sums(row)
        stiffness = hertz_stiffness(ca, cb, self.material.contact_modulus)
        normal = 0.0
        if delta > 0.0:  # Hunt & Crossley, as hunt_crossley()
            normal = max(0.0, stiffness * delta**1.5 * (1.0 + self.damping * rate))
        xi_x, xi_y, spin, v_ref = creepage_kernel(t1, t2, n, v_w, omega_w, v_r, omega_r,
                                                  along * t1, self.minimum_speed)  # fmt: skip
        a = b = fx = fy = mz = 0.0
        if normal > 0.0:
            a, b = hertz_kernel(normal, ca, cb, self.material.contact_modulus)[0:2]
            if self.creep_forces is not None:
                cf = self.creep_forces
                forces = cf.creep_model.forces(
                    Creepage(xi_x, xi_y, spin), normal, ContactEllipse(a, b), cf.material,
                    cf.friction, speed=v_ref,
                )  # fmt: skip
                fx, fy, mz = forces.longitudinal, forces.lateral, forces.spin_moment
        force = normal * n + fx * t1 + fy * t2
        values = np.array([normal, delta, rate, a, b, xi_x, xi_y, spin, v_ref, fx, fy, mz, angle,
                           row[_U_W], row[_U_R], *point, force @ rotation[:, 1],
                           force @ rotation[:, 2]])  # fmt: skip
        return values, force, mz * n, point

    def __call__(self, t, q, s, qd, sd, multipliers):
        """Generalised forces ``(Q_q, None)`` (state-force protocol); fills ``values``."""
        q = np.asarray(q, dtype=float)
        qd = np.asarray(qd, dtype=float)
        out = np.zeros(q.size)
        self.values[:] = 0.0
        for k, constraint in enumerate(self.constraints):
            rows, pose = self.points(q, s, k)
            qw, _, qr, _, r_slice, w_slice = self._bodies(constraint, q, qd)
            for j, row in enumerate(rows):
                values, force, moment, point = self.point_state(constraint, row, pose, q, qd)
                self.values[k * self.points_per_wheel + j] = values
                out[w_slice] += _generalized(qw, point, force, moment)
                if r_slice is not None:
                    out[r_slice] += _generalized(qr, point, -force, -moment)
        return out, None


def _rotation_rate(a, omega):
    """``A_dot = omega~ A`` (inertial angular velocity)."""
    return np.cross(omega, a.T).T


def _generalized(q7, point, force, moment):
    """``[F, 2 G^T (r x F + M)]``: the generalised force of a force at a world point."""
    arm = point - q7[0:3]
    return np.concatenate((force, 2.0 * g_matrix(q7[3:7]).T @ (np.cross(arm, force) + moment)))


def static_approach(system, q, weight: float, bracket: float = 1.0e-3) -> float:
    """Drop (m) of the first body of ``q`` at which its elastic contacts carry ``weight`` (N).

    Bisection on the sum of the vertical contact forces of the compiled ``system`` at rest
    (no surface parameters: wheels in elastic contact only), between no drop and
    ``bracket`` (m); the static elastic approach of fully elastic wheels.
    """
    none = np.zeros(0)

    def lift(drop):
        lowered = np.array(q, dtype=float)
        lowered[2] -= drop
        y = system.pack(lowered, none, np.zeros(system.n_q), none)
        return system.evaluator.elastic_outputs(0.0, y)["force_z"].sum() - weight

    low, high = 0.0, float(bracket)
    for _ in range(60):  # 1e-3 / 2^60: far below round-off
        mid = 0.5 * (low + high)
        low, high = (mid, high) if lift(mid) < 0.0 else (low, mid)
    return 0.5 * (low + high)
