"""The facts a service reads from a Domain instead of its name: units, workspace, links, execution."""

import numpy as np
import pytest

from nudge.domains import DOMAINS, NAV2D, REACHER
from nudge.domains.base import Execution
from nudge.domains.nav2d.grid import walk
from nudge.domains.nav2d.spec import CELL
from nudge.domains.reacher import spec as R


def test_display_units():
    assert REACHER.display(0.048) == "4.8 cm"
    assert NAV2D.display(3 * CELL) == "3.0 cells"
    assert (REACHER.tracking_rmse_max, NAV2D.tracking_rmse_max) == (0.05, None)


def test_workspaces_outline_where_the_plane_point_can_be():
    disk = REACHER.workspace()
    np.testing.assert_allclose(np.hypot(disk[:, 0], disk[:, 1]), R.LINK0 + R.LINK1)
    np.testing.assert_allclose(disk[0], disk[-1], atol=1e-12)  # closed
    box = NAV2D.workspace()
    assert box.min() == 0.0 and box.max() == 1.0 and (box[0] == box[-1]).all()


def test_links_are_the_reacher_arm_and_nothing_for_nav2d():
    tau = np.zeros(REACHER.layout.shape, np.float32)  # arm stretched along +x
    links = REACHER.links(tau)
    assert links.shape == (REACHER.layout.length, 3, 2)
    np.testing.assert_allclose(links[0], [[0, 0], [R.LINK0, 0], [R.LINK0 + R.LINK1, 0]], atol=1e-12)
    assert NAV2D.links(np.zeros(NAV2D.layout.shape)) is None


def test_reacher_execution_tracks_the_expert_closely():
    from nudge.domains.reacher import sim as rs

    sim = rs.thread_sim()
    episode = rs.expert(sim, np.array([0.02, -0.03]), np.zeros(2), np.array([0.10, 0.05]))
    ex = REACHER.execute(episode.states.astype(np.float32))
    assert isinstance(ex, Execution) and ex.states.shape == REACHER.layout.shape
    assert ex.actions.shape == (REACHER.layout.length - 1, 2) and ex.moves == ""
    assert ex.rmse < 1e-3
    np.testing.assert_allclose(ex.final, REACHER.final_position(episode.states), atol=2e-3)


def test_nav2d_execution_walks_the_path_with_legal_moves():
    legal = NAV2D.execute(walk((3, 4), (10, 2), np.random.default_rng(0)))
    assert legal.moves == "followed in 9 legal moves" and legal.actions is None and legal.rmse < 1e-6
    np.testing.assert_allclose(legal.final, (10 * CELL, 2 * CELL), atol=1e-6)
    jump = walk((3, 4), (3, 4), np.random.default_rng(0))
    jump[30:] = (20 * CELL, 4 * CELL)  # 17 cells in one step: followed one cell per step
    ex = NAV2D.execute(jump)
    np.testing.assert_allclose(ex.states[29], (3 * CELL, 4 * CELL), atol=1e-6)
    np.testing.assert_allclose(ex.states[30], (4 * CELL, 4 * CELL), atol=1e-6)
    np.testing.assert_allclose(ex.states[29 + 17], (20 * CELL, 4 * CELL), atol=1e-6)
    assert ex.moves == "followed in 17 legal moves"


@pytest.mark.parametrize("name", sorted(DOMAINS))
def test_every_domain_states_its_facts(name):
    d = DOMAINS[name]
    for attr in ("plane_point", "plane_unit", "display_unit", "executed_as", "rmse_unit"):
        assert isinstance(getattr(d, attr), str) and getattr(d, attr)
    assert d.display_scale > 0 and d.rmse_scale > 0


def test_reacher_final_position_of_one_trajectory_is_the_array_paths():
    """The plain-float path for one trajectory gives numpy's values bit for bit (numpy's float64 cos and
    sin agree with libm's on this platform; if they ever do not, this fails)."""
    from nudge.domains import get_domain

    reacher = get_domain("reacher")
    rng = np.random.default_rng(5)
    batch = rng.uniform(-3.2, 3.2, size=(500, *reacher.layout.shape)).astype(np.float32)
    together = reacher.final_position(batch)
    alone = np.stack([reacher.final_position(t) for t in batch])
    assert alone.dtype == together.dtype == np.float64
    np.testing.assert_array_equal(alone, together)


def test_executions_name_what_ran_them():
    """Most reacher trajectories run over MuJoCo's identified dynamics, with no MuJoCo step; MuJoCo steps
    where the elbow nears its joint limit (desired, or on the arm's path); nav2d walks its grid."""
    from nudge.domains.base import EXECUTORS, GRID_WALK, IDENTIFIED_DYNAMICS, MUJOCO
    from nudge.domains.reacher import sim as rs
    from nudge.domains.reacher.spec import JOINT1_RANGE
    from tools.reacher_trajectories import PAST_THE_LIMIT, desired_set, overshooting

    clear = rs.expert(rs.thread_sim(), np.array([0.02, -0.03]), np.zeros(2), np.array([0.10, 0.05])).states
    assert np.abs(clear[:, REACHER.layout.column("theta2")]).max() < JOINT1_RANGE - 0.5  # far from the limit
    assert REACHER.execute(clear).executed_by == IDENTIFIED_DYNAMICS
    for into_the_limit in (desired_set(4)[PAST_THE_LIMIT], overshooting()):
        assert REACHER.execute(into_the_limit).executed_by == MUJOCO
    many = REACHER.execute_many(desired_set(8, seed=3))
    assert [e.executed_by for e in many] == [MUJOCO if i == PAST_THE_LIMIT else IDENTIFIED_DYNAMICS for i in range(8)]
    assert NAV2D.execute(walk((3, 4), (10, 2), np.random.default_rng(0))).executed_by == GRID_WALK
    for d in DOMAINS.values():  # every executor a domain reports has words for people
        assert set(d.executors) <= set(EXECUTORS) and all(d.executors.values())
