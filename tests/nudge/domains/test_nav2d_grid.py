"""nav2d's grid executor: legal walks that end where the plan ends, whatever the plan looks like."""

import numpy as np

from nudge.domains.nav2d import spec as nav2d
from nudge.domains.nav2d.grid import cells_of, follow, walk


def _legal(path):
    cells = cells_of(path)
    return (np.abs(np.diff(cells, axis=0)).sum(axis=1) <= 1).all() and np.allclose(path / nav2d.CELL, cells)


def test_a_recorded_walk_is_followed_exactly():
    rng = np.random.default_rng(0)
    for _ in range(50):
        start, target = tuple(rng.integers(0, nav2d.GRID, 2)), tuple(rng.integers(0, nav2d.GRID, 2))
        w = walk(start, target, rng)
        np.testing.assert_allclose(follow(w), w, atol=1e-6)


def test_a_smooth_diagonal_plan_becomes_a_legal_walk_to_its_end():
    # the decoder's kind of output: the mean walk, fractions of a cell per axis per step
    start, end = np.array([3, 4]) * nav2d.CELL, np.array([20, 11]) * nav2d.CELL
    t = np.minimum(np.arange(nav2d.STEPS + 1) / 24, 1.0)[:, None]
    plan = (start + t * (end - start)).astype(np.float32)
    out = follow(plan)
    assert _legal(out)
    np.testing.assert_array_equal(cells_of(out)[0], [3, 4])
    np.testing.assert_array_equal(cells_of(out)[-1], [20, 11])


def test_a_plan_beyond_the_walls_stays_in_the_arena():
    plan = np.linspace([0.5, 0.5], [1.4, -0.3], nav2d.STEPS + 1).astype(np.float32)
    out = follow(plan)
    assert _legal(out) and out.min() >= 0 and out.max() <= 1
    np.testing.assert_array_equal(cells_of(out)[-1], [nav2d.GRID - 1, 0])


def test_a_plan_too_fast_to_follow_ends_where_one_move_per_step_gets():
    plan = np.zeros((nav2d.STEPS + 1, 2), np.float32)
    plan[1:] = [1.0, 0.0]  # 30 cells right at once
    cells = cells_of(follow(plan))
    np.testing.assert_array_equal(cells[10], [10, 0])
    np.testing.assert_array_equal(cells[-1], [30, 0])
