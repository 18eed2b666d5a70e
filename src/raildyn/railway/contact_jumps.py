"""Jumps of a constrained contact point: the fold of its gap basin, handled as an event.

A :class:`~raildyn.railway.wheel_rail.WheelRailConstraint` follows one point of its
wheel continuously: the equal-slope point at the bottom of a basin of the gap function
between wheel and rail (the gap along the contact locus as a function of the wheel's
lateral profile coordinate ``u_w``). Its five equations stay solvable as long as that
basin exists. The basin ceases to exist at a **fold**: where the gap's second derivative
along the profile vanishes. At an equal-slope point the second derivative of the gap
is, up to a positive factor, the lateral curvature sum of Hertz's problem
(Johnson, *Contact Mechanics*, 1985, sec. 4.1)::

    B = (k_wy + k_ry) / 2,   k_wy = -f_w'' / (1 + f_w'^2)^(3/2),   k_ry likewise of f_r

(``f_w, f_r`` the wheel and rail profiles, curvatures positive where convex; the wheel's
is negative in a hollow tread or a flange root). As ``B -> 0`` the minimum merges with
the neighbouring maximum of the gap, the constraint's Jacobian ``C_s`` loses rank and
the surface-parameter rates grow like ``1 / B`` (the point races along the profile); for
``B < 0`` the point is a maximum of the gap, not a contact. The constrained point must
then **jump**: to the contact of the same wheel on the far side of the vanished
maximum, which the hybrid model already carries as an elastic point
(:mod:`raildyn.railway.flange_contact`).

Other reasons a point could be said to jump, and why they are not jump events here:

* *the constrained point's normal force falls to zero while an elastic point of the
  same wheel carries the load*: that is wheel lift (the flange climbs, or the wheel
  leaves the rail); it stays the derailment event of
  :mod:`raildyn.railway.derailment`, so that the ``Y/Q`` at lift against Nadal's limit
  keeps its meaning;
* *the global minimum of the gap moving elsewhere* (the rigid-geometry jump, e.g. tread
  to flange at 9.475 mm on the reference pair): the hybrid keeps both points, the
  constrained one and the elastic one, and no jump is needed;
* *the point leaving a profile's domain*: the constraint kernels report it
  (``WHEEL_OUTSIDE`` / ``RAIL_OUTSIDE``) and the run fails there with the wheel named.

The event (:class:`ContactJumpCheck`) is, over the constrained contacts that have an
elastic element, the largest of ``g_k = max(FOLD_RATIO - B_k / A_k, d_k / MERGE_DEPTH -
1)``, rising through zero:

* ``B / A`` falls to :data:`FOLD_RATIO` (``A`` the longitudinal curvature sum, ``1 / (2
  r)`` for a wheel of rolling radius ``r``): the basin still exists, and the bound is the
  one below which the elastic element no longer treats a point as Hertzian
  (:data:`raildyn.railway.flange_contact.CONFORMAL_RATIO`); ``B`` and ``A`` depend only
  on ``u_w, u_r`` and the splines (two spline evaluations, ``_ratios``);
* ``d``, the depth of the lowest sample of the search's basin below the constrained
  point, exceeds :data:`MERGE_DEPTH`: the barrier to the neighbouring basin is no longer
  resolved by the samples, and from then on the search would set the neighbour aside
  with the constrained basin and its elastic force would vanish (one sampled-gap scan,
  ``_merged_depths``). Both depths are read in the search's geometry (the rail straight
  and level in the track's cross-section at the wheelset's centre) on the true
  surfaces: the constrained point's own depth is the vertical gap's minimum refined with
  the exact splines from its ``u_w``, not the gap the constraint holds (zero, or the
  offset below). The two differ by the search's approximations: in a cant ramp each
  rail is graded by ``g = h dphi/ds`` in the section's frame (``h`` its distance from the
  centre line), and a wheel yawed by ``psi`` has its centre ``l0 sin(psi)`` off the
  section, so the search places the point ``l0 psi g + r0 g^2 / 2`` off the rail (1.0 um
  for the coach's leading wheelset 9 m into a 40 m ramp of 50 mm at 2.3 mrad: the size of
  :data:`MERGE_DEPTH`); with an offset ``delta0`` the constraint's point (the equal-slope
  point of the wheel's parallel surface) lies off the true surfaces' minimum (1.1 um
  higher, 0.5 mm along the profile at the coach's flange root, ``delta0`` = 97 um). Read
  from the constraint's gap, each was taken for a merged basin and stopped the coach's
  tight-curve run (``docs/flange_contact.md``). A jump whose seat returns to the old point
  (the margin and the search disagreeing on the basin) raises :class:`ContactJumpError`
  rather than recurring at the same time.

Both are compiled and evaluated over a whole block of steps of the compiled step loop at
once (``Event.batch``).

At the event, :meth:`ContactJumpCheck.jump`:

1. takes the deepest minimum of that wheel's gap other than the constrained point (the
   search of :func:`raildyn.railway.flange_contact.elastic_points` over the whole
   profile: after the fold the constrained basin has merged with its neighbour), an
   elastic point when it overlaps, or, if none does, the one closest to the rail
   within :data:`JUMP_CLEARANCE` (the wheel drops onto it), and re-seeds the
   constraint's surface parameters ``u_w, u_r`` with its coordinates (``phi`` and ``x``
   start from their old values);
2. keeps the new point's overlap as the constraint's fixed **normal offset**
   ``delta0 >= 0`` (``WheelRailConstraint.normal_offset``,
   the same-point equations become ``gap + delta0 = 0``): with the positions ``q`` held,
   Newton's method solves the five equations for the four surface parameters and
   ``delta0`` (:func:`seat`). The positions do not move, so the potential energy does
   not change; the Hertz energy ``(2/5) N delta`` of the elastic point the constraint
   takes over is dissipated (the constraint holds it as an approach it does not
   store). ``delta0`` is the elastic approach the rigid constraint leaves out anyway
   (about 70 um on a tread at 55 kN), and stays until that contact's next jump. A point
   clear of the rail (``delta0 < 0``: the wheel drops onto it) gets no offset; the
   positions are projected onto ``C = 0`` in the metric of the mass matrix
   (:func:`~raildyn.integrate.projection.project_positions_mass_weighted`);
3. projects the velocities onto ``C_dot = 0`` in that metric
   (:func:`~raildyn.integrate.projection.project_velocities_mass_weighted`): the
   impulse of a perfectly plastic impact at the new point, which cannot add kinetic
   energy (scleronomic constraints). The total mechanical energy (kinetic, potential,
   Hertz) after a jump with an offset is thus at most the one before;
4. the old point is from then on an ordinary candidate of the elastic search (its
   basin, if it survives, is no longer set aside).

A fold with no elastic point to jump to (the wheel's only support vanishing) is a
derailment: :class:`ContactJumpError`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from raildyn.contact.geometry import (
    _GAP,
    _NFIELD,
    _U_R,
    _U_W,
    _fill_point,
    _refine,
    sampled_gaps,
)
from raildyn.errors import ContactError, ParameterError
from raildyn.integrate.events import Event
from raildyn.integrate.projection import (
    project_positions_mass_weighted,
    project_velocities_mass_weighted,
)
from raildyn.profiles.kernels import evaluate
from raildyn.railway.flange_contact import BASIN_CLEARANCE, CONFORMAL_RATIO, _basin
from raildyn.railway.wheel_pose import wheel_pose as _wheel_pose

FOLD_RATIO = CONFORMAL_RATIO
"""``B / A`` (-) of a constrained point at which it jumps (module docstring)."""

MERGE_DEPTH = 1.0e-6
"""Depth (m) below the constrained point of the lowest sample of its basin at which the
basin counts as merged with a neighbour (the barrier between them no longer resolved by
the search's samples): 1 um, well above the samples' error at a proper basin (the
linear interpolation of the rail table, 1e-8 to 6e-8 m: 59 nm on the S1002 / UIC60 1:40
tread), both read in the search's geometry (``_merged_depths``)."""

JUMP_CLEARANCE = 1.0e-4
"""Largest normal gap (m) of the point a folding contact jumps to: 0.1 mm, the order of
the elastic approach of a loaded wheel (as
:data:`raildyn.railway.penetration.PENETRATION_TOLERANCE`). A fold whose wheel has no
point within it is the wheel leaving its rail."""

JUMP_EVENT = "contact jump"
"""Name of the jump event in a run's events."""

LOOK_AHEAD = 1.0e-9
"""Time (s) after an event's state at which :meth:`ContactJumpCheck.jump` reads which
contacts are past their limit when none is at the state itself: the merged-depth margin
is discontinuous (it rises at once when a sampled barrier vanishes), and the event's root
is then the state just before the step. A thousand times the root's tolerance (1e-12 s),
far below any time of the motion."""

SEAT_TOLERANCE = 1.0e-12
"""``max|C|`` (m) at which :func:`seat` stops (that of the position projections)."""


class ContactJumpError(ContactError):
    """A constrained point's basin vanishes and its wheel has no other point on the rail."""


@dataclass(frozen=True)
class ContactJump:
    """One jump of a constrained contact point (SI units).

    Attributes
    ----------
    contact, side
        The constraint's name and ``"left"`` / ``"right"``.
    time
        When (s).
    from_u, to_u
        Wheel profile coordinate ``u_w`` (m) before and after.
    from_rail_u, to_rail_u
        Rail profile coordinate ``u_r`` (m) before and after.
    overlap
        Penetration (m) of the new point before the jump, as the elastic search measured
        it (negative: its clearance, closed by the position projection).
    offset
        The contact's normal offset ``delta0`` (m) from the jump on: the new point's
        overlap solved at the held positions (:func:`seat`); 0 for a point that was
        clear of the rail.
    """

    contact: str
    side: str
    time: float
    from_u: float
    to_u: float
    from_rail_u: float
    to_rail_u: float
    overlap: float
    offset: float

    def describe(self) -> str:
        return (
            f"{self.side}@{self.time:.12g}: u_w {self.from_u * 1e3:.4g} -> {self.to_u * 1e3:.4g} mm"
            f", offset {self.offset * 1e6:.4g} um"
        )


@numba.njit(cache=True)
def _curvature_ratio(u_w, u_r, wb, wc, r0, rb, rc):
    """``B / A`` (-) of a contact at wheel and rail profile coordinates ``u_w, u_r`` (m)."""
    f, f1, f2, _ = evaluate(wb, wc, u_w)
    _, g1, g2, _ = evaluate(rb, rc, u_r)
    slope = 1.0 + f1 * f1
    rolling = 1.0 / (math.sqrt(slope) * (r0 + f))
    lateral = -f2 / slope**1.5 - g2 / (1.0 + g1 * g1) ** 1.5
    return lateral / rolling


@numba.njit(cache=True)
def _merged_depths(ys, pose, side, column_u, splines):
    """Depth (m) of the lowest sample of a constrained point's gap basin below that
    point, at each state of ``ys`` (m, n) (the search's basin,
    :func:`raildyn.railway.flange_contact._basin`); ``pose`` and ``side`` as in
    :func:`raildyn.railway.penetration._depths`, ``column_u`` the index of ``u_w`` (``u_r``
    two further), ``splines = (wb, wc, rb, rc, lateral_offset, vertical_offset, cos(cant),
    sin(cant))`` the wheel and rail profiles and the rail's placement
    (:func:`raildyn.contact.geometry.side_arrays`).

    Both depths are read in the search's geometry (the rail straight and level in the
    track's cross-section at the wheelset's centre) and on the true surfaces: the
    point's own depth is the minimum of the vertical gap refined with the exact splines
    from the sample nearest its ``u_w`` (:func:`raildyn.contact.geometry._refine`; the
    point itself if there is none), not the gap the constraint holds (zero, or
    ``-delta0`` along the normal with a normal offset). Two approximations separate them:

    * the search's section: in a cant ramp the rail under a yawed wheel's centre,
      ``l0 sin(psi)`` off the section, is higher or lower by ``l0 psi h dphi/ds`` (``h``
      the rail's distance from the centre line, ``dphi/ds`` the cant gradient), 1.0 um
      for the coach's leading wheelset 9 m into a 40 m ramp of 50 mm;
    * the offset: the constraint holds the wheel's parallel surface at depth ``delta0``
      on the rail, whose equal-slope point lies off the vertical gap's minimum of the
      true surfaces where the lateral curvatures differ (0.5 mm along the profile and
      1.1 um higher at the coach's flange root, ``delta0`` = 97 um, contact angle 29 deg).

    Read from the constraint's gap, either was taken for a merged basin
    (``docs/flange_contact.md``)."""
    wheelset_start, rail_start, rail_reference, irregularity, along = pose
    gaps, guesses, sigma = side[0], side[1], side[2]
    tape, r0, ug, fg, f1g, eta_t, z_t, u_t = side[3:]
    wb, wc, rb, rc, lat_off, vert_off, cc, sc = splines
    row = np.empty(_NFIELD)
    out = np.empty(ys.shape[0])
    for i in range(ys.shape[0]):
        lateral, height, roll, yaw = _wheel_pose(ys[i], wheelset_start, rail_start,
                                                 rail_reference, irregularity, along)  # fmt: skip
        cr, sr, cy, sy = math.cos(roll), math.sin(roll), math.cos(yaw), math.sin(yaw)
        sampled_gaps(gaps, guesses, sigma, lateral, height, cr, sr, cy, sy, tape, r0, ug, fg,
                     f1g, eta_t, z_t, u_t)  # fmt: skip
        u_c, u_r = ys[i, column_u], ys[i, column_u + 2]
        lo, hi = _basin(gaps, ug, u_c)
        # the point's own minimum of the vertical gap, refined from the sample nearest it
        j = min(max(np.searchsorted(ug, u_c), 1), ug.size - 2)
        u_own, u_r_own, ok = _refine(j, ug, sigma, lateral, height, cr, sr, cy, sy, tape, r0,
                                     wb, wc, rb, rc, lat_off, vert_off, cc, sc, u_r)  # fmt: skip
        if not ok:  # no equal-slope point near it: the point itself
            u_own, u_r_own = u_c, u_r
        _fill_point(row, u_own, sigma, lateral, height, cr, sr, cy, sy, tape, r0, wb, wc, rb,
                    rc, lat_off, vert_off, cc, sc, u_r_own)  # fmt: skip
        out[i] = row[_GAP] - np.min(gaps[lo : hi + 1])
    return out


@numba.njit(cache=True)
def _ratios(ys, column_w, column_r, wb, wc, r0, rb, rc):
    """``B / A`` (-) of one contact at each state of ``ys`` (m, n); ``column_w, column_r``
    the state indices of its ``u_w, u_r``."""
    out = np.empty(ys.shape[0])
    for i in range(ys.shape[0]):
        out[i] = _curvature_ratio(ys[i, column_w], ys[i, column_r], wb, wc, r0, rb, rc)
    return out


class ContactJumpCheck:
    """The jump event of a system's constrained points and the jump itself (module doc).

    Parameters
    ----------
    system
        The :class:`~raildyn.multibody.system.MultibodySystem`.
    elastic
        Its :class:`~raildyn.railway.flange_contact.ElasticWheelRailContact`: the
        constrained wheels it covers are watched, and their elastic points are the
        targets of a jump.

    Building the check sets the watched contacts' normal offsets to zero: a run starts
    from a state of the rigid contacts (the static state).
    """

    def __init__(self, system, elastic):
        from raildyn.railway.flange_contact import ElasticWheel

        system._ready()
        self.system = system
        self.elastic = elastic
        self.contacts = [c for c in elastic.constraints if not isinstance(c, ElasticWheel)]
        self.jumps: list[ContactJump] = []
        self._data = []
        for c in self.contacts:
            start = system.n_q + system.surface_slice(c).start
            contact = c.contact
            self._data.append((
                start + 1, start + 3, contact._wheel_breaks, contact._wheel_coefficients,
                float(contact.wheel.nominal_radius), contact._rail_breaks,
                contact._rail_coefficients,
            ))  # fmt: skip
        self._basins = [self._basin_data(c) for c in self.contacts]
        self.event = Event(self._g, terminal=True, direction=1.0, name=JUMP_EVENT,
                           batch=self._g_batch)  # fmt: skip
        for c in self.contacts:  # a run starts from the rigid contacts' static state
            self.set_offset(c, 0.0)

    def _basin_data(self, constraint):
        system = self.system
        side = self.elastic.sides[self.elastic.constraints.index(constraint)]
        sigma, tape, r0 = side[0:3]
        ug, fg, f1g = side[5:8]
        eta_t, z_t, u_t = side[14:17]
        rail = constraint.contact.rail
        rail_start = -1
        if len(constraint.bodies) > 1:
            rail_start = system.coordinate_slice(constraint.bodies[1]).start
        start = system.n_q + system.surface_slice(constraint).start
        pose = (system.coordinate_slice(constraint.bodies[0]).start, rail_start,
                rail.body_coordinates(), rail.table(), start + 2)  # fmt: skip
        work = np.empty((2, ug.size))
        splines = tuple(side[3:5]) + tuple(side[8:14])  # wb, wc; rb, rc and the placement
        return (pose, (work[0], work[1], sigma, tape, r0, ug, fg, f1g, eta_t, z_t, u_t),
                start + 1, splines)  # fmt: skip

    def margins(self, ys: np.ndarray) -> np.ndarray:
        """Per watched contact (columns), at each state of ``ys`` (m, n): ``g_k``, positive
        where contact ``k`` must jump: ``max(FOLD_RATIO - B/A, depth / MERGE_DEPTH - 1)``."""
        ys = np.ascontiguousarray(np.atleast_2d(ys), dtype=float)
        out = np.empty((ys.shape[0], len(self.contacts)))
        for k, (data, basin) in enumerate(zip(self._data, self._basins, strict=True)):
            fold = FOLD_RATIO - _ratios(ys, *data)
            merged = _merged_depths(ys, *basin) / MERGE_DEPTH - 1.0
            out[:, k] = np.maximum(fold, merged)
        return out

    def ratios(self, y: np.ndarray) -> np.ndarray:
        """``B / A`` (-) of each watched constrained point at the state ``y``."""
        ys = np.ascontiguousarray(y, dtype=float)[None, :]
        return np.array([_ratios(ys, *data)[0] for data in self._data])

    def _g(self, t: float, y: np.ndarray) -> float:
        return float(self._g_batch(np.array([t]), np.asarray(y, dtype=float)[None, :])[0])

    def _g_batch(self, t: np.ndarray, ys: np.ndarray) -> np.ndarray:
        if not self.contacts:
            return np.full(np.shape(ys)[0], -1.0)
        return np.max(self.margins(ys), axis=1)

    def jump(self, t: float, y: np.ndarray) -> np.ndarray:
        """The state after the jump of every point that must jump at ``(t, y)`` (module
        docstring), the one furthest past its limit first.

        Appends a :class:`ContactJump` to ``jumps`` for each. Raises
        :class:`ContactJumpError` naming the wheel and the time when a folding point's
        wheel has nothing to jump to.
        """
        y = np.array(y, dtype=float)
        for attempt in range(2 * len(self.contacts)):
            margins = self.margins(y)[0] if attempt > 0 else self._due(t, y)
            k = int(np.argmax(margins))
            if attempt > 0 and margins[k] < 0.0:  # the event's own root may be just below 0
                break
            y = self._jump_one(t, y, k)
        return y

    def _due(self, t, y):
        """The margins at the event's state, or, when none is past its limit there (the
        root at a step of the merged-depth margin), :data:`LOOK_AHEAD` later along the
        state's rate: a contact jumps only when its own limit is reached."""
        margins = self.margins(y)[0]
        if np.max(margins) >= 0.0:
            return margins
        ahead = self.margins(y + LOOK_AHEAD * self.system.rhs(t, y))[0]
        return ahead if np.max(ahead) >= 0.0 else margins

    def _jump_one(self, t, y, k):
        system = self.system
        q, s, qd, sd = (part.copy() for part in system.unpack(y))
        constraint = self.contacts[k]
        side = constraint.contact.side.label
        surface = system.surface_slice(constraint)
        old = s[surface].copy()
        rows = self.targets(q, s, constraint)
        if rows.shape[0] == 0:
            raise ContactJumpError(
                f"derailment: the {side} wheel's contact point ({constraint.name}) at u_w = "
                f"{old[1] * 1e3:.4g} mm loses its gap basin at t = {t:.6g} s (B/A = "
                f"{self.ratios(y)[k]:.3g}) and the wheel has no other point within "
                f"{JUMP_CLEARANCE * 1e3:g} mm of the rail"
            )
        target = rows[0]
        overlap = float(self._overlap(target))
        s[surface.start + 1] = target[_U_W]
        s[surface.start + 3] = target[_U_R]
        seated, offset = seat(system, constraint, q, s[surface], overlap)
        if offset >= 0.0:  # held positions, the overlap kept as the constraint's offset
            s[surface] = seated
        else:  # clear of the rail: the wheel drops onto the point
            offset = 0.0
        if abs(seated[1] - old[1]) < BASIN_CLEARANCE and offset >= 0.0:
            # the target is the constrained point itself seen in the search's geometry:
            # re-seeding would leave the state as it is, and the event would recur at once
            raise ContactJumpError(
                f"the jump of {constraint.name} at t = {t:.6g} s seats back on its own point "
                f"(u_w = {old[1] * 1e3:.4g} mm, target {target[_U_W] * 1e3:.4g} mm): the jump "
                f"check's margin and the search disagree on that point's basin"
            )
        self.set_offset(constraint, offset)
        if offset == 0.0:
            q, s = project_positions_mass_weighted(system, q, s, t)
        qd, sd = project_velocities_mass_weighted(system, q, s, qd, sd, t)
        new = s[surface]
        jump = ContactJump(constraint.name, side, float(t), float(old[1]), float(new[1]),
                           float(old[3]), float(new[3]), overlap, offset)  # fmt: skip
        self.jumps.append(jump)
        internal = system.internal_state(y).copy() if system.n_w else None  # kept through a jump
        return system.pack(q, s, qd, sd, internal)

    def transfer(self, t: float, y: np.ndarray, constraint) -> np.ndarray:
        """The state after ``constraint``'s point jumps to its wheel's loaded elastic point
        (a load transfer on the tread,
        :meth:`raildyn.railway.derailment.WheelLiftCheck.transfer_contact`): the jump of
        :meth:`jump`, re-seeded, offset and projected the same way."""
        return self._jump_one(t, np.array(y, dtype=float), self.contacts.index(constraint))

    def set_offset(self, constraint, offset: float) -> None:
        """Set ``constraint``'s normal offset (m) in the constraint and in the system's
        compiled engine (a check sets every watched contact's to 0 when it is built)."""
        from raildyn.railway.engine import CompiledSystem

        constraint.set_normal_offset(offset)
        evaluator = self.system.evaluator
        if isinstance(evaluator, CompiledSystem):
            evaluator.update_offsets()

    def targets(self, q, s, constraint) -> np.ndarray:
        """Geometry rows of the minima of the gap of ``constraint``'s wheel a jump can go
        to, deepest first: the whole profile is searched (after a fold the constrained
        basin has merged with its neighbour, whose minimum is the target), the
        constrained point itself left out, clear of the rail by at most
        :data:`JUMP_CLEARANCE`."""
        k = self.elastic.constraints.index(constraint)
        u_c = float(s[self.system.surface_slice(constraint)][1])
        rows, _ = self.elastic.points(q, s, k, clearance=JUMP_CLEARANCE, whole=True)
        return rows[np.abs(rows[:, _U_W] - u_c) > BASIN_CLEARANCE]

    @staticmethod
    def _overlap(row) -> float:
        from raildyn.contact.geometry import _ANGLE, _GAP

        return -row[_GAP] * math.cos(row[_ANGLE])

    def describe(self) -> str:
        """The jumps so far, ``"side@time: u_w from -> to mm, offset delta0 um; ..."``."""
        return "; ".join(j.describe() for j in self.jumps)


def seat(system, constraint, q, surface, offset, max_iterations=20):
    """The surface parameters (4,) and normal offset ``delta0`` (m) at which
    ``constraint`` holds at the system's positions ``q``, held fixed.

    Newton's method on the five equations of
    :func:`~raildyn.railway.wheel_rail.contact_constraint_kernel` in the five unknowns
    ``[phi, u_w, x, u_r, delta0]``, from ``surface`` and ``offset`` (the search's
    overlap); ``C`` is affine in ``delta0``, so its column is the difference of ``C`` at
    ``delta0 + 1`` and ``delta0``. Regular where the point is a proper basin (``B > 0``).
    Stops at ``max|C| <=`` :data:`SEAT_TOLERANCE`; raises :class:`ContactJumpError`
    otherwise. ``delta0 < 0`` is a clearance (the caller's case, not an offset).
    """
    starts = [system.coordinate_slice(b).start for b in constraint.bodies]
    local = np.concatenate([np.asarray(q)[a : a + 7] for a in starts])
    wheel, rail, _, _ = constraint._split(local, np.zeros(local.size))
    z = np.append(np.asarray(surface, dtype=float), float(offset))
    norm = np.inf
    for _ in range(max_iterations + 1):
        blocks = constraint.contact.evaluate(wheel, rail, z[:4], normal_offset=z[4])
        norm = float(np.max(np.abs(blocks.residual)))
        if norm <= SEAT_TOLERANCE:
            return z[:4], float(z[4])
        shifted = constraint.contact.evaluate(wheel, rail, z[:4], normal_offset=z[4] + 1.0)
        jac = np.column_stack((blocks.jacobian_surface, shifted.residual - blocks.residual))
        z -= np.linalg.solve(jac, blocks.residual)
    raise ContactJumpError(
        f"the jump of {constraint.name} found no seat at the held positions: max|C| = "
        f"{norm:.3g} m after {max_iterations} Newton iterations"
    )


def contact_jump_check(system) -> ContactJumpCheck | None:
    """The :class:`ContactJumpCheck` of a system with one elastic flange element, else ``None``."""
    from raildyn.railway.flange_contact import ElasticWheelRailContact

    elastic = [f for f, _ in system.state_forces if isinstance(f, ElasticWheelRailContact)]
    if len(elastic) != 1:
        return None
    check = ContactJumpCheck(system, elastic[0])
    return check if check.contacts else None


class OffsetHistory:
    """The contacts' normal offsets in force at each time of a run, from its jumps.

    A run's output variables are computed after it (:func:`raildyn.simulate`), when every
    contact holds the offset ``delta0`` of its last jump. Before that jump the constraint
    held the offset of the jump before (zero before the first: a
    :class:`ContactJumpCheck` starts every watched contact at zero), so residuals such as
    ``constraint_violation`` must be evaluated with the offset in force at each output
    time, or a sample before a jump shows the later offset as a violation. A jump at
    ``t_j`` replaces the run's state at ``t_j`` by the state after it, so the new offset
    holds from ``t_j`` on (inclusive).

    Use as a context manager: ``apply(t)`` sets every jumped contact's offset (in the
    constraint and in a compiled engine) to its value at ``t``; leaving restores the
    final offsets.

    Parameters
    ----------
    system
        The :class:`~raildyn.multibody.system.MultibodySystem` of the run.
    jumps
        The run's :class:`ContactJump` records, in time order (:attr:`ContactJumpCheck.jumps`).
    """

    #: A sample within this time (s) after a jump's is the state after the jump.
    TIME_TOLERANCE = 1e-12

    def __init__(self, system, jumps):
        by_name = {c.name: c for c in system.constraints}
        self.system = system
        self._schedule = {}
        for jump in jumps:
            if jump.contact not in by_name:
                raise ParameterError("jumps", jump.contact, "names no constraint of the system")
            times, offsets = self._schedule.setdefault(by_name[jump.contact], ([], []))
            times.append(jump.time)
            offsets.append(jump.offset)
        self._final = {c: c.normal_offset for c in self._schedule}

    def offset(self, constraint, t: float) -> float:
        """The normal offset (m) of a jumped ``constraint`` in force at time ``t`` (s)."""
        times, offsets = self._schedule[constraint]
        i = int(np.searchsorted(np.asarray(times), t + self.TIME_TOLERANCE, side="right")) - 1
        return 0.0 if i < 0 else float(offsets[i])

    def apply(self, t: float) -> None:
        """Set the offsets in force at ``t`` (s)."""
        changed = False
        for constraint in self._schedule:
            value = self.offset(constraint, t)
            if constraint.normal_offset != value:
                constraint.set_normal_offset(value)
                changed = True
        if changed:
            self._update_engine()

    def restore(self) -> None:
        """Put back the offsets the constraints had when the history was made."""
        for constraint, value in self._final.items():
            constraint.set_normal_offset(value)
        if self._final:
            self._update_engine()

    def _update_engine(self) -> None:
        from raildyn.railway.engine import CompiledSystem

        if isinstance(self.system.evaluator, CompiledSystem):
            self.system.evaluator.update_offsets()

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.restore()
