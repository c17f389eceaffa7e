"""Reading a turn against the turns before it: each kind's change computed by hand from the last turn's
own change, never by the reader; the plain texts are read by a table written here, not by the service."""

from __future__ import annotations

import numpy as np
import pytest

from nudge.asks import Ask
from nudge.conversation import Conversation, Turn
from nudge.errors import InvalidInput
from nudge.text.turns import Units, read_turn, with_unit

CM, CELLS = Units("cm", whole=False), Units("cells", whole=True)
PLAIN = {"move left": Ask(-5.0, 0.0, sized=False), "left": Ask(-5.0, 0.0, sized=False),
         "up": Ask(0.0, 5.0, sized=False), "move 2 cm up": Ask(0.0, 2.0, sized=True),
         "3 cm down": Ask(0.0, -3.0, sized=True), "1 cm up": Ask(0.0, 1.0, sized=True),
         "now up": Ask(0.0, 5.0, sized=False), "move 3 down": Ask(0.0, -3.0, sized=True),
         "down": Ask(0.0, -1.0, sized=False), "a bit left": Ask(-2.5, 0.0, sized=False, steps=0.5),
         "a bit more to the left": Ask(-2.5, 0.0, sized=False, steps=0.5)}


def read_plain(text: str) -> Ask:
    return PLAIN[text]


def history(*asks: Ask, started_from: tuple[int, ...] | None = None) -> Conversation:
    """A conversation whose turns asked ``asks`` (behaviours are placeholders: the reader never reads them)."""
    x = np.zeros((3, 2), np.float32)
    froms = started_from or tuple(range(len(asks)))
    return Conversation(x, tuple(Turn("reacher", "", a, a, x, started_from=k) for a, k in zip(asks, froms)))


def change(plan) -> tuple[float, float, bool]:
    return (round(plan.ask.dx, 9) + 0.0, round(plan.ask.dy, 9) + 0.0, plan.ask.sized)


LEFT3 = Ask(-3.0, 0.0, sized=True)


@pytest.mark.parametrize("text, expected", [
    ("again", (-3.0, 0.0, True)), ("once more", (-3.0, 0.0, True)), ("do it again", (-3.0, 0.0, True)),
    ("more", (-3.0, 0.0, True)), ("a bit more", (-1.5, 0.0, True)), ("slightly more", (-1.5, 0.0, True)),
    ("much more", (-6.0, 0.0, True)), ("2 cm more", (-2.0, 0.0, True)), ("20 mm more", (-2.0, 0.0, True)),
    ("twice more", (-6.0, 0.0, True)),
    ("less", (1.5, 0.0, True)), ("too far", (1.5, 0.0, True)), ("a bit less", (0.75, 0.0, True)),
    ("back a little", (0.75, 0.0, True)), ("way too far", (2.25, 0.0, True)), ("1 cm less", (1.0, 0.0, True)),
    ("too far, back a little", (0.75, 0.0, True)),  # one correction, at the size named
    ("perfect, a bit more", (-1.5, 0.0, True)),
])
def test_more_and_less_scale_the_last_change(text, expected):
    plan = read_turn(text, history(LEFT3), CM, read_plain)
    assert plan.base == 1 and change(plan) == expected and plan.refers_to == (1,)
    assert plan.kind == ("less" if expected[0] > 0 else "more")


def test_a_quantity_goes_along_the_last_change_on_a_diagonal():
    # 3-4-5: 1 cm more along (3, 4) is (0.6, 0.8)
    plan = read_turn("1 cm more", history(Ask(3.0, 4.0, sized=True)), CM, read_plain)
    assert change(plan) == (0.6, 0.8, True)


def test_an_unsized_last_change_scales_in_steps():
    plan = read_turn("a bit more", history(Ask(0.0, 5.0, sized=False, steps=1.0)), CM, read_plain)
    assert (plan.ask.dx, plan.ask.dy, plan.ask.sized, plan.ask.steps) == (0.0, 2.5, False, 0.5)


def test_more_sums_with_a_plain_clause_at_its_size():
    plan = read_turn("a bit more, and 1 cm up", history(LEFT3), CM, read_plain)
    assert change(plan) == (-1.5, 1.0, True)


@pytest.mark.parametrize("text, cells", [
    ("again", (3, 0)), ("2 more", (2, 0)), ("one less", (-1, 0)), ("less", (-2, 0)),  # 1.5 rounds up to 2
    ("a bit less", (-1, 0)),  # 0.75 rounds to 1 (at least one cell)
])
def test_grid_changes_are_whole_cells(text, cells):
    plan = read_turn(text, history(Ask(3.0, 0.0, sized=True)), CELLS, read_plain)
    assert (plan.ask.dx, plan.ask.dy) == cells and plan.ask.sized


def test_grid_quantities_apply_on_each_axis_the_last_change_moved():
    plan = read_turn("2 more", history(Ask(3.0, -1.0, sized=True)), CELLS, read_plain)
    assert (plan.ask.dx, plan.ask.dy) == (2.0, -2.0)


def test_undo_returns_to_the_behaviour_before_the_last_turn():
    conv = history(LEFT3, Ask(0.0, 2.0, sized=True))
    plan = read_turn("undo that", conv, CM, read_plain)
    assert (plan.kind, plan.base, plan.ask, plan.refers_to) == ("undo", 1, None, (2,)) and plan.returns
    plan = read_turn("undo the last two", conv, CM, read_plain)
    assert (plan.base, plan.refers_to) == (0, (1, 2))
    assert "undoes turns 1" in plan.read_as and "back to the start" in plan.read_as


def test_undo_of_an_earlier_turn_takes_its_change_back_from_here():
    conv = history(LEFT3, Ask(0.0, 2.0, sized=True))
    plan = read_turn("undo turn 1", conv, CM, read_plain)
    assert (plan.kind, plan.base, change(plan), plan.refers_to) == ("undo", 2, (3.0, 0.0, True), (1,))


@pytest.mark.parametrize("text", ["back to the start", "to the original", "start over", "reset"])
def test_restart_returns_to_the_start(text):
    plan = read_turn(text, history(LEFT3, LEFT3), CM, read_plain)
    assert (plan.kind, plan.base, plan.ask, plan.refers_to) == ("restart", 0, None, (1, 2))


def test_a_replacement_starts_where_the_replaced_turn_started_and_keeps_its_size():
    # turn 2 replaced turn 1, so it started from the start: replacing turn 2 starts there too
    conv = history(LEFT3, Ask(0.0, 3.0, sized=True), started_from=(0, 0))
    plan = read_turn("no, I meant left", conv, CM, read_plain)
    assert (plan.kind, plan.base, change(plan), plan.refers_to) == ("replace", 0, (-3.0, 0.0, True), (2,))
    plan = read_turn("the other way", conv, CM, read_plain)
    assert (plan.base, change(plan)) == (0, (0.0, -3.0, True))
    plan = read_turn("I meant 2 cm up", history(LEFT3), CM, lambda t: PLAIN["move 2 cm up" if "2" in t else t])
    assert change(plan) == (0.0, 2.0, True)


def test_a_replacement_on_a_diagonal_keeps_the_length():
    plan = read_turn("no, up", history(Ask(3.0, 4.0, sized=True)), CM, read_plain)
    assert change(plan) == (0.0, 5.0, True)


def test_a_grid_replacement_keeps_the_largest_count():
    plan = read_turn("no, I meant down", history(Ask(3.0, 2.0, sized=True)), CELLS, read_plain)
    assert (plan.ask.dx, plan.ask.dy) == (0.0, -3.0)


def test_sized_words_in_a_replacement_stand():
    plan = read_turn("no, a bit left", history(Ask(0.0, 3.0, sized=True)), CM, read_plain)
    assert (plan.ask.dx, plan.ask.sized, plan.ask.steps) == (-2.5, False, 0.5)


def test_plain_text_is_a_new_change_read_as_any_feedback():
    plan = read_turn("and 3 down", history(LEFT3), CM, read_plain)
    assert (plan.kind, plan.base, plan.plain) == ("new", 1, "and 3 cm down")  # the bare number takes the unit
    plan = read_turn("perfect, now up", history(LEFT3), CM, read_plain)
    assert plan.plain == "up"  # courtesy and "now" set aside


def test_an_acknowledgement_alone_is_no_change():
    plan = read_turn("perfect!", history(LEFT3), CM, read_plain)
    assert (plan.ask.dx, plan.ask.dy, plan.ask.sized) == (0.0, 0.0, True)


@pytest.mark.parametrize("text", ["undo", "a bit more", "again", "too far", "back to the start", "the other way",
                                  "no, I meant left"])
def test_a_reference_with_no_history_is_refused(text):
    with pytest.raises(InvalidInput, match="first|earlier turn"):
        read_turn(text, history(), CM, read_plain)


def test_a_reference_to_a_change_of_nothing_is_refused():
    with pytest.raises(InvalidInput, match="no change"):
        read_turn("more", history(Ask(0.0, 0.0, sized=True)), CM, read_plain)


def test_undoing_more_turns_than_there_are_is_refused():
    with pytest.raises(InvalidInput, match="has 1"):
        read_turn("undo the last two", history(LEFT3), CM, read_plain)


def test_a_clause_naming_its_own_direction_is_plain():
    # "a bit more to the left" says where to go: read as feedback, not as the last change
    plan = read_turn("a bit more to the left", history(Ask(0.0, 3.0, sized=True)), CM, read_plain)
    assert plan.plain == "a bit more to the left"


@pytest.mark.parametrize("text, expected", [
    ("3 down", "3 cm down"), ("move 2.5 up", "move 2.5 cm up"), ("move 3 cm left", "move 3 cm left"),
    ("two to the right", "two cm to the right"), ("2in up", "2in up"),
])
def test_bare_numbers_take_the_display_unit(text, expected):
    assert with_unit(text, CM) == expected
    assert with_unit(text, CELLS) == text
