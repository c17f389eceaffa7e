"""The sized-ask rule and the workspace limits, against geometry worked out by hand."""

import math

import numpy as np
import pytest

from nudge.domains import NAV2D, REACHER
from nudge.judging import (DIRECTION_TOLERANCE_DEG, SIZE_TOLERANCE_FRACTION, judge_ask, reachable_along,
                           saturated)

CM = 0.01
CELL = 1 / 30


def rotated(v, deg):
    a = math.radians(deg)
    return np.array([v[0] * math.cos(a) - v[1] * math.sin(a), v[0] * math.sin(a) + v[1] * math.cos(a)])


def test_a_sized_ask_passes_within_15_percent_and_10_degrees():
    asked = np.array([4 * CM, 0.0])
    assert judge_ask(REACHER, np.array([4.59 * CM, 0.0]), asked).ok  # 14.75% long
    assert not judge_ask(REACHER, np.array([4.61 * CM, 0.0]), asked).ok  # 15.25% long
    assert judge_ask(REACHER, rotated(asked, 9.9), asked).ok
    j = judge_ask(REACHER, rotated(asked, 10.1), asked)
    assert not j.ok and j.length_ok and not j.angle_ok


def test_small_asks_get_the_5_mm_floor():
    asked = np.array([0.0, 1 * CM])  # 15% of 1 cm is 1.5 mm: the 5 mm floor applies
    assert judge_ask(REACHER, np.array([0.0, 1.49 * CM]), asked).ok
    assert not judge_ask(REACHER, np.array([0.0, 1.51 * CM]), asked).ok
    assert judge_ask(REACHER, np.array([0.0, 1.0 * CM]), asked).length_tolerance == pytest.approx(0.5 * CM)
    assert SIZE_TOLERANCE_FRACTION * 10 * CM == pytest.approx(judge_ask(REACHER, np.zeros(2), np.array([10 * CM, 0])).length_tolerance)


@pytest.mark.parametrize("deg", [0, 37, 90, 200, 315])
def test_the_rule_turns_with_the_plane(deg):
    asked, realized = np.array([3 * CM, 0.0]), np.array([3.3 * CM, 0.2 * CM])
    a, b = judge_ask(REACHER, realized, asked), judge_ask(REACHER, rotated(realized, deg), rotated(asked, deg))
    assert (a.ok, a.length_ok, a.angle_ok) == (b.ok, b.length_ok, b.angle_ok)
    assert a.angle_deg == pytest.approx(b.angle_deg, abs=1e-6) and a.angle_deg < DIRECTION_TOLERANCE_DEG


def test_the_grid_wants_the_exact_cells():
    asked = np.array([3 * CELL, -1 * CELL])
    assert judge_ask(NAV2D, np.array([3 * CELL, -1 * CELL]), asked).ok
    assert not judge_ask(NAV2D, np.array([3 * CELL, 0.0]), asked).ok
    assert not judge_ask(NAV2D, np.array([4 * CELL, -1 * CELL]), asked).ok


def test_the_arms_reach_bounds_an_ask():
    # fingertip 15 cm out along +x: the 21 cm disk leaves 6 cm further right, so 10 cm asked gives 0.6
    assert reachable_along(REACHER, np.array([0.15, 0.0]), np.array([0.10, 0.0])) == pytest.approx(0.6)
    # straight up from there: sqrt(0.21² - 0.15²) = 0.1470 m fits a 10 cm ask, not a 20 cm one
    assert reachable_along(REACHER, np.array([0.15, 0.0]), np.array([0.0, 0.10])) == 1.0
    assert reachable_along(REACHER, np.array([0.15, 0.0]), np.array([0.0, 0.20])) == pytest.approx(
        math.sqrt(0.21 ** 2 - 0.15 ** 2) / 0.20)


def test_the_grids_walls_bound_an_ask():
    # agent on cell (12, 12): 18 cells up to the top wall
    start = np.array([12 * CELL, 12 * CELL])
    assert reachable_along(NAV2D, start, np.array([0.0, 25 * CELL])) == pytest.approx(18 / 25)
    assert reachable_along(NAV2D, start, np.array([-12 * CELL, 0.0])) == pytest.approx(1.0)
    # a start on the wall may stay; one outside the arena allows nothing
    assert reachable_along(NAV2D, np.array([1.0, 0.0]), np.zeros(2)) == 1.0
    assert reachable_along(NAV2D, np.array([1.01, 0.5]), np.array([-0.1, 0.0])) == 0.0


def test_saturation_is_a_multi_step_move_that_fell_short():
    step = 5 * CM
    assert saturated(along=8.0 * CM, scale=4.0, asked_length=step)  # 8 of 20 cm
    assert not saturated(along=13.0 * CM, scale=4.0, asked_length=step)  # 13 of 20 cm: 65%
    assert not saturated(along=1.0 * CM, scale=1.0, asked_length=step)  # one step: the minimum-move rule judges it
