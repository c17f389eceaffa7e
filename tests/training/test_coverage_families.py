"""The shaped-path training families (training.data.reacher_coverage) and the workspace-wide centre
targets: each does what its table says, judged from the arm's geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nudge.domains import REACHER
from nudge.domains.reacher.sim import ReacherSim, inverse_kinematics
from nudge.domains.reacher.spec import LINK0, LINK1, fingertip
from training.data.reacher import DEFAULT, KNOWN
from training.data.reacher_coverage import COVERAGE
from training.data.reacher_families import FAMILIES, NEAR_BASE, NEAR_BASE_SHARE, workspace_target

from tests.support.reacher_groups import Q, V, group, tip

L = REACHER.layout


@pytest.fixture(scope="module")
def sim():
    return ReacherSim()


def _group(name, seed, sim):
    return group(COVERAGE[name], seed, sim)


def test_the_exported_model_trains_on_every_family():
    assert set(DEFAULT) == set(FAMILIES) | set(COVERAGE) and set(DEFAULT) <= set(KNOWN)


def test_workspace_targets_cover_the_disk_down_to_the_base():
    rng = np.random.default_rng(0)
    r = np.linalg.norm([workspace_target(rng) for _ in range(20000)], axis=1)
    assert r.max() <= LINK0 + LINK1
    # the inner disk's share: the drawn share, plus its area's share of the whole disk for the rest
    inner = NEAR_BASE_SHARE + (1 - NEAR_BASE_SHARE) * (NEAR_BASE / (LINK0 + LINK1)) ** 2
    assert abs(np.mean(r < NEAR_BASE) - inner) < 0.01
    assert np.mean(r < 0.02) > 0.02 and np.mean(r > 0.2) > 0.05  # the base and full extension


@pytest.mark.parametrize("name", list(COVERAGE))
def test_episodes_are_valid_share_their_start_and_follow_the_target(name, sim):
    start, _, episodes = _group(name, 3, sim)
    for s in episodes:
        assert s.shape == (51, 4) and s.dtype == np.float32
        L.validate(s)
    s0 = np.stack([e[0] for e in episodes])
    assert (s0 == s0[0]).all()
    np.testing.assert_allclose(s0[0, Q], start.theta, atol=1e-6)
    assert np.ptp(np.stack([tip(e) for e in episodes]), axis=0).max() > 0.02


def test_via_stops_at_its_waypoint_then_reaches_the_target(sim):
    checked = 0
    for seed in range(12):
        start, targets, episodes = _group("via", seed, sim)
        e, k = episodes[0], start.params["first"]
        checked += 1
        # it stops there, the tracker (critically damped at 25 rad/s) a step or two late
        assert min(np.linalg.norm(tip(e, t) - start.params["waypoint"]) for t in range(k, k + 4)) < 0.005
        # (a target inside the fold radius, ~2 cm, is reached at the arm's nearest point instead)
        if start.params["first"] + start.params["second"] <= 45 and np.linalg.norm(targets[0]) > 0.03:
            assert np.linalg.norm(tip(e) - targets[0]) < 0.005
    assert checked >= 4


def test_retarget_heads_for_the_wrong_point_first(sim):
    for seed in range(5):
        start, targets, episodes = _group("retarget", seed, sim)
        e, k = episodes[0], start.params["switch"]
        wrong = targets[0] + start.params["offset"]
        tip0 = tip(e, 0)
        # the fingertip on its way: along the line to the wrong point, not the one to the target
        heading = tip(e, k) - tip0
        to_wrong, to_target = wrong - tip0, targets[0] - tip0
        cos_w = heading @ to_wrong / (np.linalg.norm(heading) * np.linalg.norm(to_wrong))
        cos_t = heading @ to_target / (np.linalg.norm(heading) * np.linalg.norm(to_target))
        assert cos_w >= cos_t - 1e-6


def test_wide_turn_turns_the_shoulder_more_than_half_round(sim):
    for seed in range(5):
        start, targets, episodes = _group("wide_turn", seed, sim)
        e = episodes[0]
        assert abs(e[-1, Q[0]] - e[0, Q[0]]) > math.pi
        short = inverse_kinematics(targets[0], near=start.theta)
        assert np.linalg.norm(tip(e) - fingertip(*short)) < 0.005  # the same place as the short way


def test_slew_never_outruns_its_rate_and_leaves_far_goals_unreached(sim):
    unreached = 0
    for seed in range(6):
        start, targets, episodes = _group("slew", seed, sim)
        rate = start.params["rate"]
        for t, e in zip(targets, episodes):
            assert np.abs(e[1:, V]).max() < rate * 1.2 + 0.2
            goal = inverse_kinematics(t, near=start.theta)
            # a joint move longer than 50 steps at the rate cannot be done
            if np.abs(goal - start.theta).max() > rate * 1.0 + 0.1:
                unreached += 1
                assert np.abs(e[-1, V]).max() > 0.1 * rate
    assert unreached > 0
