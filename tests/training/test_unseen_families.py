"""The evaluation-only reacher families (training.data.reacher_unseen): each does what its table says,
judged from the arm's geometry, and none can be trained on."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nudge.domains import REACHER
from nudge.domains.reacher.sim import ReacherSim, inverse_kinematics
from nudge.domains.reacher.spec import DIRECTIONS, LINK0, LINK1, fingertip
from training.config import TrainConfig
from training.data.reacher import KNOWN
from training.data.reacher_unseen import NEAR_BASE, NEAR_EXTENSION, UNSEEN, unseen_pairs

from tests.support.reacher_groups import Q, V, group, tip

L = REACHER.layout


@pytest.fixture(scope="module")
def sim():
    return ReacherSim()


def _group(name, seed, sim):
    return group(UNSEEN[name], seed, sim)


def test_there_are_at_least_ten_and_none_is_a_training_family():
    assert len(UNSEEN) >= 10
    assert not set(UNSEEN) & set(KNOWN)
    with pytest.raises(ValueError, match="behaviours"):
        TrainConfig(domain="reacher", behaviours=("waypoint",))


@pytest.mark.parametrize("name", list(UNSEEN))
def test_episodes_are_valid_share_their_start_and_follow_the_target(name, sim):
    start, _, episodes = _group(name, 3, sim)
    for s in episodes:
        assert s.shape == (51, 4) and s.dtype == np.float32
        L.validate(s)
    s0 = np.stack([e[0] for e in episodes])
    assert (s0 == s0[0]).all()
    np.testing.assert_allclose(s0[0, Q], start.theta, atol=1e-6)
    finals = np.stack([tip(e) for e in episodes])
    assert np.ptp(finals, axis=0).max() > 0.02, f"{name}: the targets did not change where the fingertip went"


@pytest.mark.parametrize("name", list(UNSEEN))
def test_pairs_are_deterministic_and_labelled(name):
    a, b = unseen_pairs(name, 1), unseen_pairs(name, 1)
    np.testing.assert_array_equal(a.trajectories, b.trajectories)
    assert len(a) == 2 * DIRECTIONS + 1 and a.kinds == (name,)


def test_near_base_targets_and_ends_are_within_5_cm_of_the_base(sim):
    # the fold radius: |theta2| = 3 rad leaves the fingertip sqrt(l0² + l1² + 2 l0 l1 cos 3) from the base
    fold = math.sqrt(LINK0 ** 2 + LINK1 ** 2 + 2 * LINK0 * LINK1 * math.cos(3.0))
    for seed in range(8):
        _, targets, episodes = _group("near_base", seed, sim)
        assert np.linalg.norm(targets[0]) < NEAR_BASE
        reach = max(np.linalg.norm(targets[0]), fold)
        assert np.linalg.norm(tip(episodes[0])) < reach + 0.005


def test_near_extension_ends_almost_straight(sim):
    for seed in range(5):
        _, targets, episodes = _group("near_extension", seed, sim)
        assert NEAR_EXTENSION[0] <= np.linalg.norm(targets[0]) <= NEAR_EXTENSION[1]
        assert np.linalg.norm(tip(episodes[0])) > NEAR_EXTENSION[0] - 0.003
        assert abs(episodes[0][-1, Q[1]]) < 1.0  # r > 0.18 m needs cos theta2 > 0.36


def test_long_way_turns_the_shoulder_past_pi(sim):
    for seed in range(5):
        start, targets, episodes = _group("long_way", seed, sim)
        short = inverse_kinematics(targets[0], near=start.theta)
        e = episodes[0]
        assert abs(e[-1, Q[0]] - e[0, Q[0]]) > math.pi
        assert abs(e[-1, Q[0]]) > math.pi
        # the same place as the short way: the fingertip ends at the target
        assert np.linalg.norm(tip(e) - fingertip(*short)) < 0.005


def test_waypoint_passes_its_waypoint_at_speed(sim):
    for seed in range(5):
        start, targets, episodes = _group("waypoint", seed, sim)
        p = start.params
        e = episodes[0]
        assert np.linalg.norm(tip(e, p["at"]) - p["waypoint"]) < 0.01
        assert np.abs(e[p["at"], V]).max() > 0.1  # it does not stop there
        assert np.linalg.norm(tip(e) - targets[0]) < 0.005


def test_correction_heads_for_the_wrong_point_then_reaches_the_target(sim):
    for seed in range(5):
        start, targets, episodes = _group("correction", seed, sim)
        e = episodes[0]
        wrong = targets[0] + start.params["offset"]
        k = start.params["switch"]
        # by the switch it has moved towards the wrong point more than towards the target
        d0 = np.linalg.norm(tip(e, 0) - wrong)
        assert np.linalg.norm(tip(e, k) - wrong) < d0
        assert np.linalg.norm(tip(e) - targets[0]) < 0.005


def test_stop_and_go_stops_in_the_middle(sim):
    for seed in range(5):
        start, targets, episodes = _group("stop_and_go", seed, sim)
        p = start.params
        e = episodes[0]
        still = np.abs(e[:, V]).max(axis=1) < 0.05
        assert still[p["first"] + 2:p["first"] + p["pause"] - 1].all()
        assert np.abs(e[p["first"] + p["pause"] + 5, V]).max() > 0.1  # and goes again
        assert np.linalg.norm(tip(e) - targets[0]) < 0.005


def test_unsettled_is_still_moving_and_short_of_its_target(sim):
    short, moving = 0, 0
    for seed in range(6):
        _, targets, episodes = _group("unsettled", seed, sim)
        for t, e in zip(targets, episodes):
            moving += np.abs(e[-1, V]).max() > 0.05
            short += np.linalg.norm(tip(e) - t) > 0.01
    assert moving >= 45 and short >= 40, (moving, short)


def test_random_search_ends_off_its_target_still_moving(sim):
    errors, speeds = [], []
    for seed in range(4):
        _, targets, episodes = _group("random_search", seed, sim)
        errors += [np.linalg.norm(tip(e) - t) for t, e in zip(targets, episodes)]
        speeds += [np.abs(e[-1, V]).max() for e in episodes]
    # the tracked families end within 0.2 mm of a reachable target, at rest
    assert np.median(errors) > 0.003 and np.median(speeds) > 0.05, (np.median(errors), np.median(speeds))
