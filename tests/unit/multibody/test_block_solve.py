"""The block elimination of the augmented system against a dense solve.

:func:`raildyn.multibody.linear_solve.block_solve` eliminates each body's block (its
coordinates and the constraints on it alone) before the interface; a body held by seven
rows of its own (the reference case's rails, fixed to ground) adds nothing to the Schur
complement and gets its multipliers after the interface solve. Any right side, also one
with nonzero entries on those rows, must give the dense solution. The interface falls
apart into one group per wheelset when the wheelsets are tied to each other by forces
only (suspension, not constraints) and the rails are fixed: each group is solved alone.
"""

import numpy as np

from raildyn.multibody.linear_solve import block_solve
from raildyn.railway.engine import interface_groups
from raildyn.railway.vehicles import wheelset_in_bogie
from raildyn.railway.vehicles.two_wheelsets import two_wheelsets_in_bogie


def _augmented(model, speed):
    system = model.system
    y = model.initial_state(speed)
    n_q, n_qs = system.n_q, system.n_qs
    evaluator = system.evaluator
    aug, _ = evaluator.assemble(0.0, y[:n_q], y[n_q:n_qs], y[n_qs : n_qs + n_q], y[n_qs + n_q :])
    return aug.copy(), evaluator.structure


def test_interface_groups_join_linked_unknowns_only():
    assert interface_groups(6, [[0, 3], [3, 5], [1]]) == [[0, 3, 5], [1], [2], [4]]
    assert interface_groups(3, []) == [[0], [1], [2]]


def test_block_solve_equals_the_dense_solve():
    from raildyn.vehicle import build_vehicle, manchester_coach

    rng = np.random.default_rng(7)
    # (model, interface groups): one wheelset's 2 contacts (4 surface parameters and 5
    # rows each) form one group of 18; wheelsets joined by springs only are apart
    for model, groups in (
        (wheelset_in_bogie(constant_speed=20.0), 1),
        (two_wheelsets_in_bogie(constant_speed=20.0), 2),
        (build_vehicle(manchester_coach(), constant_speed=20.0), 4),
    ):
        aug, structure = _augmented(model, 20.0)
        block_ptr, block_idx = structure[0], structure[1]
        group_ptr = structure[5]
        assert group_ptr.size - 1 == groups
        assert np.all(np.diff(group_ptr) == 18)
        # the groups are the diagonal blocks of the interface's coupling
        interface, group_idx = structure[4], structure[6]
        label = np.empty(interface.size, dtype=int)
        for g in range(groups):
            label[group_idx[group_ptr[g] : group_ptr[g + 1]]] = g
        schur_pattern = np.abs(aug[np.ix_(interface, interface)]) > 0
        assert np.all(label[:, None] == label[None, :], where=schur_pattern)
        sizes = np.diff(block_ptr)
        assert np.any(sizes == 14)  # the rails: 7 coordinates, 7 rows of their own
        right_sides = rng.standard_normal((aug.shape[0], 5))
        # a column loading one wheelset only (as the creep loop's unit forces do) is zero
        # on the other groups, which then skip it
        one_body = block_idx[block_ptr[0] : block_ptr[1]]
        right_sides[:, 4] = 0.0
        right_sides[one_body, 4] = rng.standard_normal(one_body.size)
        solution = block_solve(aug, right_sides, *structure)
        dense = np.linalg.solve(aug, right_sides)
        np.testing.assert_allclose(solution, dense, rtol=0.0, atol=1e-10 * np.max(np.abs(dense)))
        # the held bodies' rows: accelerations and fixing multipliers alike
        held = np.concatenate([block_idx[block_ptr[b] : block_ptr[b + 1]]
                               for b in np.flatnonzero(sizes == 14)])  # fmt: skip
        np.testing.assert_allclose(solution[held], dense[held], rtol=1e-9,
                                   atol=1e-12 * np.max(np.abs(dense)))  # fmt: skip


def test_min_norm_step_of_the_projection_equals_the_dense_one():
    """The projection's step ``J^T (J J^T)^-1 r`` through the block structure
    (``engine._min_norm_step``) against ``J J^T`` formed and solved densely
    (:func:`raildyn.multibody.linear_solve.min_norm_correction`); ``aug`` is restored."""
    from raildyn.multibody.linear_solve import min_norm_correction
    from raildyn.railway.engine import _min_norm_step
    from raildyn.vehicle import build_vehicle, manchester_coach

    rng = np.random.default_rng(11)
    for model in (
        wheelset_in_bogie(constant_speed=20.0),
        build_vehicle(manchester_coach(), constant_speed=20.0),
    ):
        aug, structure = _augmented(model, 20.0)
        n_qs, n_c = model.system.n_qs, model.system.n_c
        residual = rng.standard_normal(n_c) * 1e-6
        dense, blocks = np.empty(n_qs), np.empty(n_qs)
        assert min_norm_correction(aug, n_qs, n_c, residual, dense)
        before = aug.copy()
        assert _min_norm_step(aug, n_qs, n_c, residual, structure, blocks)
        np.testing.assert_array_equal(aug, before)
        np.testing.assert_allclose(blocks, dense, rtol=0.0, atol=1e-10 * np.max(np.abs(dense)))
        # it is the minimum-norm solution of J dz = r
        jac = aug[n_qs:, :n_qs]
        np.testing.assert_allclose(jac @ blocks, residual, rtol=0.0, atol=1e-12)
