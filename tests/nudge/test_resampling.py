"""Resampling in time onto the model's grid: exact on what a cubic Hermite spline holds (ramps, cubics),
held or cut only where the behaviour has come to rest, refused otherwise. Expected values by hand."""

from __future__ import annotations

import numpy as np
import pytest

from nudge.domains import NAV2D, REACHER
from nudge.errors import InvalidInput
from nudge.resampling import to_model_time

MODEL_T = np.arange(51) * 0.02  # the reacher model's 51 states over 1 s


def reacher_of(t, theta1, theta2, rate1, rate2):
    return np.column_stack([theta1(t), theta2(t), rate1(t), rate2(t)])


def test_a_ramp_resampled_is_still_the_ramp():
    t = np.arange(101) * 0.01
    ramp = reacher_of(t, lambda t: 0.3 + 0.5 * t, lambda t: -0.2 + 1.5 * t, lambda t: 0.5 + 0 * t, lambda t: 1.5 + 0 * t)
    r = to_model_time(REACHER, ramp, dt=0.01)
    np.testing.assert_allclose(r.states[:, 0], 0.3 + 0.5 * MODEL_T, atol=1e-12)
    np.testing.assert_allclose(r.states[:, 1], -0.2 + 1.5 * MODEL_T, atol=1e-12)
    np.testing.assert_allclose(r.states[:, 2:], np.tile([0.5, 1.5], (51, 1)), atol=1e-12)
    assert r.interpolated and "from 101 states at 0.01 s (1 s) to the model's 51 states at 0.02 s" in r.note


def test_upsampling_a_cubic_keeps_the_cubic_and_its_derivative():
    # theta(t) = t³ - t², theta'(t) = 3t² - 2t: a cubic Hermite spline through samples of a cubic is the cubic
    t = np.arange(21) * 0.05
    cubic = reacher_of(t, lambda t: t ** 3 - t ** 2, lambda t: 0.5 * t ** 3, lambda t: 3 * t ** 2 - 2 * t,
                       lambda t: 1.5 * t ** 2)
    r = to_model_time(REACHER, cubic, dt=0.05)
    np.testing.assert_allclose(r.states[:, 0], MODEL_T ** 3 - MODEL_T ** 2, atol=1e-12)
    np.testing.assert_allclose(r.states[:, 2], 3 * MODEL_T ** 2 - 2 * MODEL_T, atol=1e-12)
    np.testing.assert_allclose(r.states[:, 3], 1.5 * MODEL_T ** 2, atol=1e-12)


def test_the_model_layout_is_left_alone():
    x = np.random.default_rng(0).normal(size=(51, 4))
    r = to_model_time(REACHER, x)
    assert r.note == "" and r.states is not None
    np.testing.assert_array_equal(r.states, x)


def at_rest_after(stop: float, t):
    """A reach that is still from ``stop`` seconds on: theta1 rises as a smooth step to 1 rad."""
    u = np.clip(t / stop, 0, 1)
    return reacher_of(t, lambda t: 10 * u ** 3 - 15 * u ** 4 + 6 * u ** 5, lambda t: 0 * t,
                      lambda t: (30 * u ** 2 - 60 * u ** 3 + 30 * u ** 4) / stop, lambda t: 0 * t)


def test_shorter_at_rest_is_held_and_still_moving_is_refused():
    t = np.arange(31) * 0.02  # 0.6 s
    r = to_model_time(REACHER, at_rest_after(0.4, t), dt=0.02)
    assert r.held and "held at its last state for the last 0.4 s" in r.note
    np.testing.assert_allclose(r.states[30:, 0], 1.0, atol=1e-12)
    np.testing.assert_array_equal(r.states[30:, 2:], 0.0)
    with pytest.raises(InvalidInput, match=r"0.4 s short of the model's 1 s.*still moving at the end"):
        to_model_time(REACHER, at_rest_after(0.8, t), dt=0.02)


def test_longer_with_a_resting_tail_is_cut_and_a_moving_one_refused():
    t = np.arange(76) * 0.02  # 1.5 s
    r = to_model_time(REACHER, at_rest_after(0.9, t), dt=0.02)
    assert r.cut and not r.interpolated and "cut at the model's 1 s horizon" in r.note
    np.testing.assert_allclose(r.states, at_rest_after(0.9, MODEL_T), atol=1e-12)
    with pytest.raises(InvalidInput, match=r"still moves .* cm after the model's 1 s horizon"):
        to_model_time(REACHER, at_rest_after(1.4, t), dt=0.02)


def test_too_coarse_too_few_and_bad_dt_are_refused():
    t = np.arange(11) * 0.1
    with pytest.raises(InvalidInput, match=r"0.1 s apart are too coarse.*at most 0.05 s"):
        to_model_time(REACHER, at_rest_after(0.5, t), dt=0.1)
    with pytest.raises(InvalidInput, match="holds 1 state; at least 2"):
        to_model_time(REACHER, np.zeros((1, 4)), dt=0.01)
    with pytest.raises(InvalidInput, match="input dt is -0.01"):
        to_model_time(REACHER, np.zeros((5, 4)), dt=-0.01)


def walk(moves: list[tuple[int, int]], start=(3, 4)) -> np.ndarray:
    cells = [np.array(start)]
    for m in moves:
        cells.append(cells[-1] + m)
    return np.array(cells, np.float64) / 30


def test_nav2d_a_shorter_walk_is_held_where_it_stopped():
    w = walk([(1, 0)] * 5 + [(0, 1)] * 3)  # 9 states: 8 moves
    r = to_model_time(NAV2D, w)
    assert r.states.shape == (61, 2) and "held at its last state for the last 52 moves" in r.note
    np.testing.assert_allclose(r.states[:9], w)
    np.testing.assert_allclose(r.states[9:], np.tile(np.array([8, 7]) / 30, (52, 1)))


def test_nav2d_a_longer_walk_is_cut_only_after_its_last_move():
    stopped = walk([(1, 0)] * 10 + [(0, 0)] * 70)
    r = to_model_time(NAV2D, stopped)
    assert r.cut and not r.interpolated
    np.testing.assert_allclose(r.states, stopped[:61])
    moving = walk([(0, 0)] * 62 + [(1, 0)] * 3)
    with pytest.raises(InvalidInput, match="still moves 3.0 cells after"):
        to_model_time(NAV2D, moving)
    with pytest.raises(InvalidInput, match=r"one move apart \(dt 1\)"):
        to_model_time(NAV2D, walk([(1, 0)] * 10), dt=0.5)


def test_a_dt_the_rates_contradict_is_refused():
    t = np.arange(51) * 0.02
    x = at_rest_after(0.8, t)
    assert to_model_time(REACHER, x, dt=0.02).note == ""
    with pytest.raises(InvalidInput, match=r"as if they were 0.02 s apart, not the stated 0.01 s"):
        to_model_time(REACHER, x, dt=0.01)
    still = np.zeros((20, 4))  # nothing moves: nothing to judge the dt by, held as it is
    assert to_model_time(REACHER, still, dt=0.01).held
