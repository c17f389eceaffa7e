"""Gymnasium Reacher-v5 observations -> the state layout, checked against the episode's own MuJoCo state."""

from __future__ import annotations

import numpy as np
import pytest

from nudge.domains.reacher import from_gymnasium, from_qpos_qvel, state_of, target_of
from nudge.domains.reacher.gymnasium import OBSERVATION_FIELDS
from nudge.errors import InvalidInput

gym = pytest.importorskip("gymnasium")


def episode(actions, seed: int = 3):
    """One Reacher-v5 episode: its 51 observations and qpos/qvel read from env.unwrapped.data at each."""
    env = gym.make("Reacher-v5")
    obs, _ = env.reset(seed=seed)
    observations, qpos, qvel = [obs], [env.unwrapped.data.qpos.copy()], [env.unwrapped.data.qvel.copy()]
    for a in actions:
        obs, *_ = env.step(np.asarray(a, np.float32))
        observations.append(obs)
        qpos.append(env.unwrapped.data.qpos.copy())
        qvel.append(env.unwrapped.data.qvel.copy())
    env.close()
    return np.array(observations), np.array(qpos), np.array(qvel)


@pytest.fixture(scope="module")
def spinning():
    """Full shoulder torque for 50 steps: the shoulder turns many times, through ±π again and again."""
    return episode([[1.0, 0.3]] * 50)


def test_observations_become_the_states_mujoco_holds(spinning):
    obs, qpos, qvel = spinning
    states = from_gymnasium(obs)
    assert states.shape == (51, 4) and states.dtype == np.float32
    # the episode really crosses ±π (else unwrapping would be untested): atan2 alone would jump by 2π
    assert qpos[:, 0].max() > 4 * np.pi
    expected = np.column_stack([qpos[:, 0], qpos[:, 1], qvel[:, 0], qvel[:, 1]])
    np.testing.assert_allclose(states, expected, atol=1e-4)
    np.testing.assert_allclose(from_qpos_qvel(qpos, qvel), expected, atol=1e-6)


def test_state_of_mujoco_data():
    env = gym.make("Reacher-v5")
    env.reset(seed=1)
    env.step(np.array([0.5, -0.5], np.float32))
    d = env.unwrapped.data
    np.testing.assert_allclose(state_of(d), [d.qpos[0], d.qpos[1], d.qvel[0], d.qvel[1]], atol=1e-6)
    env.close()


def test_random_episode_and_target():
    rng = np.random.default_rng(0)
    obs, qpos, qvel = episode(rng.uniform(-1, 1, size=(50, 2)), seed=7)
    np.testing.assert_allclose(from_gymnasium(obs), np.column_stack([qpos[:, :2], qvel[:, :2]]), atol=1e-4)
    np.testing.assert_allclose(target_of(obs), qpos[0, 2:4], atol=1e-9)


def test_reacher_v4_observations_with_the_z_column(spinning):
    obs, qpos, qvel = spinning
    v4 = np.column_stack([obs, np.zeros(len(obs))])
    np.testing.assert_array_equal(from_gymnasium(v4), from_gymnasium(obs))


def test_other_layouts_are_refused_naming_the_fields(spinning):
    obs = spinning[0]
    swapped = obs[:, [0, 2, 1, 3, *range(4, 10)]]  # cos/sin of one joint where the other's belong
    with pytest.raises(InvalidInput, match="not Reacher-v5's observation layout|not a Reacher observation") as e:
        from_gymnasium(swapped)
    assert OBSERVATION_FIELDS[0] in str(e.value)
    with pytest.raises(InvalidInput, match=r"expected \[steps, 10\]"):
        from_gymnasium(obs[:, :8])
    bad = obs.copy()
    bad[4, 6] = np.nan
    with pytest.raises(InvalidInput, match="observation 4 holds a non-finite theta1_dot"):
        from_gymnasium(bad)
