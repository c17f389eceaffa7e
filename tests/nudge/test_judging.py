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
from nudge.judging import (ANGLE_THRESHOLD_DEG, MIN_MOVE_FRACTION, _outline, asked_step, boundary, judge, judge_ask,
                           judge_rows, length_tolerance, reachable_along, saturated)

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


@settings(max_examples=40, deadline=None)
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


# --- the edges, exactly -----------------------------------------------------------------------------------


def test_exactly_45_degrees_passes():
    j = judge(REACHER, np.array([0.05, 0.05]), RIGHT)  # the diagonal: acos(1/√2) is 45.0 to the last bit
    assert j.angle_deg == 45.0 and j.ok


def test_exactly_the_least_move_passes_and_one_ulp_less_does_not():
    least = judge(REACHER, np.array([STEP, 0.0]), RIGHT).least
    assert judge(REACHER, np.array([least, 0.0]), RIGHT).ok
    assert not judge(REACHER, np.array([np.nextafter(least, 0.0), 0.0]), RIGHT).ok


def test_a_change_exactly_as_asked_has_angle_zero_even_when_rounding_says_cos_above_one():
    # (-10, -8) cells: its own direction gives a cosine of 1.0000000000000002 in floats, clamped to 1
    label = (20, 22)  # left_10, down_8
    j = judge(NAV2D, np.array([-10 * CELL, -8 * CELL]), label)
    assert j.ok and j.angle_deg == 0.0
    a = np.array([0.1263414216486129, -0.19890459993194076])  # the same for a sized ask, and -1 - 2e-16 for -a
    assert judge_ask(REACHER, a, a).angle_deg == 0.0 and judge_ask(REACHER, a, a).ok
    assert judge_ask(REACHER, -a, a).angle_deg == 180.0
    assert judge_ask(REACHER, np.zeros(2), a).angle_deg == 180.0  # no change at all: as far off as it gets


def test_a_change_exactly_against_the_ask_has_angle_180_even_when_rounding_says_cos_below_minus_one():
    # -1.34 times the step of nav2d's label (0, 1): the cosine comes out as -1.0000000000000002, clamped to -1
    ax, ay, _ = asked_step(NAV2D, (0, 1))
    change = np.array([1.3361017165948652, 1.2915649927083697])
    assert change[0] * ax < 0 and change[1] * ay < 0 and math.isclose(change[0] / ax, change[1] / ay)
    j = judge(NAV2D, change, (0, 1))
    assert j.angle_deg == 180.0 and not j.ok


def test_a_sized_ask_at_exactly_its_tolerance_passes():
    # 5 mm asked, 1 cm realized: 5 mm long, the 5 mm floor exactly
    j = judge_ask(REACHER, np.array([0.01, 0.0]), np.array([0.005, 0.0]))
    assert (j.length_error, j.length_tolerance) == (0.005, 0.005) and j.length_ok and j.ok
    assert not judge_ask(REACHER, np.array([np.nextafter(0.01, 1.0), 0.0]), np.array([0.005, 0.0])).length_ok
    # and short by as much
    assert judge_ask(REACHER, np.array([0.005, 0.0]), np.array([0.01, 0.0])).ok


def test_a_sized_ask_of_no_change_wants_at_most_the_floor():
    stay = np.zeros(2)
    j = judge_ask(REACHER, np.array([0.0, 0.005]), stay)
    assert (j.ok, j.length_ok, j.angle_ok, j.angle_deg) == (True, True, True, None)
    assert (j.length_error, j.length_tolerance, j.angle_tolerance_deg) == (0.005, 0.005, 10.0)
    j = judge_ask(REACHER, np.array([0.0, 0.0051]), stay)
    assert (j.ok, j.length_ok, j.angle_ok) == (False, False, True)


def test_a_sized_ask_names_its_numbers():
    j = judge_ask(REACHER, np.array([0.6, 0.8]), np.array([1.0, 0.0]))  # a 3-4-5 triangle: 53.13°, length 1
    assert j.angle_deg == pytest.approx(math.degrees(math.atan2(0.8, 0.6)), abs=1e-9)
    assert j.length_error == pytest.approx(0.0, abs=1e-15) and j.length_ok is True and j.angle_ok is False
    assert j.ok is False
    assert j.length_tolerance == pytest.approx(0.15) and j.angle_tolerance_deg == 10.0
    j = judge_ask(REACHER, np.array([1.0, 0.0]), np.array([1.0, 0.0]))  # an ask one plane unit long
    assert j.angle_deg == 0.0 and j.ok


def test_the_grid_judges_cells_and_names_its_numbers():
    asked = np.array([3 * CELL, -1 * CELL])
    j = judge_ask(NAV2D, asked, asked)
    assert (j.ok, j.length_ok, j.angle_ok) == (True, True, True)
    assert j.length_error == 0.0 and j.angle_deg == pytest.approx(0.0, abs=1e-6)
    assert (j.length_tolerance, j.angle_tolerance_deg) == (0.0, 0.0)
    j = judge_ask(NAV2D, np.array([3 * CELL, 0.0]), asked)  # one cell short on y
    assert (j.ok, j.length_ok, j.angle_ok) == (False, False, False)
    assert j.length_error == pytest.approx((3 - math.sqrt(10)) * CELL, abs=1e-12)
    assert j.angle_deg == pytest.approx(math.degrees(math.atan(1 / 3)), abs=1e-9)
    assert (j.length_tolerance, j.angle_tolerance_deg) == (0.0, 0.0)
    # within half a cell rounds to the same cells
    assert judge_ask(NAV2D, np.array([3.4 * CELL, -0.6 * CELL]), asked).ok
    j = judge_ask(NAV2D, np.zeros(2), np.zeros(2))
    assert j.ok and j.angle_deg is None and j.length_error == 0.0


def test_saturation_needs_more_than_one_step_and_falls_short_strictly():
    assert not saturated(along=0.0, scale=1.0, asked_length=1.0)  # one step is never saturated
    assert saturated(along=0.0, scale=1.5, asked_length=1.0)
    assert not saturated(along=1.2, scale=2.0, asked_length=1.0)  # exactly 60% of two steps
    assert saturated(along=1.19, scale=2.0, asked_length=1.0)
    assert saturated(along=0.08, scale=-4.0, asked_length=0.05)  # |λ|: 8 of 20 cm
    assert not saturated(along=0.13, scale=-4.0, asked_length=0.05)


# --- the workspace's outline ------------------------------------------------------------------------------


@dataclass(frozen=True)
class Outlined:
    """A domain with a workspace outline of its own: enough of a Domain for reachable_along."""
    name: str
    points: tuple

    def workspace(self):
        return np.array(self.points)


def circle(cx, cy, r, n=90, squash=0.0):
    a = np.linspace(0, 2 * np.pi, n + 1)
    return Outlined("circle", tuple(map(tuple, np.stack([cx + (r + squash * np.cos(2 * a)) * np.cos(a),
                                                        cy + r * np.sin(a)], axis=1))))


BOX = Outlined("box", ((2.0, 1.0), (5.0, 1.0), (5.0, 3.0), (2.0, 3.0), (2.0, 1.0)))
DISK = circle(0.3, -0.2, 0.1)


def test_this_builds_outlines_have_closed_forms():
    kind, (cx, cy, r) = _outline(REACHER)
    assert kind == "disk" and (cx, cy, r) == pytest.approx((0.0, 0.0, 0.21), abs=1e-12)
    assert _outline(NAV2D) == ("box", (0.0, 0.0, 1.0, 1.0))
    assert _outline(BOX) == ("box", (2.0, 1.0, 5.0, 3.0))
    kind, (cx, cy, r) = _outline(DISK)
    assert kind == "disk" and (cx, cy, r) == pytest.approx((0.3, -0.2, 0.1), abs=1e-12)


@pytest.mark.parametrize("outline", [
    Outlined("triangle", ((0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (0.0, 0.0))),  # two edges on the axes, one not
    circle(0.0, 0.0, 0.21, squash=1e-9),  # radii 1e-9 m apart: an ellipse, not the disk
])
def test_an_outline_neither_disk_nor_box_is_refused(outline):
    with pytest.raises(ValueError, match=f"{outline.name}'s workspace outline is neither a disk nor a box"):
        _outline(outline)


def test_the_reach_off_the_origin_and_on_its_edge():
    # a disk centred at (0.3, -0.2), radius 0.1: from its centre, 0.05 right of it, and 0.05 above
    assert reachable_along(DISK, np.array([0.3, -0.2]), np.array([0.2, 0.0])) == pytest.approx(0.5)
    assert reachable_along(DISK, np.array([0.35, -0.2]), np.array([0.1, 0.0])) == pytest.approx(0.5)
    # from (0.35, -0.15) straight up: leaves where (y + 0.2)² = 0.01 - 0.05², y = -0.2 + √0.0075
    want = (-0.2 + math.sqrt(0.0075) + 0.15) / 0.1
    assert reachable_along(DISK, np.array([0.35, -0.15]), np.array([0.0, 0.1])) == pytest.approx(want)
    assert reachable_along(DISK, np.array([0.3, -0.1]), np.array([0.0, -0.1])) == pytest.approx(1.0)  # from the edge, in
    assert reachable_along(DISK, np.array([0.3, -0.35]), np.array([0.0, 0.1])) == 0.0  # outside, below it
    assert reachable_along(DISK, np.array([0.3, -0.2]), np.zeros(2)) == 1.0


def test_the_arms_reach_from_the_rim_and_beyond():
    assert reachable_along(REACHER, np.array([0.21, 0.0]), np.array([-0.1, 0.0])) == pytest.approx(1.0)
    assert reachable_along(REACHER, np.array([0.0, 0.21]), np.array([0.0, -0.1])) == pytest.approx(1.0)
    assert reachable_along(REACHER, np.array([0.0, 0.25]), np.array([0.0, -0.1])) == 0.0
    assert reachable_along(REACHER, np.array([0.0, 0.0]), np.array([1.0, 0.0])) == pytest.approx(0.21)
    assert reachable_along(REACHER, np.array([0.1, 0.0]), np.zeros(2)) == 1.0
    # from (0.1, 0.1) straight up: leaves at y = √(0.21² - 0.1²)
    want = (math.sqrt(0.21 ** 2 - 0.01) - 0.1) / 0.1
    assert reachable_along(REACHER, np.array([0.1, 0.1]), np.array([0.0, 0.1])) == pytest.approx(want)


def test_a_box_off_the_origin_bounds_an_ask():
    assert reachable_along(BOX, np.array([3.0, 2.0]), np.array([4.0, 0.0])) == pytest.approx(0.5)  # 2 of 4 right
    assert reachable_along(BOX, np.array([3.0, 2.0]), np.array([-2.0, 0.0])) == pytest.approx(0.5)
    assert reachable_along(BOX, np.array([3.0, 2.0]), np.array([0.0, 4.0])) == pytest.approx(0.25)
    assert reachable_along(BOX, np.array([3.0, 2.0]), np.array([0.0, -4.0])) == pytest.approx(0.25)
    assert reachable_along(BOX, np.array([1.9, 2.0]), np.array([1.0, 0.0])) == 0.0
    assert reachable_along(BOX, np.array([3.0, 3.1]), np.array([0.0, -1.0])) == 0.0


@pytest.mark.parametrize("start", [(0.0, 0.5), (1.0, 0.5), (0.5, 0.0), (0.5, 1.0),  # on each wall
                                   (-1e-12, 0.5), (1.0 + 1e-12, 0.5), (0.5, -1e-12), (0.5, 1.0 + 1e-12)])
def test_a_start_on_a_wall_or_a_rounding_beyond_it_is_inside(start):
    assert reachable_along(NAV2D, np.array(start), np.zeros(2)) == 1.0


@pytest.mark.parametrize("domain", [REACHER, NAV2D], ids=["reacher", "nav2d"])
def test_the_rule_on_whole_rows_gives_each_rows_own_judgement_bit_for_bit(domain):
    """A batch's answers are judged on whole rows: every field equals judge of that row alone, for every
    label, λ of either sign, λ = 0, a change of zero, changes on the cone's edge and a NaN change."""
    rng = np.random.default_rng(3)
    labels = domain.all_labels()[:40]
    rows, ls, scales = [], [], []
    for label in labels:
        ax, ay, _ = asked_step(domain, label)
        for scale in (1.0, -1.0, 0.5, 2.0, 0.0):
            for c in (rng.normal(scale=0.05, size=2), np.array([ax, ay]) * 0.35, np.zeros(2),
                      polar(0.05, 45.0 + math.degrees(math.atan2(ay, ax)))):
                rows.append(c), ls.append(label), scales.append(scale)
    rows.append(np.array([np.nan, 0.01])), ls.append(labels[0]), scales.append(1.0)
    j = judge_rows(domain, np.array(rows), ls, scales)
    assert j.ok.dtype == bool and len(j.ok) == len(rows)
    for i, (c, label, scale) in enumerate(zip(rows, ls, scales)):
        one = judge(domain, c, label, scale)
        assert j.ok[i] == one.ok, i
        assert (np.isnan(j.angle_deg[i]) if one.angle_deg is None else j.angle_deg[i] == one.angle_deg), i
        assert j.along[i] == one.along or (math.isnan(one.along) and np.isnan(j.along[i])), i
        assert j.least[i] == one.least, i
