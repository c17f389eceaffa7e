"""training.evaluate.gymnasium_episodes: Reacher-v5 episodes recorded through Gymnasium reach their targets,
and replay identically in nudge's own MuJoCo model."""

from __future__ import annotations

import numpy as np
import pytest

from nudge.domains import REACHER
from nudge.domains.reacher.sim import ReacherSim
from nudge.domains.reacher.spec import STEP, direction_vector, fingertip
from training.evaluate.gymnasium_episodes import REACH_TOLERANCE, record

L = REACHER.layout
Q = [L.column("theta1"), L.column("theta2")]
V = [L.column("theta1_dot"), L.column("theta2_dot")]


@pytest.fixture(scope="module")
def pairs():
    return record(10)


def test_shapes(pairs):
    n = len(pairs.first)
    assert pairs.attempted == 10 and 5 <= n <= 10  # most of them reach
    assert pairs.first.shape == pairs.second.shape == (n, 51, 4)
    assert pairs.first.dtype == pairs.second.dtype == np.float32
    assert pairs.first_actions.shape == (n, 50, 2) and np.abs(pairs.first_actions).max() <= 1.0
    assert pairs.direction.shape == (n,) and ((0 <= pairs.direction) & (pairs.direction < 8)).all()
    L.validate(pairs.first, batched=True)
    L.validate(pairs.second, batched=True)
    np.testing.assert_array_equal(pairs.first[:, 0], pairs.second[:, 0])  # a pair shares its reset


def test_episodes_end_within_tolerance_of_their_targets(pairs):
    import gymnasium as gym

    env = gym.make("Reacher-v5")
    # the kept pairs' seeds are unknown after filtering: match each kept pair's s_0 to a seed's reset
    resets = {}
    for seed in range(pairs.attempted):
        env.reset(seed=seed)
        d = env.unwrapped.data
        resets[seed] = (d.qpos[:2].copy(), d.qpos[2:4].copy())
    env.close()
    for k in range(len(pairs.first)):
        s0 = pairs.first[k, 0, Q].astype(np.float64)
        seed = min(resets, key=lambda s: np.abs(resets[s][0] - s0).max())
        assert np.abs(resets[seed][0] - s0).max() < 1e-6
        centre = resets[seed][1]
        moved = centre + STEP * direction_vector(int(pairs.direction[k]))
        tip1 = fingertip(*pairs.first[k, -1, Q])
        tip2 = fingertip(*pairs.second[k, -1, Q])
        assert np.linalg.norm(tip1 - centre) <= REACH_TOLERANCE + 1e-5
        assert np.linalg.norm(tip2 - moved) <= REACH_TOLERANCE + 1e-5
        assert np.linalg.norm(tip2 - tip1) > STEP - 2 * REACH_TOLERANCE - 1e-5


def test_actions_replay_in_nudge_reacher_sim(pairs):
    sim = ReacherSim()
    for states, actions in zip(pairs.first, pairs.first_actions):
        sim.reset(states[0, Q].astype(np.float64), states[0, V].astype(np.float64))
        replay = [sim.state()]
        for a in actions:
            sim.step(a)
            replay.append(sim.state())
        np.testing.assert_allclose(np.asarray(replay), states, atol=1e-5)
