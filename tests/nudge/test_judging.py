"""The verification rule (nudge.judging.judge) against geometry worked out by hand: the 45° cone, the least
move of 0.35 of a step scaled by min(|λ|, 1), the sign of λ, and "stay" as the domain's own no-change label.
No expectation here calls the rule; each is a number from the module's docstring and the reacher's spec
(STEP = 5 cm, THRESHOLD = 1.75 cm) or nav2d's cell (1/30)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from nudge.domains import NAV2D, REACHER
from nudge.judging import ANGLE_THRESHOLD_DEG, MIN_MOVE_FRACTION, asked_step, boundary, judge, length_tolerance

STEP = 0.05
"""The reacher's feedback step, metres (nudge.domains.reacher.spec.STEP), written out: the rule's inputs."""
CELL = 1 / 30
RIGHT, LEFT, UP, DOWN, STAY = (2, 1), (0, 1), (1, 2), (1, 0), (1, 1)
UP_RIGHT = (2, 2)


def polar(length, deg):
    a = math.radians(deg)
    return np.array([length * math.cos(a), length * math.sin(a)])


def test_the_constants_are_the_documented_ones():
    assert ANGLE_THRESHOLD_DEG == 45.0
    assert MIN_MOVE_FRACTION == pytest.approx(0.35, abs=1e-15)


def test_a_full_step_in_the_asked_direction_passes_with_its_numbers():
    j = judge(REACHER, np.array([STEP, 0.0]), RIGHT)
    assert j.ok
    np.testing.assert_allclose(j.requested_direction, [1.0, 0.0], atol=1e-15)
    assert j.angle_deg == pytest.approx(0.0, abs=1e-6)
    assert j.along == pytest.approx(STEP, abs=1e-15)
    assert j.least == pytest.approx(0.35 * STEP, abs=1e-15)


@pytest.mark.parametrize("deg, ok", [(0, True), (30, True), (44.9, True), (45.1, False), (60, False), (90, False),
                                     (-44.9, True), (-45.1, False), (180, False)])
def test_the_cone_is_45_degrees_either_side(deg, ok):
    # a full step at deg from +x against "move right": along = STEP cos(deg) >= 0.35 STEP up to 69.5°, so only
    # the angle decides here
    j = judge(REACHER, polar(STEP, deg), RIGHT)
    assert j.ok is ok
    assert j.angle_deg == pytest.approx(abs(deg), abs=1e-6)
    assert j.along == pytest.approx(STEP * math.cos(math.radians(deg)), abs=1e-12)


def test_a_diagonal_label_asks_along_the_diagonal():
    j = judge(REACHER, polar(STEP, 45.0), UP_RIGHT)
    np.testing.assert_allclose(j.requested_direction, [math.sqrt(0.5)] * 2, atol=1e-12)
    assert j.ok and j.angle_deg == pytest.approx(0.0, abs=1e-6) and j.along == pytest.approx(STEP, abs=1e-12)
    # straight right is 45° off "up and to the right": inside by a hair at 44.9° (along cos 44.9° of a step)
    assert judge(REACHER, polar(STEP, 0.1), UP_RIGHT).ok
    assert not judge(REACHER, polar(STEP, -0.1), UP_RIGHT).ok


@pytest.mark.parametrize("length_in_steps, ok", [
    (0.02, False),  # 1 mm: in the right direction, but no move
    (0.30, False),
    (0.349, False),
    (0.351, True),
    (0.5, True),
    (3.0, True),  # more than asked still moves the way asked
])
def test_the_least_move_is_035_of_a_step(length_in_steps, ok):
    j = judge(REACHER, np.array([length_in_steps * STEP, 0.0]), RIGHT)
    assert j.angle_deg == pytest.approx(0.0, abs=1e-6)
    assert j.ok is ok


def test_one_millimetre_right_is_not_move_right():
    j = judge(REACHER, np.array([0.001, 0.0]), RIGHT)
    assert j.angle_deg == pytest.approx(0.0, abs=1e-6) and not j.ok


@pytest.mark.parametrize("scale, length_in_steps, ok", [
    (2.0, 0.5, True),  # λ > 1 asks for no more than λ = 1: least 0.35 of a step, and half a step is more
    (2.0, 0.34, False),
    (10.0, 0.36, True),
    (0.5, 0.2, True),  # λ = 0.5 asks half: least 0.175 of a step
    (0.5, 0.17, False),
    (0.1, 0.04, True),  # least 0.035
    (0.1, 0.03, False),
])
def test_the_least_move_scales_with_lambda_up_to_one(scale, length_in_steps, ok):
    j = judge(REACHER, np.array([length_in_steps * STEP, 0.0]), RIGHT, scale)
    assert j.least == pytest.approx(0.35 * min(abs(scale), 1.0) * STEP, abs=1e-15)
    assert j.ok is ok


def test_a_negative_lambda_asks_the_other_way():
    j = judge(REACHER, np.array([-STEP, 0.0]), RIGHT, -1.0)
    assert j.ok
    np.testing.assert_allclose(j.requested_direction, [-1.0, 0.0], atol=1e-15)
    assert j.along == pytest.approx(STEP, abs=1e-15)
    assert not judge(REACHER, np.array([STEP, 0.0]), RIGHT, -1.0).ok
    # |λ| bounds the least move for negative λ too: least 0.35·0.5 step at λ = -0.5
    assert judge(REACHER, np.array([-0.2 * STEP, 0.0]), RIGHT, -0.5).ok
    assert judge(REACHER, np.array([-0.2 * STEP, 0.0]), RIGHT, -0.5).least == pytest.approx(0.175 * STEP)
    assert not judge(REACHER, np.array([-0.17 * STEP, 0.0]), RIGHT, -0.5).ok


def test_no_change_fails_a_move():
    j = judge(REACHER, np.zeros(2), UP)
    assert not j.ok and j.angle_deg == 180.0 and j.along == 0.0


@pytest.mark.parametrize("change, ok", [
    ((0.0, 0.0), True),
    ((0.017, -0.017), True),  # within THRESHOLD = 1.75 cm on both axes
    ((0.018, 0.0), False),
    ((0.0, -0.018), False),
])
def test_stay_passes_within_the_threshold_per_axis(change, ok):
    j = judge(REACHER, np.array(change), STAY)
    assert j.ok is ok
    assert j.angle_deg is None and j.along == 0.0 and j.least == 0.0
    np.testing.assert_array_equal(j.requested_direction, [0.0, 0.0])


def test_lambda_zero_is_stay_whatever_the_label():
    assert judge(REACHER, np.zeros(2), RIGHT, 0.0).ok
    assert not judge(REACHER, np.array([STEP, 0.0]), RIGHT, 0.0).ok
    assert judge(REACHER, np.array([STEP, 0.0]), RIGHT, 0.0).angle_deg is None


def test_nav2d_moves_and_stays_in_cells():
    three_right = NAV2D.parse("move 3 right")
    stay = NAV2D.parse("stay")
    assert judge(NAV2D, np.array([3 * CELL, 0.0]), three_right).ok
    # one cell of three: along 1/30 against the least 0.35 · 3/30
    assert not judge(NAV2D, np.array([1 * CELL, 0.0]), three_right).ok
    assert judge(NAV2D, np.array([2 * CELL, 0.0]), three_right).ok
    assert judge(NAV2D, np.array([0.4 * CELL, -0.4 * CELL]), stay).ok  # rounds to no cell
    assert not judge(NAV2D, np.array([0.6 * CELL, 0.0]), stay).ok  # rounds to one cell


def test_asked_step_is_the_labels_step_and_its_length():
    assert asked_step(REACHER, RIGHT) == pytest.approx((STEP, 0.0, STEP))
    ax, ay, n = asked_step(REACHER, (0, 0))
    assert (ax, ay) == pytest.approx((-STEP * math.sqrt(0.5), -STEP * math.sqrt(0.5))) and n == pytest.approx(STEP)
    assert asked_step(NAV2D, NAV2D.parse("move 3 right")) == pytest.approx((0.1, 0.0, 0.1))
    assert asked_step(REACHER, STAY) == (0.0, 0.0, 0.0)


def test_the_boundary_word_and_the_tolerance_per_domain():
    assert boundary(REACHER) == "reach" and boundary(NAV2D) == "walls"
    assert length_tolerance(NAV2D, 0.3) == 0.0
    # reacher: 15% of the ask, or 5 mm, whichever is larger; they meet at 3.33 cm
    assert length_tolerance(REACHER, 0.10) == pytest.approx(0.015)
    assert length_tolerance(REACHER, 0.02) == pytest.approx(0.005)
    assert length_tolerance(REACHER, 0.0) == pytest.approx(0.005)


# --- rotation: the rule knows no axis but the asked direction -------------------------------------------


@dataclass(frozen=True)
class Pointing:
    """A domain whose one move label asks for ``step``: enough of a Domain for judge's move path."""
    step: tuple[float, float]

    def direction_of(self, label):
        return np.array(self.step)


def rotate(v, deg):
    a = math.radians(deg)
    return np.array([v[0] * math.cos(a) - v[1] * math.sin(a), v[0] * math.sin(a) + v[1] * math.cos(a)])


finite = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)


@settings(max_examples=300, deadline=None)
@given(step_deg=st.floats(0, 360), step_len=st.floats(0.01, 1.0), cx=finite, cy=finite,
       turn=st.floats(-720, 720), scale=st.floats(-3, 3).filter(lambda s: abs(s) > 1e-3))
def test_judging_turns_with_the_plane(step_deg, step_len, cx, cy, turn, scale):
    step, change = polar(step_len, step_deg), np.array([cx, cy])
    assume(np.hypot(cx, cy) > 1e-6)
    a = judge(Pointing(tuple(step)), change, ("go",), scale)
    b = judge(Pointing(tuple(rotate(step, turn))), rotate(change, turn), ("go",), scale)
    # away from the two boundaries, where a rounding of the turn could tip the verdict
    assume(abs(a.angle_deg - ANGLE_THRESHOLD_DEG) > 1e-6 and abs(a.along - a.least) > 1e-9)
    assert a.ok == b.ok
    assert a.angle_deg == pytest.approx(b.angle_deg, abs=1e-5)
    assert a.along == pytest.approx(b.along, abs=1e-9) and a.least == pytest.approx(b.least, abs=1e-12)
    np.testing.assert_allclose(b.requested_direction, rotate(a.requested_direction, turn), atol=1e-9)
    # and the verdict is the geometry's: inside the cone and at least the least move
    cos = (change @ step) / (np.linalg.norm(change) * step_len) * math.copysign(1.0, scale)
    along = np.linalg.norm(change) * cos
    assert a.ok == (cos >= math.cos(math.radians(45.0)) - 1e-12 and along >= 0.35 * min(abs(scale), 1) * step_len)


@pytest.mark.parametrize("quarter", [1, 2, 3])
def test_the_reachers_labels_turn_with_the_plane(quarter):
    """A quarter turn maps the reacher's labels onto each other ((dx, dy) -> (-dy, dx)): the verdicts follow."""
    rng = np.random.default_rng(quarter)

    def turn_label(label):
        dx, dy = label[0] - 1, label[1] - 1
        for _ in range(quarter):
            dx, dy = -dy, dx
        return dx + 1, dy + 1

    for label in [(x, y) for x in range(3) for y in range(3) if (x, y) != STAY]:
        for change in rng.normal(scale=STEP, size=(40, 2)):
            a = judge(REACHER, change, label)
            b = judge(REACHER, rotate(change, 90 * quarter), turn_label(label))
            if abs(a.angle_deg - 45.0) > 1e-6 and abs(a.along - a.least) > 1e-9:
                assert a.ok == b.ok
