"""Domain.consistency: 0 for behaviour the domain could have recorded, large for what it could not."""

import numpy as np

from nudge.domains import get_domain
from nudge.domains.nav2d.grid import walk
from nudge.domains.nav2d.spec import CELL

REACHER, NAV2D = get_domain("reacher"), get_domain("nav2d")


def test_a_mujoco_episode_is_consistent_and_its_columns_swapped_are_not():
    from nudge.domains.reacher.sim import ReacherSim, expert
    ep = expert(ReacherSim(), [0.05, -0.02], [0.0, 0.0], [0.12, 0.08]).states
    L = REACHER.layout
    swapped = ep[:, [L.column("theta1_dot"), L.column("theta2_dot"), L.column("theta1"), L.column("theta2")]]
    good, bad = REACHER.consistency(np.stack([ep, swapped]))
    assert good < 0.05 and bad > 10 * max(good, 0.01)


def test_a_walk_is_consistent_and_a_jump_or_an_off_cell_state_is_not():
    w = walk((2, 3), (20, 9), np.random.default_rng(0))
    jump = w.copy()
    jump[30:, 0] = np.minimum(jump[30:, 0] + 3 * CELL, 1.0)
    off = w.copy()
    off[10, 1] += 0.45 * CELL
    good, jumped, offset = NAV2D.consistency(np.stack([w, jump, off]))
    assert good == 0.0 and jumped > 0 and offset > 0
    # float noise of a caller's encoding is no inconsistency
    assert NAV2D.consistency((w + 1e-6)[None])[0] == 0.0
