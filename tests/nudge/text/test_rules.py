"""The rules around the grammar (nudge.text.rules): clauses, size words, corrections, negation, numbers, and
the limits that bound a hostile text. Direction phrases the lexicon cannot read go to a stand-in here."""

import pytest

from nudge.text import sizes as mag
from nudge.errors import InvalidInput
from nudge.feedback import Move
from nudge.text.rules import MAX_CLAUSES, MAX_WORDS, PhraseReading, direction_name, read_text


def encoder_says(direction):
    calls = []

    def read(phrase):
        calls.append(phrase)
        return PhraseReading(direction, 0.9, "encoder")

    read.calls = calls
    return read


def never(phrase):
    raise AssertionError(f"the encoder was asked to read {phrase!r}")


def reacher(text, read=never):
    return read_text(text, read, sized=False)


@pytest.mark.parametrize("text, moves, lam", [
    ("move a bit to the left", [Move("left", None)], 0.5),
    ("slightly higher", [Move("up", None)], 0.5),
    ("a lot further down", [Move("down", None)], 2.0),
    ("much higher", [Move("up", None)], 2.0),
    ("more to the right", [Move("right", None)], 1.0),
    ("just a bit, really far left", [Move("left", None)], 0.5),  # a hedge wins over an intensifier
])
def test_size_words_set_lambda(text, moves, lam):
    r = reacher(text)
    assert list(r.moves) == moves and {c.lam for c in r.clauses} == {lam}


@pytest.mark.parametrize("text, direction, size", [
    ("less to the right", "left", mag.SMALL),
    ("not so high", "down", mag.SMALL),
    ("you went too high", "down", mag.PLAIN),
    ("too far to the left", "right", mag.PLAIN),
    ("overshot to the right", "left", mag.PLAIN),
    ("way too far to the right", "left", mag.LARGE),
])
def test_corrections_reverse_the_direction(text, direction, size):
    r = reacher(text)
    assert [m.direction for m in r.moves] == [direction] and r.clauses[0].clause.size == size
    assert r.clauses[0].clause.reversed and any("reverses" in n for n in r.notes)


def test_two_clauses_of_different_sizes():
    r = reacher("higher, and a bit to the left")
    assert [(c.direction, c.lam) for c in r.clauses] == [((0, 1), 1.0), ((-1, 0), 0.5)]
    assert {m.direction for m in r.moves} == {"up", "left"}


def test_the_encoder_reads_only_what_the_lexicon_cannot():
    read = encoder_says((0, 1))
    r = reacher("could you lift it a little", read)
    assert read.calls == ["could you lift it"] and r.path == "encoder" and r.clauses[0].lam == 0.5
    r = reacher("The fingertip should end higher.", never)  # the grammar's word among others
    assert [m.direction for m in r.moves] == ["up"] and r.path == "rules"


def test_typos_of_direction_words_are_read_by_the_rules():
    r = reacher("reach hihger please")
    assert [m.direction for m in r.moves] == ["up"] and r.path == "rules"


@pytest.mark.parametrize("text, needle", [
    ("the opposite way", "earlier feedback"),
    ("undo that", "earlier feedback"),
    ("left and right", "contradicts itself"),
    ("higher, and lower", "contradicts itself"),
    ("don't go left", "only says what not to do"),
    ("up\n\ndown", "names both up and down"),  # never handed to the encoder to pick one
    ("left\u200bright", "names both left and right"),
    ("stay, and move left", "both to stay and to move"),
    ("move 3 right", "has no unit"),
    ("", "empty"),
    ("word " * (MAX_WORDS + 1), f"at most {MAX_WORDS}"),
    (", ".join(["up"] * (MAX_CLAUSES + 1)), f"at most {MAX_CLAUSES}"),
])
def test_what_cannot_be_read_is_refused_saying_why(text, needle):
    with pytest.raises(InvalidInput, match=needle):
        reacher(text)


def test_negation_is_dropped_when_another_clause_says_where_to_go():
    r = reacher("not left, right")
    assert [m.direction for m in r.moves] == ["right"] and r.clauses[0].clause.negated


def test_a_repeated_direction_adds_nothing():
    r = reacher("The final position is too high; it should be lower.")
    assert [m.direction for m in r.moves] == ["down"]


@pytest.mark.parametrize("text, moves", [
    ("a bit more than 5 right", [Move("right", 6)]),
    ("a bit less than five right", [Move("right", 4)]),
    ("a lot more than 5 up", [Move("up", 10)]),
    ("move seven right and three down", [Move("right", 7), Move("down", 3)]),
    ("a couple of cells up", [Move("up", 2)]),
    ("a lot further left", [Move("left", mag.NAV2D_LARGE_CELLS)]),
    ("a bit to the left", [Move("left", 1)]),
])
def test_nav2d_numbers_and_sizes_are_cells(text, moves):
    assert list(read_text(text, never, sized=True).moves) == moves


def test_direction_names():
    assert direction_name((1, 1)) == "up and to the right" and direction_name((-1, 0)) == "left"
    assert direction_name((0, 0)) == "stay"
