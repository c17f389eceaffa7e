"""How one feedback text is read as a whole (nudge.text.rules.read_text and read_clause): which words of a
clause name its direction and which are passed over, when a clause is the lexicon's, the rules' or the
sentence encoder's to read, how an encoder-read clause beside a plainly worded one is taken as commentary,
how a clause that names a size takes over the direction an earlier clause already asked ("another" adding
to it), and the refusals of a clause that names no direction, each message in full.

Every expectation is read off the English by hand. The encoder is a stand-in: a table of what it reads
each phrase as, or a refusal of every phrase."""

from __future__ import annotations

import math

import pytest

from nudge.asks import Ask
from nudge.domains import NAV2D, REACHER
from nudge.errors import InvalidInput
from nudge.feedback import Move
from nudge.text.quantities import prepare
from nudge.text.rules import Doubtful, NotADirection, PhraseReading, read_text

from tests.support.reading import EveryWordKnown, reading as rules_only

D = 1 / math.sqrt(2)
"""Each axis's share of a unit step along a diagonal."""
STEP_CM = 5.0
"""One unsized reacher feedback step, in cm."""
LEFT, RIGHT, UP, DOWN = (Move(w, None) for w in ("left", "right", "up", "down"))
"""The reacher's moves (no cell counts)."""


def reading(domain, text):
    return rules_only(domain, text, EveryWordKnown())


def refusal(domain, text):
    with pytest.raises(InvalidInput) as e:
        reading(domain, text)
    return type(e.value), str(e.value)


def never(phrase):
    raise AssertionError(f"the encoder was asked to read {phrase!r}")


def encoder(table):
    """A sentence encoder that reads each phrase as the table says (a reading, or an error it raises)."""

    def read(phrase):
        said = table[phrase]
        if isinstance(said, Exception):
            raise said
        return said

    return read


def encoded(direction, confidence=0.9, similarity=0.9):
    return PhraseReading(direction, confidence, "encoder", similarity=similarity)


def rules_reading(text, *, domain=REACHER):
    """The rules' reading of a text, moves included, as the reader hands it to them (quantities taken out)."""
    p = prepare(text, point=domain.plane_point)
    return read_text(p.text, never, sized=domain.sized_moves, quantities=p.quantities,
                     step=STEP_CM if domain is REACHER else 1.0)


@pytest.mark.parametrize("domain, text, error, message", [
    (NAV2D, "move 3", InvalidInput,
     "the size in 'move 3' is not followed by a direction; try 'move 7 right and 3 down' or 'move 2 cm to the left'"),
    (REACHER, "you overshot", NotADirection,
     "'you overshot' says it went too far but not which way, and this call has no earlier feedback to refer to; say "
     "the direction, e.g. 'you went 1 cm too far right'"),
    (REACHER, "please", InvalidInput,
     "'please' names no direction; try for example 'reach higher' or 'move a bit to the left'"),
    (REACHER, "x 2 cm up right", InvalidInput, "'x 2 cm up right' names the x axis and a direction off it; say one"),
])
def test_a_clause_that_names_no_direction_is_refused_saying_what_to_write(domain, text, error, message):
    assert refusal(domain, text) == (error, message)


@pytest.mark.parametrize("text", ["go to the tower", "circle the tower"])
def test_a_real_word_near_a_direction_word_is_left_to_the_encoder(text):
    # "tower" is one letter from "lower", but a dictionary knows it: the encoder reads the clause
    r = read_text(text, encoder({text: encoded((1, 0))}), sized=False, is_word=lambda token: True)
    (c,) = r.clauses
    assert (c.direction, c.path, c.confidence, r.moves, r.path) == ((1, 0), "encoder", 0.9, (RIGHT,), "encoder")


def test_without_a_dictionary_a_word_near_a_direction_word_is_read_as_it():
    r = read_text("go to the tower", never, sized=False)
    assert (r.clauses[0].direction, r.clauses[0].path, r.moves) == ((0, -1), "rules", (DOWN,))


def test_a_stay_word_among_unknown_ones_is_left_to_the_encoder():
    r = read_text("still drifting", encoder({"still drifting": encoded((1, 0))}), sized=False)
    assert (r.clauses[0].direction, r.clauses[0].path, r.moves) == ((1, 0), "encoder", (RIGHT,))


def test_only_the_words_unlike_any_direction_word_are_passed_over():
    # "lift" is like "left" at a glance, but not close enough to be read as it: passed over
    (c,) = read_text("lift it higher", never, sized=False).clauses
    assert (c.direction, c.path, c.passed_over, c.moves) == ((0, 1), "rules", ("lift",), (UP,))


@pytest.mark.parametrize("text, passed_over", [
    ("x is still 2 cm short", ()),  # "still" says nothing about which way: the axis and the size do
    ("increase the zorp x coordinate by 2 cm", ("zorp",)),
])
def test_an_axis_with_a_size_is_the_direction_and_its_other_words_commentary(text, passed_over):
    r = reading(REACHER, text)
    (c,) = r.clauses
    assert (c.direction, c.moves, c.path, c.passed_over, c.confidence) == ((1, 0), (RIGHT,), "rules", passed_over, 1.0)
    assert (r.ask, r.path) == (Ask(2.0, 0.0, sized=True), "rules")


def test_a_clause_is_the_grammars_only_when_it_is_direction_words_alone():
    r = read_text("not left, right", never, sized=False)
    # "not left": a rule's reading (and no move); "right": the grammar's word alone
    assert [(c.direction, c.path, c.moves) for c in r.clauses] == [((-1, 0), "rules", ()),
                                                                     ((1, 0), "grammar", (RIGHT,))]
    (c,) = reading(NAV2D, "move 3 up").clauses  # a number of cells: the rules' reading
    assert (c.path, c.moves) == ("rules", (Move("up", 3),))
    # the text the grammar read keeps its path unless a clause needed a rule
    assert read_text("higher", never, sized=False, grammar_read=True).path == "grammar"
    assert read_text("a lot higher", never, sized=False, grammar_read=True).path == "rules"


def test_a_size_word_alone_asks_its_lambda_of_one_step():
    assert read_text("a bit higher", never, sized=False).ask == Ask(0.0, 0.5, sized=False, steps=0.5)


def test_encoder_readings_keep_their_confidence_and_similarity_and_multiply():
    read = encoder({"lift it": encoded((0, 1), 0.75, 0.9), "the banana drifts": encoded((-1, 0), 0.5, 0.5)})
    r = read_text("lift it, the banana drifts", read, sized=False)
    # with no clause the lexicon read, a loosely direction-like encoder reading still counts
    assert [(c.direction, c.confidence, c.similarity, c.path) for c in r.clauses] == [
        ((0, 1), 0.75, 0.9, "encoder"), ((-1, 0), 0.5, 0.5, "encoder")]
    assert (r.moves, r.confidence, r.path, r.notes) == ((UP, LEFT), 0.375, "encoder", ())


@pytest.mark.parametrize("phrase, similarity, kept", [
    ("the banana drifts", 0.5, False),
    ("the banana drifts", 0.65, True),  # at the threshold: a direction, not commentary
    ("lift it", 0.9, True),
])
def test_an_encoder_clause_beside_a_plain_direction_is_commentary_only_below_the_similarity_threshold(phrase,
                                                                                                     similarity, kept):
    r = read_text(f"move left, {phrase}", encoder({phrase: encoded((0, 1), 0.9, similarity)}), sized=False)
    if kept:
        assert [(c.direction, c.similarity) for c in r.clauses] == [((-1, 0), 1.0), ((0, 1), similarity)]
        assert (r.moves, r.confidence, r.path, r.notes) == ((LEFT, UP), 0.9, "encoder", ())
        assert (r.ask.dx, r.ask.dy) == pytest.approx((-D, D))
    else:
        assert [c.direction for c in r.clauses] == [(-1, 0)]
        assert (r.moves, r.confidence, r.path, r.notes, r.ask) == (
            (LEFT,), 1.0, "rules", (f"{phrase!r} reads as commentary beside the directions: passed over",),
            Ask(-1.0, 0.0, sized=False))


def test_a_doubtful_clause_beside_only_encoder_readings_refuses_the_text():
    read = encoder({"lift it": encoded((0, 1)), "the banana drifts": Doubtful("no direction stands out", 0.3)})
    with pytest.raises(Doubtful, match="^no direction stands out$"):
        read_text("lift it, the banana drifts", read, sized=False)


def test_every_clause_passed_over_is_named_with_why():
    read = encoder({"the banana drifts": Doubtful("no direction stands out", 0.3)})
    r = read_text("move left, you overshot, the banana drifts", read, sized=False)
    assert r.moves == (LEFT,)
    assert r.notes == ("'you overshot' names no direction: passed over",
                       "'the banana drifts' reads as commentary beside the directions: passed over")


def test_a_judgement_beside_a_diagonal_sets_only_itself_aside():
    r = read_text("the height is fine, move up and to the right", never, sized=False)
    assert (r.moves, r.notes) == ((UP, RIGHT), ("judged fine",))
    assert (r.ask.dx, r.ask.dy) == pytest.approx((D, D)) and (r.ask.sized, r.ask.steps) == (False, 1.0)


@pytest.mark.parametrize("text, moves, clause_moves, ask", [
    # "too far left" asks one step right; "move 1 cm right" names its size and takes the x axis over
    ("too far left, move 1 cm right", (RIGHT,), [(), (RIGHT,)], Ask(1.0, 0.0, sized=True)),
    # on y, beside a move on x that stays
    ("move left, it is too high, lower it by 2 cm", (LEFT, DOWN), [(LEFT,), (), (DOWN,)],
     Ask(-STEP_CM, -2.0, sized=True)),
])
def test_a_sized_clause_takes_its_axis_over_from_an_unsized_one(text, moves, clause_moves, ask):
    r = rules_reading(text)
    assert (r.moves, [c.moves for c in r.clauses], r.ask) == (moves, clause_moves, ask)


def test_a_size_for_one_axis_of_an_earlier_diagonal_is_refused_as_ambiguous():
    # "2 cm up" after "toward the upper left": is "left" then unsized, 2 cm too, or the diagonal's share?
    assert refusal(REACHER, "toward the upper left, then 2 cm up") == (InvalidInput, (
        "feedback 'toward the up left, then 2 cm up' is ambiguous: '2 cm up' sizes the up part of 'toward the up "
        "left', which also moves left. Name each axis's size, e.g. '2 cm right and 1 cm up', or the diagonal's "
        "length, e.g. '2 cm diagonally up and to the right'"))
    assert refusal(REACHER, "toward the upper right, then 2 cm right")[1].startswith(
        "feedback 'toward the up right, then 2 cm right' is ambiguous: '2 cm right' sizes the right part of "
        "'toward the up right', which also moves up.")


def test_a_sized_diagonal_after_the_same_unsized_one_replaces_it():
    # 2 cm along the up-left diagonal: √2 cm on each axis, and the unsized clause makes no move of its own
    r = rules_reading("toward the upper left, then 2 cm toward the upper left")
    assert [c.moves for c in r.clauses] == [(), (LEFT, UP)] and r.moves == (LEFT, UP) and r.notes == ()
    assert math.isclose(r.ask.dx, -math.sqrt(2)) and math.isclose(r.ask.dy, math.sqrt(2)) and r.ask.sized


@pytest.mark.parametrize("text, moves, ask", [
    ("2 cm right, then another 1 cm right", (RIGHT,), Ask(3.0, 0.0, sized=True)),
    ("move left, 2 cm up, then another 1 cm up", (LEFT, UP), Ask(-STEP_CM, 3.0, sized=True)),
    ("0 cm right, then another 2 cm right", (RIGHT,), Ask(2.0, 0.0, sized=True)),
    ("2 cm right, then another 0 cm right", (RIGHT,), Ask(2.0, 0.0, sized=True)),
])
def test_another_adds_its_distance_on_either_axis(text, moves, ask):
    r = rules_reading(text)
    # the first clause of that direction makes the move; the one saying "another" makes none of its own
    *_, first, another = r.clauses
    assert (r.moves, r.ask, first.moves, another.moves) == (moves, ask, moves[-1:], ())


@pytest.mark.parametrize("text, cells, dx", [("3 left, then another 2 left", 5, -5.0),
                                             ("0 left, then another 2 left", 2, -2.0),
                                             ("3 left, then another 0 left", 3, -3.0)])
def test_another_adds_its_cells(text, cells, dx):
    r = rules_reading(text, domain=NAV2D)
    assert (r.moves, r.ask) == ((Move("left", cells),), Ask(dx, 0.0, sized=True))


def test_diagonally_makes_the_distance_the_length_of_the_diagonal():
    r = reading(REACHER, "2 cm diagonally right and up")
    assert (r.ask.dx, r.ask.dy) == pytest.approx((2 * D, 2 * D)) and r.ask.sized
    assert r.notes == ("2 is the length of the diagonal move",)
