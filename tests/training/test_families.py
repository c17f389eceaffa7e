"""The reacher's behaviour families (training.data.reacher_families) and nav2d's walk styles
(training.data.nav2d.WALKS): each produces what its docstring says."""

from __future__ import annotations

import numpy as np
import pytest

from nudge.domains import REACHER
from nudge.domains.nav2d.spec import CELL, STEPS
from nudge.domains.reacher.sim import ReacherSim, expert, sample_target
from nudge.domains.reacher.spec import DIRECTIONS, STEP, direction_vector
from training.data.nav2d import WALKS
from training.data.reacher_families import EXPERT, FAMILIES

L = REACHER.layout
Q = [L.column("theta1"), L.column("theta2")]
V = [L.column("theta1_dot"), L.column("theta2_dot")]
ALL = {**FAMILIES, EXPERT.name: EXPERT}


@pytest.fixture(scope="module")
def sim():
    return ReacherSim()


def _group(family, seed, sim):
    """A group as training/data/reacher.py makes it: one draw, the centre target and its 8 STEP neighbours."""
    rng = np.random.default_rng(seed)
    start = family.draw(rng, sim)
    centre = sample_target(rng)
    targets = [centre] + [centre + STEP * direction_vector(d) for d in range(DIRECTIONS)]
    return start, targets, [family.run(sim, start, t) for t in targets]


@pytest.mark.parametrize("name", list(ALL))
def test_family_episodes_are_valid_and_share_their_start(name, sim):
    start, _, episodes = _group(ALL[name], 11, sim)
    for s in episodes:
        assert s.shape == (51, 4) and s.dtype == np.float32
        L.validate(s)
    s0 = np.stack([e[0] for e in episodes])
    assert (s0 == s0[0]).all(), f"{name}: the 9 episodes of a group start differently"
    np.testing.assert_allclose(s0[0, Q], start.theta, atol=1e-6)
    finals = np.stack([e[-1] for e in episodes])
    assert np.ptp(finals[:, Q], axis=0).max() > 0.05, f"{name}: the targets did not change where the arm went"


@pytest.mark.parametrize("name", list(ALL))
def test_family_episodes_start_at_the_drawn_start_state(name, sim):
    start, _, episodes = _group(ALL[name], 11, sim)
    np.testing.assert_allclose(episodes[0][0, Q], start.theta, atol=1e-6)
    np.testing.assert_allclose(episodes[0][0, V], start.theta_dot, atol=1e-6)


@pytest.mark.parametrize("name", list(ALL))
def test_family_is_deterministic_given_the_seed(name, sim):
    a = _group(ALL[name], 5, sim)[2]
    b = _group(ALL[name], 5, ReacherSim())[2]
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    c = _group(ALL[name], 6, sim)[2]
    assert not np.array_equal(a[0], c[0])


def test_expert_family_is_reacher_sim_expert(sim):
    for seed in range(4):
        start, targets, episodes = _group(EXPERT, seed, sim)
        for t, e in zip(targets, episodes):
            ref = expert(ReacherSim(), start.theta, start.theta_dot, t).states
            np.testing.assert_allclose(e, ref, atol=1e-6)


def _final_speed(name, sim, groups=6):
    out = []
    for g in range(groups):
        for e in _group(FAMILIES[name], 100 + g, sim)[2]:
            out.append(np.abs(e[-1, V]).max())
    return float(np.median(out))


def test_late_is_still_moving_at_the_last_step(sim):
    late, minjerk = _final_speed("late", sim), _final_speed("minjerk", sim)
    assert late > 0.05 and late > 10 * minjerk, (late, minjerk)


def test_moving_start_begins_in_motion(sim):
    speeds = []
    for seed in range(20):
        start = FAMILIES["moving_start"].draw(np.random.default_rng(seed), sim)
        speeds.append(np.abs(start.theta_dot).max())
    assert min(speeds) > 0.005, speeds  # beyond Reacher-v5's reset bound
    for seed in range(5):  # the reset families are within it
        assert np.abs(FAMILIES["minjerk"].draw(np.random.default_rng(seed), sim).theta_dot).max() <= 0.005


def test_noisy_differs_from_its_noiseless_quintic(sim):
    for seed in range(3):
        rng = np.random.default_rng(seed)
        start = FAMILIES["noisy"].draw(rng, sim)
        target = sample_target(rng)
        noisy = FAMILIES["noisy"].run(sim, start, target)
        # the same parameters without noise: minjerk's run reads only duration (and far_elbow, absent = False)
        clean = FAMILIES["minjerk"].run(sim, start, target)
        np.testing.assert_array_equal(noisy[0], clean[0])
        assert np.abs(noisy[:, Q] - clean[:, Q]).max() > 1e-3


# --- nav2d walk styles ---------------------------------------------------------------------------------

def _cells(states):
    c = np.rint(states / CELL)
    np.testing.assert_allclose(states, c * CELL, atol=1e-6)  # every state on a cell
    return c.astype(int)


def _pairs(n=25, seed=0):
    rng = np.random.default_rng(seed)
    return [((int(rng.integers(0, 31)), int(rng.integers(0, 31))), (int(rng.integers(0, 31)), int(rng.integers(0, 31))))
            for _ in range(n)]


@pytest.mark.parametrize("style", list(WALKS))
def test_walk_style_is_a_legal_walk_from_start_to_target(style):
    for i, (start, target) in enumerate(_pairs()):
        s = WALKS[style](start, target, np.random.default_rng(i))
        assert s.shape == (STEPS + 1, 2) and s.dtype == np.float32
        c = _cells(s)
        assert tuple(c[0]) == start and tuple(c[-1]) == target
        assert (np.abs(np.diff(c, axis=0)).sum(axis=1) <= 1).all(), f"{style}: a step of more than one cell"


def test_x_first_makes_every_x_move_before_any_y_move():
    checked = 0
    for i, (start, target) in enumerate(_pairs()):
        d = np.diff(_cells(WALKS["x_first"](start, target, np.random.default_rng(i))), axis=0)
        xs, ys = np.flatnonzero(d[:, 0]), np.flatnonzero(d[:, 1])
        if len(xs) and len(ys):
            assert xs.max() < ys.min()
            checked += 1
        d = np.diff(_cells(WALKS["y_first"](start, target, np.random.default_rng(i))), axis=0)
        xs, ys = np.flatnonzero(d[:, 0]), np.flatnonzero(d[:, 1])
        if len(xs) and len(ys):
            assert ys.max() < xs.min()
    assert checked > 10


def _interior_pause(cells) -> bool:
    moving = np.abs(np.diff(cells, axis=0)).sum(axis=1) > 0
    if not moving.any():
        return False
    last = np.flatnonzero(moving).max()
    return bool((~moving[:last]).any())


def test_pauses_really_pause_when_there_is_spare_time():
    rng = np.random.default_rng(0)
    short = [((10, 10), (13, 12)), ((0, 0), (2, 5)), ((20, 5), (15, 9)), ((7, 7), (7, 1))]  # spare >= 50 steps
    paused = random_paused = 0
    for i in range(40):
        start, target = short[i % len(short)]
        paused += _interior_pause(_cells(WALKS["pauses"](start, target, np.random.default_rng(i))))
        random_paused += _interior_pause(_cells(WALKS["random"](start, target, np.random.default_rng(i))))
    assert paused >= 30, paused
    assert random_paused == 0
    # no spare time: nothing to pause with, still legal and on time
    s = _cells(WALKS["pauses"]((0, 0), (30, 30), rng))
    assert (np.abs(np.diff(s, axis=0)).sum(axis=1) == 1).all()
