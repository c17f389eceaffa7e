"""How the reader's rules read the sizes in a feedback text (nudge.text.rules, through nudge.text.reader.Reader):
a distance with its unit, feedback steps, grid cells and counts ("a couple of", "a bit more than 5"); a size
written in a clause of its own given to the clause it speaks of ("higher, by 2 cm", "up and left, 2 cm each");
size words before or after the direction words sizing the bare directions beside them; and the refusals of
sizes the domain cannot carry out, each saying why in the caller's own words. Every expectation is worked out
by hand from the English: one unsized reacher feedback step is 5 cm, "a bit" is λ 0.5, "a lot" λ 2, and a nav2d
move counts whole cells. Read without a sentence encoder: the rules alone decide these."""

from __future__ import annotations

import math

import pytest

from nudge.domains import NAV2D, REACHER
from nudge.feedback import Move

from tests.support.reading import ask, reading, refusal

STEP_CM = 5.0
"""One unsized reacher feedback step, in cm."""
HALF_DIAGONAL = STEP_CM / 2 / math.sqrt(2)
"""Each axis's share of half a step (λ 0.5) along a diagonal, in cm."""

# --- sizes the domain cannot carry out: refused, saying why ---------------------------------------------------

@pytest.mark.parametrize("domain, text, message", [
    (REACHER, "go 2 cm left 3 cm",
     "one clause names 2 sizes (2 cm and 3 cm); one per direction, e.g. '2 cm left and 1 cm up'"),
    (NAV2D, "move 2 cm left",
     "'2 cm' is a length, but this domain moves in whole cells: say cells, e.g. 'move 3 right'"),
    (REACHER, "3 cells left",
     "'3 cells' counts cells, but this domain reads distances with a unit (cm, mm, m, inches), e.g. 'move 3 cm to "
     "the left'"),
    (REACHER, "2 units left",
     "'2 units' has no unit: this domain reads distances with a unit (cm, mm, m, inches: 'move 3 cm to the left') "
     "or in feedback steps ('2 steps left')"),
    (REACHER, "2.5 left",
     "'2.5' has no unit: this domain reads distances with a unit (cm, mm, m, inches: 'move 3 cm to the left') "
     "or in feedback steps ('2 steps left')"),
    (NAV2D, "right 3 4", "clause 'right 3 4' names 2 numbers; one per direction, e.g. 'move 7 right and 3 down'"),
])
def test_a_size_the_domain_cannot_carry_out_is_refused_saying_why(domain, text, message):
    assert refusal(domain, text) == message


@pytest.mark.parametrize("text, message", [
    # words that look like the reader's own quantity tokens, with no quantity behind them: refused, never a crash
    ("qtya left", "cannot read 'qtya'"),
    ("move qtyb left", "cannot read 'qtyb'"),
    # beside a real distance, the second "size" is named by what the caller wrote
    ("move 2 cm left qtyb", "one clause names 2 sizes (2 cm); one per direction, e.g. '2 cm left and 1 cm up'"),
])
def test_a_word_spelt_like_a_quantity_token_is_refused(text, message):
    assert refusal(REACHER, text) == message


@pytest.mark.parametrize("text, message", [
    ("by 2 cm", "the size in 'by 2 cm' is not followed by a direction; try 'move 7 right and 3 down' or "
                "'move 2 cm to the left'"),
    ("a bit", "'a bit' names no direction; try for example 'reach higher' or 'move a bit to the left'"),
])
def test_a_size_alone_is_refused_for_want_of_a_direction(text, message):
    assert refusal(REACHER, text) == message


def test_a_distance_given_to_a_clause_with_its_own_is_refused():
    # "by 3 cm" has no direction of its own, and "move 2 cm up" is sized already: nothing to give it to
    assert refusal(REACHER, "move 2 cm up, by 3 cm") == (
        "the size in 'by 3 cm' is not followed by a direction; try 'move 7 right and 3 down' or "
        "'move 2 cm to the left'")


# --- counts on the grid --------------------------------------------------------------------------------------

def test_a_relative_count_says_how_it_was_counted():
    r = reading(NAV2D, "a bit more than 5 right")
    assert (r.ask.dx, r.ask.dy, r.ask.sized) == (6.0, 0.0, True)
    assert "'a bit more than' 5 -> 6" in r.notes


def test_a_count_made_zero_asks_no_cell():
    # "a bit less than 1" is 1 - 1 = 0 cells: nothing to the right, never rounded up to a cell
    r = reading(NAV2D, "a bit less than 1 right")
    assert [c.moves for c in r.clauses] == [(Move("right", 0),)]
    assert (r.ask.dx, r.ask.dy) == (0.0, 0.0)


# --- a size in a clause of its own sizes the clause it speaks of ---------------------------------------------

@pytest.mark.parametrize("domain, text, want", [
    (REACHER, "higher, by -2 cm", (0.0, -2.0)),  # a negative size reverses the direction
    (REACHER, "up and left, -2 cm each", (2.0, -2.0)),
    (NAV2D, "higher, by 2", (0.0, 2.0)),
    (NAV2D, "up and left, -4 each way", (4.0, -4.0)),
    # the size goes to the clause beside it, and the next size to the clause beside that one
    (REACHER, "higher, by 2 cm, and left, by 1 cm", (-1.0, 2.0)),
    # first, the size goes to the clause after it, not the last one: "a bit to the left" is half a 5 cm step
    (REACHER, "by 2 cm, higher, and then a bit to the left", (-2.5, 2.0)),
    # a trailing size word beside distances named each way leaves the distances as they are
    (REACHER, "up and left 1 cm each, just slightly", (-1.0, 1.0)),
    (REACHER, "up and left, 1 cm each, just slightly", (-1.0, 1.0)),
])
def test_a_size_of_its_own_sizes_the_clause_it_speaks_of(domain, text, want):
    assert ask(domain, text) == (*want, True)


@pytest.mark.parametrize("domain, text, want", [
    # "each" gives the size to every direction it speaks of, whether it comes before or after them
    (REACHER, "2 cm each, up and left", (-2.0, 2.0)),
    (NAV2D, "2 each, up and left", (-2.0, 2.0)),
    (REACHER, "2 cm up and to the left each", (-2.0, 2.0)),
    (REACHER, "2 cm up and left each", (-2.0, 2.0)),
    (REACHER, "2 cm each up and left", (-2.0, 2.0)),
    (NAV2D, "3 up and right each", (3.0, 3.0)),
    (NAV2D, "3 each up and right", (3.0, 3.0)),
    (REACHER, "-2 cm each, up and left", (2.0, -2.0)),  # a negative size reverses each direction
])
def test_a_size_said_each_sizes_every_direction_before_or_after_it(domain, text, want):
    assert ask(domain, text) == (*want, True)
    assert reading(domain, text).notes == ()  # not a diagonal's length, no direction left unsized


def test_without_each_a_leading_distance_up_and_left_is_the_diagonal():
    r = reading(REACHER, "2 cm up and to the left")
    assert math.isclose(r.ask.dx, -math.sqrt(2)) and math.isclose(r.ask.dy, math.sqrt(2)) and r.ask.sized
    assert r.notes == ("2 is the length of the diagonal move",)


@pytest.mark.parametrize("text", ["a bit, up and left", "up and left, a bit"])
def test_size_words_of_their_own_size_every_bare_direction_beside_them(text):
    # half a step (λ 0.5) along the up-and-left diagonal: 2.5 cm in all, 2.5/√2 cm on each axis
    r = reading(REACHER, text)
    assert [c.lam for c in r.clauses] == [0.5, 0.5] and r.ask.steps == 0.5 and not r.ask.sized
    assert math.isclose(r.ask.dx, -2.5 / math.sqrt(2)) and math.isclose(r.ask.dy, 2.5 / math.sqrt(2))


def test_a_count_made_negative_is_no_cell_and_its_note_says_zero():
    r = reading(NAV2D, "almost 0 right")
    assert [c.moves for c in r.clauses] == [(Move("right", 0),)] and (r.ask.dx, r.ask.dy) == (0.0, 0.0)
    assert r.notes == ("'almost' 0 -> 0",)


@pytest.mark.parametrize("text", ["higher, by 2 steps", "up and left, 2 steps each"])
def test_steps_given_to_the_clauses_are_their_lambda(text):
    r = reading(REACHER, text)
    assert {c.lam for c in r.clauses} == {2.0} and r.ask.steps == 2.0 and not r.ask.sized


@pytest.mark.parametrize("text", ["up and left 2 steps each", "2 steps up and left each", "2 steps each, up and left"])
def test_steps_each_size_both_directions_as_one_diagonal_label(text):
    # λ 2 on the up-and-left label: two 5 cm steps along the diagonal, 10/√2 cm on each axis
    r = reading(REACHER, text)
    assert [c.lam for c in r.clauses] == [2.0, 2.0]
    assert math.isclose(r.ask.dx, -10 / math.sqrt(2)) and math.isclose(r.ask.dy, 10 / math.sqrt(2))
    assert (r.ask.sized, r.ask.steps) == (False, 2.0)


# --- size words in a clause of their own ----------------------------------------------------------------------

def test_trailing_size_words_size_the_clause_before_and_are_listed():
    r = reading(REACHER, "higher, a bit")
    assert (r.ask.dx, r.ask.dy, r.ask.steps) == (0.0, 2.5, 0.5) and r.size_words == ("a bit",)


@pytest.mark.parametrize("text, want", [
    # after a clause with a distance, "a bit" sizes the unsized clause just before it: half a 5 cm step left
    ("move up 2 cm, then left, a bit", (-2.5, 2.0, True)),
    # first, size words size the clause after them
    ("a bit: higher, and 2 cm left", (-2.0, 2.5, True)),
    # "just a bit" sizes the correction before it: half a step right
    ("you went too far left, just a bit", (2.5, 0.0, False)),
])
def test_size_words_alone_size_the_clause_beside_them(text, want):
    assert ask(REACHER, text) == want


@pytest.mark.parametrize("text, lam", [
    ("much further left, even more", 2.0),  # "even more" (plain) keeps "much further" (large)
    ("less to the right, by a lot", 2.0),  # "a lot" sizes the correction; "less" only reverses it
])
def test_size_words_alone_keep_the_strongest_size_the_clause_named(text, lam):
    r = reading(REACHER, text)
    assert [c.moves for c in r.clauses] == [(Move("left", None),)] and [c.lam for c in r.clauses] == [lam]


def test_size_words_in_commentary_on_the_error_size_no_move():
    r = reading(REACHER, "Given the small error, move up.")
    assert (r.ask.dx, r.ask.dy, r.ask.sized) == (0.0, STEP_CM, False)
    assert [c.lam for c in r.clauses] == [1.0]
    assert "'given the small error' names no direction: passed over" in r.notes


# --- size words before or after the direction words --------------------------------------------------------

@pytest.mark.parametrize("text, size_words", [
    ("slightly up and to the right", ("slightly",)),
    ("up and to the right by a small amount", ("a small amount",)),
])
def test_size_words_before_or_after_are_every_bare_clauses_own(text, size_words):
    r = reading(REACHER, text)
    assert [c.clause.size_words for c in r.clauses] == [size_words, size_words]
    assert math.isclose(r.ask.dx, HALF_DIAGONAL) and math.isclose(r.ask.dy, HALF_DIAGONAL)


@pytest.mark.parametrize("text, want", [
    # the size words of a clause with its own distance ("2 cm a bit more") size that clause only
    ("move up, then left 2 cm a bit more", (-2.0, STEP_CM, True)),
    # a correction's size ("not so far" is small) stays with the correction: "higher" is a whole step
    ("higher, and left not so far", (2.5, STEP_CM, False)),
])
def test_a_clause_with_its_own_size_sizes_no_clause_before(text, want):
    assert ask(REACHER, text) == want


def test_trailing_size_words_size_the_clauses_before_not_after():
    # "by a small amount" sizes both "up"s (half a step up); "move left" after it is a whole step
    r = reading(REACHER, "Move up. Move up by a small amount. Then move left.")
    assert [c.lam for c in r.clauses] == [0.5, 0.5, 1.0]
    assert (r.ask.dx, r.ask.dy, r.ask.sized) == (-STEP_CM, 2.5, False)


def test_trailing_size_words_size_every_bare_clause_before():
    # "by a small amount" sizes "move left" and "up" alike; the second "left" then repeats the first
    r = reading(REACHER, "move left, then up, then left by a small amount")
    assert [c.lam for c in r.clauses] == [0.5, 0.5, 0.5]
    assert "'left by a small amount' repeats a direction already read" in r.notes
    assert math.isclose(r.ask.dx, -HALF_DIAGONAL) and math.isclose(r.ask.dy, HALF_DIAGONAL)
