"""The reader's small rules, each expectation worked out by hand from the English: how a text is cut into
words (curly and straight apostrophes, "don't" -> "do not") and into clauses, the edit distance behind the
typo rule and the cheap letter-count test that spares it for words out of reach, the lexicon reading a
direction word said twice ("higher up") and refusing both ways of an axis in either order, a clause naming
both axes, and how clauses combine into the ask: a zero count, a correction beside a bare direction, a
distance with a bare direction, a trailing size beside a judgement, feedback steps or a count repeating a
direction. Read without a sentence encoder: the rules alone decide these."""

from __future__ import annotations

import pytest

from nudge.asks import Ask
from nudge.domains import REACHER
from nudge.errors import InvalidInput
from nudge.feedback import Move
from nudge.text import rules
from nudge.text.rules import clauses_of, correct_typos, edit_distance, lexicon_direction, parse_clause, read_text, words

from tests.support.reading import reading as rules_reading, refusal as rules_refusal

STEP_CM = 5.0
"""One unsized reacher feedback step, in cm (its nominal size)."""


def never(phrase):
    raise AssertionError(f"the encoder was asked to read {phrase!r}")


def reading(text):
    return rules_reading(REACHER, text)


def refusal(text) -> str:
    return rules_refusal(REACHER, text)


# --- words and clauses ---------------------------------------------------------------------------------


@pytest.mark.parametrize("text, want", [
    # lower case; "n't" -> " not"; "2cm" is a number then a word
    ("Don't go LEFT, 2cm!", ["do", "not", "go", "left", "2", "cm"]),
    # a typographic apostrophe (U+2019) is read as the straight one
    ("Don\u2019t go left", ["do", "not", "go", "left"]),
    ("it\u2019s TOO high", ["it", "s", "too", "high"]),
])
def test_words_are_lower_case_and_dont_is_do_not(text, want):
    assert words(text) == want


def test_clauses_read_a_typographic_apostrophe_like_the_straight_one():
    # split at "," and at "then"; the blank between the two breaks is no clause
    assert clauses_of("Don\u2019t go left, then up") == ["do not go left", "up"]


def test_a_text_of_punctuation_only_is_refused_saying_it_has_no_words():
    with pytest.raises(InvalidInput) as e:
        clauses_of("?!")
    assert str(e.value) == "feedback '?!' has no words; try for example 'reach higher'"


# --- the typo rule ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("a, b, want", [
    ("left", "lfet", 1),  # one adjacent swap
    ("right", "rigth", 1),
    ("left", "left", 0),
    # words of different lengths: no fewer edits than the difference; "up" stands inside each longer word,
    # so that many insertions or deletions do it (a letter pair that only looks swapped saves nothing)
    ("up", "xupp", 2),
    ("upupp", "up", 3),
    ("ababb", "ab", 3),
    ("lfxt", "left", 2),  # two substitutions (or an insertion and a deletion)
])
def test_edit_distance_counts_insertions_deletions_substitutions_and_swaps(a, b, want):
    assert edit_distance(a, b) == want


def test_the_letter_count_test_spares_the_distance_for_words_out_of_reach(monkeypatch):
    # one edit from 4 letters: a candidate must be within one letter of the word's length, and the letters
    # they do not share (counted both ways) at most 2; only those cost an edit distance
    computed = []

    def counted(a, b):
        computed.append((a, b))
        return edit_distance(a, b)

    monkeypatch.setattr(rules, "edit_distance", counted)
    known = frozenset({"left", "right", "lefts"})
    out, notes = correct_typos(["lfet", "lfxy", "lfxt"], lambda t: False, known)
    # lfet: left (no letter differs) and lefts (s) are in reach; right (l f e / r i g h) is not
    # lfxy: left (x y / e t: 4), right (l f x y / r i g h t: 9), lefts (x y / e t s: 5): none
    # lfxt: left (x / e: 2) is; right (l f x / r i g h: 7), lefts (x / e s: 3) are not
    assert sorted(computed) == [("lfet", "left"), ("lfet", "lefts"), ("lfxt", "left")]
    # lfet is one swap from left, two edits from lefts; lfxt is two edits from left, past its one
    assert (out, notes) == (["left", "lfxy", "lfxt"], ["'lfet' read as 'left'"])


# --- the lexicon -----------------------------------------------------------------------------------------


@pytest.mark.parametrize("phrase, want", [
    ("higher up", (0, 1)),
    ("lower down", (0, -1)),
    ("rightward to the right", (1, 0)),
    ("leftward to the left", (-1, 0)),
])
def test_a_direction_word_said_twice_is_one_direction(phrase, want):
    assert lexicon_direction(phrase) == (want, "grammar")


@pytest.mark.parametrize("phrase, message", [
    ("to the right and left", "'to the right and left' names both left and right; say one"),
    ("lower and higher", "'lower and higher' names both up and down; say one"),
])
def test_both_ways_of_an_axis_are_refused_in_either_order(phrase, message):
    with pytest.raises(InvalidInput) as e:
        lexicon_direction(phrase)
    assert str(e.value) == message


def test_a_clause_naming_both_axes_is_refused():
    # the axis tokens the quantity reader writes for "x" and "y"
    with pytest.raises(InvalidInput) as e:
        parse_clause("shift xaxis yaxis", sized=False)
    assert str(e.value) == "one clause names both x and y; give each its own, e.g. '+3 in x and -1 in y'"


# --- how clauses combine into the ask --------------------------------------------------------------------


def test_a_grid_count_of_zero_asks_no_change():
    # "a bit less than one" is 1 - 1 = 0 cells
    r = read_text("a bit less than one right", never, sized=True)
    assert r.moves == (Move("right", 0),)
    assert r.ask == Ask(0.0, 0.0, sized=True, steps=1.0)


def test_a_correction_with_a_distance_beside_a_bare_direction_is_two_moves_not_a_diagonal():
    # "2 cm too far up" asks 2 cm down; "to the left" one 5 cm step left
    r = reading("2 cm too far up, and to the left")
    assert (r.ask.dx, r.ask.dy, r.ask.sized) == (-STEP_CM, -2.0, True)
    assert "'to the left' names no distance: 5 (λ 1 of a 5 step)" in r.notes
    assert not any("diagonal" in n for n in r.notes)


def test_a_distance_up_with_a_bare_left_is_ambiguous():
    # only "2 cm up and to the left" says the diagonal in the grammar's own words
    assert refusal("2 cm up and left") == (
        "'2 cm up' with 'left' is ambiguous: did you mean 2 along the diagonal ('2 diagonally up and to the "
        "left'), or 2 up and one step left? Name each axis's size, e.g. '2 cm right and 1 cm up'")


def test_a_trailing_size_after_a_judgement_sizes_the_move_only():
    # "a bit" sizes "left"; the judgement of the height asks nothing and takes no size
    r = read_text("the height is good, left, a bit", never, sized=False)
    assert r.moves == (Move("left", None),)
    assert [(c.direction, c.clause.size_words, c.lam) for c in r.clauses] == [
        ((0, 0), (), 1.0), ((-1, 0), ("a bit",), 0.5)]


def test_a_size_in_steps_decides_a_repeated_direction_over_size_words():
    # "2 steps up" names a number of feedback steps: it replaces "a bit higher" (half a step); 2 x 5 cm
    a = reading("a bit higher, then 2 steps up").ask
    assert (a.dx, a.dy, a.sized, a.steps) == (0.0, 2 * STEP_CM, False, 2.0)


def test_a_count_decides_a_repeated_direction_over_a_bare_one():
    # "3 up" names the cells; the bare "up" before it adds nothing
    r = read_text("up, then 3 up", never, sized=True)
    assert r.moves == (Move("up", 3),)
    assert r.ask == Ask(0.0, 3.0, sized=True, steps=1.0)
