"""Texts as agents write them, read into structured asks: every expected change is worked out by hand
(1 in = 2.54 cm, a diagonal's length over √2 per axis, a correction reverses), never by the reader."""

import math

import pytest

from nudge.domains import NAV2D, REACHER
from nudge.errors import InvalidInput
from nudge.text.quantities import prepare

from tests.support.reading import EveryWordKnown, reading

D = 1 / math.sqrt(2)


def read(domain, text):
    return reading(domain, text, EveryWordKnown()).ask


SIZED_REACHER = [
    ("move 3 cm to the left", (-3, 0)),
    ("go 10 mm down", (0, -1)),
    ("lower by 2cm please", (0, -2)),
    ("Move the end-effector 2cm in the +x direction.", (2, 0)),
    ("0.03 m up", (0, 3)),
    ("about an inch right", (2.54, 0)),
    ("half a centimetre higher", (0, 0.5)),
    ("one and a half cm left", (-1.5, 0)),
    ("1 cm too far right", (-1, 0)),
    ("move 2 cm up and to the left", (-2 * D, 2 * D)),
    ("2 cm up and 1 cm left", (-1, 2)),
    ("3 cm left and slightly up", (-3, 2.5)),
    ("move up 4 cm and left", (-5, 4)),
    ("increase the y coordinate by 2 cm", (0, 2)),
    ("the x coordinate should be 1 cm larger", (1, 0)),
    ("dx=+2cm dy=0", (2, 0)),
    ('{"dx_cm": -1.0, "dy_cm": 2.5}', (-1, 2.5)),
    ("displacement (cm): [1.2, -0.4]", (1.2, -0.4)),
    ("higher, by 2 cm", (0, 2)),
    ("more or less 2 cm up", (0, 2)),
    ("stopped 2 cm short on the right", (2, 0)),
    ("Suggestion: relocate the end point 3 cm in the negative y direction while keeping x unchanged.", (0, -3)),
    ("move toward negative x and positive y, 2 cm each", (-2, 2)),
    ("raise it 1 dm", (0, 10)),
    ("offset_to_target_cm: x=-2.5 y=1.0", (-2.5, 1)),
    ("2-3 cm to the right", (2.5, 0)),
    ("three quarters of a centimetre higher", (0, 0.75)),
    ("fingertip finished 1 cm above and 2 cm right of the goal", (-2, -1)),
    ("Observation: fingertip ended at (2.0, 6.0) cm, target at (4.0, 3.0) cm. Requested correction: +2 cm in x and -3 cm "
     "in y.", (2, -3)),
    ("On attempt 3 the fingertip stopped 1.5 cm below the target; could you raise the end point by 1.5 cm, please?",
     (0, 1.5)),
]


@pytest.mark.parametrize("text,change", SIZED_REACHER)
def test_sized_reacher_asks_read_in_centimetres(text, change):
    a = read(REACHER, text)
    assert a.sized, text
    assert (a.dx, a.dy) == pytest.approx(change, abs=1e-9), text


UNSIZED_REACHER = [
    ("reach higher", (0, 1), 1.0),
    ("I'd like the fingertip to end up further right", (1, 0), 1.0),
    ("towards the upper left", (-1, 1), 1.0),
    ("toward the bottom-right corner", (1, -1), 1.0),
    ("don't go so far left", (1, 0), 0.5),
    ("you went too high", (0, -1), 1.0),
    ("not far enough up", (0, 1), 1.0),
    ("reach higher, but only a tiny bit", (0, 1), 0.5),
    ("slightly up and to the right", (1, 1), 0.5),
    ("up and to the left, a bit", (-1, 1), 0.5),
    ("move right 2 steps", (1, 0), 2.0),
]


@pytest.mark.parametrize("text,signs,steps", UNSIZED_REACHER)
def test_unsized_reacher_asks_keep_one_step_at_lambda(text, signs, steps):
    a = read(REACHER, text)
    assert not a.sized and a.signs() == signs and a.steps == steps, text
    # the nominal step is the data's 5 cm along the direction, times λ
    assert a.length == pytest.approx(5.0 * steps), text


NAV2D_ASKS = [
    ("end up 3 cells to the right", (3, 0)),
    ("move -3 right", (-3, 0)),
    ("shift the end position by +3 in x and -1 in y", (3, -1)),
    ("shift by (2, -1) cells", (2, -1)),
    ("move 3 in x", (3, 0)),
    ("x+2, y-1", (2, -1)),
    ("1 down 3 left", (-3, -1)),
    ("move right by 2 and up a bit", (2, 1)),
    ("(dx, dy) = (4, 0)", (4, 0)),
    ('<move dx="7" dy="0"/>', (7, 0)),
    ("The agent ended 5 cells left of the goal and 2 cells above it. Please move it 5 cells right and 2 cells down.",
     (5, -2)),
    ("Step 1: check the final cell. Step 2: it is too far left by 3. Step 3: correct it.", (3, 0)),
    ("diagonally up and left, 4 each way", (-4, 4)),
]


@pytest.mark.parametrize("text,cells", NAV2D_ASKS)
def test_nav2d_asks_read_in_whole_cells(text, cells):
    a = read(NAV2D, text)
    assert a.sized and (a.dx, a.dy) == cells, text


REFUSED = [
    (REACHER, "rotate the elbow clockwise", "joints"),
    (REACHER, "go faster", "speed"),
    (REACHER, "hold the final position longer", "timing"),
    (REACHER, "move 3 left", "has no unit"),
    (REACHER, "move 80 cm right", "42 cm across"),
    (REACHER, "you overshot", "which way"),
    (REACHER, "more of the same", "earlier feedback"),
    (REACHER, "más arriba", "English"),
    (NAV2D, "go 2.5 cells up", "whole cells"),
    (NAV2D, "move 3 cm left", "whole cells"),
    (NAV2D, "nach links bitte", "English"),
    (REACHER, "2 cm right and up", "ambiguous"),
    (REACHER, "reach the target in under a second", "timing"),
    (NAV2D, "stay away from the top", "not to do"),
    (REACHER, "avoid ending to the right of the target", "not to do"),
]


@pytest.mark.parametrize("domain,text,needle", REFUSED, ids=[t for _, t, _ in REFUSED])
def test_what_cannot_be_carried_out_is_refused_saying_why(domain, text, needle):
    with pytest.raises(InvalidInput, match=needle):
        read(domain, text)


def test_refusals_quote_the_callers_own_characters():
    with pytest.raises(InvalidInput) as e:
        read(REACHER, "más arriba")
    assert "'más arriba'" in str(e.value)


def test_messages_name_the_quantity_as_written_not_the_rules_tokens():
    with pytest.raises(InvalidInput) as e:
        read(NAV2D, "move 3.7 right")
    assert "3.7" in str(e.value) and "qty" not in str(e.value)


def test_inch_is_a_unit_only_where_in_is_no_preposition():
    assert prepare("move 2 in to the right").quantities[0].value == pytest.approx(5.08)
    assert prepare("move +3 in x").quantities[0].unit == ""


def test_the_grammar_is_not_asked_once_a_quantity_was_taken_out():
    assert prepare("go 10 mm down").changed and not prepare("reach higher").changed
