"""How the reader's rules combine clauses (nudge.text.rules.read_text), each expectation read off the English
by hand: a size given to the clauses it speaks of, a sized clause repeating an unsized one's direction
replacing it, contradictions refused naming each clause and the direction it asks on that axis, and the
directions' names in those messages; and the lexicon that reads a clause's direction words. Read without a
sentence encoder: the rules alone decide these."""

from __future__ import annotations

import math

import pytest

from nudge.domains import NAV2D, REACHER
from nudge.errors import InvalidInput
from nudge.feedback import Move
from nudge.text import sizes as mag
from nudge.text.reader import Reader
from nudge.text.rules import Clause, Doubtful, Unsure, direction_name, lexicon_direction

from tests.support.reading import ask, reading, refusal

STEP_CM = 5.0
"""One unsized reacher feedback step, in cm (its nominal size)."""

@pytest.mark.parametrize("d, name", [
    ((1, 0), "right"), ((-1, 0), "left"), ((0, 1), "up"), ((0, -1), "down"), ((0, 0), "stay"),
    ((1, 1), "up and to the right"), ((-1, 1), "up and to the left"), ((1, -1), "down and to the right"),
    ((-1, -1), "down and to the left")])
def test_every_direction_has_its_name(d, name):
    assert direction_name(d) == name


@pytest.mark.parametrize("text, first, first_asks, second, second_asks", [
    ("move up, then down", "move up", "up", "down", "down"),
    ("move left and then right", "move left", "left", "right", "right"),
    # a diagonal clause is named by its direction on the contradicted axis only
    ("move up and to the left, then right", "to the left", "left", "right", "right"),
    ("go higher and to the right, then lower", "go higher", "up", "lower", "down"),
])
def test_a_contradiction_names_each_clause_and_what_it_asks_on_that_axis(text, first, first_asks, second,
                                                                         second_asks):
    assert refusal(REACHER, text).endswith(f"contradicts itself: {first!r} asks {first_asks}, {second!r} asks "
                                           f"{second_asks}")


def test_a_contradiction_on_the_grid_names_the_cells_clauses():
    assert refusal(NAV2D, "left 2, up 2, right 1").endswith("'left 2' asks left, 'right 1' asks right")


@pytest.mark.parametrize("domain, text, want", [
    # "each": every bare direction named before gets the size, whether the size is its own clause or not
    (REACHER, "move up and left, 2 cm each", (-2.0, 2.0)),
    (REACHER, "move up and left 2 cm each", (-2.0, 2.0)),
    (REACHER, "go left and down 1 cm each way", (-1.0, -1.0)),
    (NAV2D, "left and up 2 each", (-2.0, 2.0)),
    (NAV2D, "up and right, 4 each way", (4.0, 4.0)),
    (NAV2D, "right and down 4 each way", (4.0, -4.0)),
])
def test_each_sizes_every_direction_named_before(domain, text, want):
    assert ask(domain, text) == (*want, True)


@pytest.mark.parametrize("text", ["higher, by 2 cm", "by 2 cm, higher"])
def test_a_distance_alone_sizes_the_clause_beside_it(text):
    assert ask(REACHER, text) == (0.0, 2.0, True)


@pytest.mark.parametrize("text", ["slightly up and to the right", "up and to the right, a bit",
                                  "up and to the right by a small amount"])
def test_size_words_before_or_after_size_every_bare_direction(text):
    # half a step along the diagonal: 2.5 cm, 2.5/√2 on each axis, still an unsized ask
    dx, dy, sized = ask(REACHER, text)
    assert math.isclose(dx, STEP_CM / 2 / math.sqrt(2)) and math.isclose(dy, STEP_CM / 2 / math.sqrt(2))
    assert not sized


def test_size_words_before_a_clause_stop_at_a_clause_with_its_own_size():
    dx, dy, sized = ask(REACHER, "a lot down, and left 1 cm")
    assert (dx, sized) == (-1.0, True) and math.isclose(dy, -2 * STEP_CM)  # "a lot" = 2 steps, down only


@pytest.mark.parametrize("domain, text, want", [
    # a measured clause replaces an unsized one of the same direction ("too far left" asks right, one step)
    (REACHER, "too far left, move 1 cm right", (1.0, 0.0)),
    (REACHER, "it is too high; lower it by 2 cm", (0.0, -2.0)),
    # two measured clauses of one direction: the first stands, unless the second says "another"
    (REACHER, "move 2 cm up, then 3 cm up", (0.0, 2.0)),
    (NAV2D, "move 3 up and 2 up", (0.0, 3.0)),
])
def test_the_clause_that_names_the_size_decides_a_repeated_direction(domain, text, want):
    assert ask(domain, text) == (*want, True)


def test_a_direction_judged_fine_beside_a_move_asks_nothing():
    assert ask(REACHER, "the height is fine, move left") == (-STEP_CM, 0.0, False)


@pytest.mark.parametrize("text", ["left, then stay", "stay, and move up"])
def test_staying_and_moving_at_once_is_refused(text):
    assert "asks both to stay and to move" in refusal(REACHER, text)


def test_an_unsized_clause_beside_a_sized_one_makes_one_step():
    assert ask(REACHER, "move right 2 cm, then up") == (2.0, STEP_CM, True)
    assert ask(REACHER, "move right 2 cm and up 3 cm") == (2.0, 3.0, True)
    assert ask(NAV2D, "move 2 right, then up") == (2.0, 1.0, True)


@pytest.mark.parametrize("phrase, kw, want", [
    ("move up", {}, ((0, 1), "grammar")),
    ("hgher to the lefft", {}, ((-1, 1), "rules")),  # two typos of direction words, corrected
    ("move rigth", {}, ((1, 0), "rules")),
    ("move rigth", {"is_word": lambda t: t == "rigth"}, (None, "")),  # a real word is never corrected
    ("move right", {"is_word": lambda t: True}, ((1, 0), "grammar")),  # direction words need no correcting
    ("banana higher", {}, (None, "")),  # a word the lexicon has not: the encoder's to read
    ("banana higher", {"keywords": True}, ((0, 1), "rules")),  # ... unless other words are passed over
    ("higher banana banana", {"keywords": True}, ((0, 1), "rules")),
    ("banana banana higher", {"keywords": True}, ((0, 1), "rules")),
    ("xyzzy", {"keywords": True}, (None, "")),
    ("stay up", {}, (None, "")),
    ("please", {}, (None, "")),
    ("", {}, (None, "")),
])
def test_the_lexicon_reads_direction_words_and_their_typos_only(phrase, kw, want):
    assert lexicon_direction(phrase, **kw) == want


@pytest.mark.parametrize("phrase, axis", [("left right", "left and right"), ("higher lower", "up and down")])
def test_the_lexicon_refuses_both_ways_of_an_axis(phrase, axis):
    with pytest.raises(InvalidInput, match=f"names both {axis}; say one"):
        lexicon_direction(phrase)


@pytest.mark.parametrize("domain", [REACHER, NAV2D])
def test_stay_asks_no_change_of_one_unsized_step(domain):
    a = reading(domain, "stay").ask
    assert (a.dx, a.dy, a.sized, a.steps) == (0.0, 0.0, False, 1.0)


def test_unsized_clauses_of_different_sizes_add_up_and_the_ask_keeps_the_largest_lambda():
    # "slightly" = 0.5 of a 5 cm step up, "a lot" = 2 steps right
    a = reading(REACHER, "slightly up, and a lot to the right").ask
    assert (a.dx, a.dy, a.sized, a.steps) == (2 * STEP_CM, 0.5 * STEP_CM, False, 2.0)


def test_a_sized_ask_says_how_it_sized_the_clause_without_a_distance():
    r = reading(REACHER, "move up 2 cm, and slightly left")
    assert (r.ask.dx, r.ask.dy, r.ask.sized, r.ask.steps) == (-0.5 * STEP_CM, 2.0, True, 1.0)
    assert "'slightly left' names no distance: 2.5 (λ 0.5 of a 5 step)" in r.notes


@pytest.mark.parametrize("text, want", [("move 2 right, then up", (2.0, 1.0)), ("y 3", (0.0, 3.0)),
                                        ("+y 2", (0.0, 2.0))])
def test_grid_asks_are_whole_cells_of_one_step(text, want):
    a = reading(NAV2D, text).ask
    assert (a.dx, a.dy, a.sized, a.steps) == (*want, True, 1.0)


def test_a_distance_then_the_same_direction_bare_is_that_distance():
    r = reading(REACHER, "2 cm right, then right")
    assert (r.ask.dx, r.ask.dy, r.ask.sized) == (2.0, 0.0, True)
    assert "'right' repeats a direction already read" in r.notes


def test_a_distance_with_a_bare_direction_on_the_other_axis_is_ambiguous_and_says_both_readings():
    assert refusal(REACHER, "2 cm right and up") == (
        "'2 cm right' with 'up' is ambiguous: did you mean 2 along the diagonal ('2 diagonally up and to the "
        "right'), or 2 right and one step up? Name each axis's size, e.g. '2 cm right and 1 cm up'")


def test_a_signed_axis_is_a_direction_the_rules_read():
    r = reading(REACHER, "+x")
    assert (r.ask.dx, r.ask.dy, r.path) == (STEP_CM, 0.0, "rules")


@pytest.mark.parametrize("text, message", [
    ("move along x", "'move x' names the x axis but not which way along it; say '+x' or '-x', or give a signed "
                     "size ('+2 cm in x')"),
    ("that was too far, undo it", "'undo' refers to an earlier feedback, which this server does not keep (each "
                                  "call stands alone); name the direction instead, e.g. 'move left' or 'reach higher'"),
    ("hmm", "feedback text is empty; try for example 'reach higher' or 'move a bit to the left'"),
])
def test_refusals_say_what_to_write_instead(text, message):
    assert refusal(REACHER, text) == message


def test_an_unsure_reading_keeps_its_numbers_and_says_them():
    e = Unsure("zig zag", 0.4213, 0.6, (((1, 0), 0.4213), ((0, 1), 0.3)))
    assert str(e) == "cannot read 'zig zag' confidently (confidence 0.42 < 0.60)"
    assert (e.phrase, e.confidence, e.threshold, e.nearest) == ("zig zag", 0.4213, 0.6, (((1, 0), 0.4213),
                                                                                         ((0, 1), 0.3)))
    assert (e.measure, e.similarity) == ("confidence", 0.0)
    e = Unsure("zig", 0.2, 0.35, (), measure="similarity", similarity=0.2)
    assert str(e) == "cannot read 'zig' confidently (similarity 0.20 < 0.35)" and e.similarity == 0.2


class DoubtfulOf:
    """An encoder that doubts every phrase it is handed, with the similarity given (None: the default)."""
    is_word = staticmethod(lambda token: False)

    def __init__(self, similarity):
        self.similarity = similarity

    def read(self, phrase):
        if self.similarity is None:
            raise Doubtful(f"doubtful {phrase!r}")
        raise Doubtful(f"doubtful {phrase!r}", similarity=self.similarity)


@pytest.mark.parametrize("similarity, passed_over", [(None, True), (0.3, True), (0.65, False), (0.9, False)])
def test_a_doubtful_clause_beside_a_direction_is_commentary_only_when_loosely_like_one(similarity, passed_over):
    reader = Reader(REACHER, DoubtfulOf(similarity))
    text = "move left, the banana drifts"
    if passed_over:
        r = reader.read(text)
        assert (r.ask.dx, r.ask.dy) == (-STEP_CM, 0.0)
        assert any("reads as commentary beside the directions: passed over" in n for n in r.notes)
    else:
        with pytest.raises(Doubtful, match="doubtful"):
            reader.read(text)


def clause_readings(domain, text):
    """The clauses as read with no encoder at all (the rules' keyword reading is then the last word)."""
    return Reader(domain, None).read(text).clauses


@pytest.mark.parametrize("domain, text, direction, passed_over", [
    (REACHER, "the banana should go higher", (0, 1), ("banana",)),
    (REACHER, "lower the banana", (0, -1), ("banana",)),
    (REACHER, "the banana rght", (1, 0), ("banana",)),  # "rght" is a typo of "right", not passed over
    (NAV2D, "the banana should go left", (-1, 0), ("banana",)),
    (NAV2D, "+x 2 zorp", (1, 0), ("zorp",)),  # a signed axis: the words beside it are passed over
])
def test_direction_words_among_unknown_ones_are_read_and_the_rest_named_as_passed_over(domain, text, direction,
                                                                                       passed_over):
    (c,) = clause_readings(domain, text)
    assert (c.direction, c.path, c.passed_over, c.confidence, c.similarity) == (direction, "rules", passed_over,
                                                                               1.0, 1.0)


def test_a_clause_the_lexicon_reads_says_how_and_at_what_lambda():
    (c,) = clause_readings(REACHER, "higher")
    assert (c.direction, c.path, c.lam, c.passed_over, c.moves) == ((0, 1), "grammar", 1.0, (), (Move("up", None),))
    (c,) = clause_readings(REACHER, "a lot higher")  # a size word: the rules' reading, λ 2
    assert (c.direction, c.path, c.lam, c.moves) == ((0, 1), "rules", 2.0, (Move("up", None),))
    (c,) = clause_readings(REACHER, "you went too far right")  # a correction reverses
    assert (c.direction, c.path, c.moves) == ((-1, 0), "rules", (Move("left", None),))


def test_grid_clauses_move_whole_cells_at_lambda_one():
    (c,) = clause_readings(NAV2D, "higher")
    assert (c.moves, c.lam, c.path) == ((Move("up", 1),), 1.0, "grammar")
    (c,) = clause_readings(NAV2D, "a lot higher")  # "a lot" on the grid: its large move in cells
    assert (c.moves, c.lam, c.path) == ((Move("up", mag.NAV2D_LARGE_CELLS),), 1.0, "rules")
    (c,) = clause_readings(NAV2D, "move 3 up")
    assert (c.moves, c.lam) == ((Move("up", 3),), 1.0)


def test_an_axis_with_a_direction_off_it_is_refused():
    assert refusal(REACHER, "x 2 cm up") == "'x 2 cm up' names the x axis and a direction off it; say one"


PLAIN_CLAUSE = dict(size="plain", size_words=(), reversed=False, negated=False, count=None, distance=None, steps=None,
                    axis=None, sign=1, quantity_first=False, judgement=False, size_first=False, size_last=False,
                    signed=False, each=False)
"""A clause that names only a direction: what every field of :class:`nudge.text.rules.Clause` then holds."""


@pytest.mark.parametrize("domain, text, i, want", [
    (REACHER, "move a bit to the left", 0, dict(phrase="move to the left", size="small", size_words=("a bit",),
                                                size_first=True)),
    (REACHER, "slightly up", 0, dict(phrase="up", size="small", size_words=("slightly",), size_first=True)),
    (REACHER, "up a little", 0, dict(phrase="up", size="small", size_words=("a little",), size_last=True)),
    (REACHER, "a lot higher", 0, dict(phrase="higher", size="large", size_words=("a lot",), size_first=True)),
    (REACHER, "less to the right", 0, dict(phrase="to the right", size="small", reversed=True)),
    (REACHER, "way too far up", 0, dict(phrase="up", size="large", size_words=("way",), reversed=True)),
    (REACHER, "the endpoint looks slightly low", 0, dict(size="small", size_words=("slightly",), reversed=True)),
    (REACHER, "don't go so far left, go up", 0, dict(phrase="left", size="small", reversed=True)),
    (REACHER, "don't go so far left, go up", 1, dict(phrase="go up")),
    (REACHER, "overshot too far to the left", 0, dict(phrase="to the left")),  # two corrections cancel
    (REACHER, "do not go left, go right", 0, dict(phrase="go left", negated=True)),
    (REACHER, "the height is fine, move left", 0, dict(phrase="stay", judgement=True)),
    (REACHER, "move up 2 steps", 0, dict(phrase="move up", steps=2.0)),
    (REACHER, "move left 3 times", 0, dict(phrase="move left", steps=3.0)),
    (REACHER, "2 cm up", 0, dict(phrase="up", distance=2.0, quantity_first=True)),
    (REACHER, "up 2 cm", 0, dict(phrase="up", distance=2.0)),
    (REACHER, "the x coordinate should be 1 cm larger", 0, dict(phrase="", distance=1.0, axis="x",
                                                               quantity_first=True, signed=True)),
    (NAV2D, "move 3 up", 0, dict(phrase="move up", count=3)),
    (NAV2D, "move -3 right", 0, dict(phrase="move right", count=3, sign=-1)),  # the number's sign: left
])
def test_a_clause_is_taken_apart_into_its_direction_words_size_correction_and_number(domain, text, i, want):
    c = Reader(domain, None).read(text).clauses[i].clause
    # size_first/size_last are asked only where no correction's words ("too far") stand before the direction
    corrected = any("reverses" in n for n in c.notes)
    fields = [f for f in PLAIN_CLAUSE if f not in ("size_first", "size_last") or not corrected]
    expected = {**PLAIN_CLAUSE, **want}
    assert {f: getattr(c, f) for f in fields if f in expected} == {f: expected[f] for f in fields}
    if "phrase" in want:
        assert c.phrase == want["phrase"]


@pytest.mark.parametrize("domain, text, note", [
    (REACHER, "less to the right", "'less' reverses the direction"),
    (REACHER, "you went too far right", "'too far' reverses the direction"),
    (REACHER, "do not go left, go right", "'do not': says what not to do"),
    (REACHER, "the height is fine, move left", "judged fine"),
])
def test_a_clause_says_what_the_rules_did(domain, text, note):
    assert note in Reader(domain, None).read(text).clauses[0].clause.notes


@pytest.mark.parametrize("domain, text, dx, first, second", [
    (REACHER, "2 cm right, then another 1 cm right", 3.0, "2 cm right", "another 1 cm right"),
    (NAV2D, "3 left, then another 2 left", -5.0, "3 left", "another 2 left"),
])
def test_another_adds_its_size_to_the_same_direction(domain, text, dx, first, second):
    r = Reader(domain, None).read(text)
    assert (r.ask.dx, r.ask.dy, r.ask.sized) == (dx, 0.0, True)
    assert r.notes[:2] == (f"{second!r} adds to {first!r}", f"{second!r} repeats a direction already read")


def test_a_component_of_size_zero_asks_nothing_along_its_axis():
    r = Reader(REACHER, None).read("dx=+2cm dy=0")
    assert (r.ask.dx, r.ask.dy, r.ask.sized, r.notes) == (2.0, 0.0, True, ())


@pytest.mark.parametrize("text, dy, path", [("higher, please", STEP_CM, "grammar"), ("no, lower", -STEP_CM, "rules"),
                                            ("based on the trajectory, move slightly up", STEP_CM / 2, "rules")])
def test_interjections_and_commentary_leave_the_direction(text, dy, path):
    r = Reader(REACHER, None).read(text)
    assert (r.ask.dx, r.ask.dy, r.path, r.confidence) == (0.0, dy, path, 1.0)


def test_a_repeated_direction_is_read_once_and_a_later_size_stands():
    r = Reader(REACHER, None).read("too high; it should be lower")
    assert (r.ask.dy, r.ask.steps) == (-STEP_CM, 1.0)
    assert "'it should be lower' repeats a direction already read" in r.notes
    r = Reader(REACHER, None).read("it stops short on the right, so end considerably further right")
    assert (r.ask.dx, r.ask.steps, r.ask.sized) == (2 * STEP_CM, 2.0, False)  # "considerably": 2 steps
    assert not any("repeats" in n for n in r.notes)


def test_what_not_to_do_alone_is_refused_saying_which_words_said_it():
    assert refusal(REACHER, "do not go left") == (
        "feedback 'do not go left' only says what not to do ('do not': says what not to do); say which way to go, "
        "e.g. 'move left' or 'a bit higher'")


def clause_of(domain, text, i=0):
    """Clause ``i`` of the text as the rules took it apart (read with no encoder)."""
    return Reader(domain, None).read(text).clauses[i].clause


def stay_clause(text, note, judgement):
    """A clause read as staying: no direction words, size, correction, negation or number of its own."""
    return Clause(text=text, phrase="stay", size="plain", size_words=(), reversed=False, negated=False, count=None,
                  notes=(note,), judgement=judgement)


@pytest.mark.parametrize("domain, text, i, want", [
    # one axis held beside a move on the other: a constraint, set aside like a judgement
    (REACHER, "move left, but it must not move up or down", 1,
     stay_clause("it must not move up or down", "an axis held", True)),
    (REACHER, "move up, x looks ok", 1, stay_clause("x looks ok", "x held", True)),
    (REACHER, "move up, keep x unchanged", 1, stay_clause("keep x unchanged", "x held", True)),
    # a stay phrase asks to stay; it is a judgement when it judges a part or names an axis
    (REACHER, "leave it where it is", 0, stay_clause("leave it where it is", "read as stay", False)),
    (REACHER, "make sure the height is fine", 0, stay_clause("make sure the height is fine", "read as stay", True)),
    (REACHER, "move up, keep x where it is", 1, stay_clause("keep x where it is", "read as stay", True)),
    # a judgement of what is, not an ask
    (REACHER, "move up, it looks fine", 1, stay_clause("it looks fine", "judged fine", True)),
])
def test_a_clause_that_holds_an_axis_or_asks_to_stay_is_stay_and_says_why(domain, text, i, want):
    assert clause_of(domain, text, i) == want


def test_a_held_axis_beside_a_move_leaves_the_move():
    r = Reader(REACHER, None).read("move left, but it must not move up or down")
    assert (r.ask.dx, r.ask.dy, r.ask.sized) == (-STEP_CM, 0.0, False)
    assert r.notes[0] == "an axis held"


@pytest.mark.parametrize("text, want", [
    # "not far enough" asks for more of the same direction; "not quite" for a little more
    ("not far enough right", Clause(text="further right", phrase="right", size="plain", size_words=("further",),
                                    reversed=False, negated=False, count=None, size_first=True)),
    ("not quite far enough left", Clause(text="a bit further left", phrase="left", size="small",
                                         size_words=("a bit further",), reversed=False, negated=False, count=None,
                                         size_first=True)),
    ("not high enough", Clause(text="further high", phrase="high", size="plain", size_words=("further",),
                               reversed=False, negated=False, count=None, size_first=True)),
    ("it is not low enough", Clause(text="it is further low", phrase="it is low", size="plain",
                                    size_words=("further",), reversed=False, negated=False, count=None,
                                    size_first=True)),
    # "not very far" is a size (small), not a negation
    ("not very far left", Clause(text="not very far left", phrase="left", size="small", size_words=("not very far",),
                                 reversed=False, negated=False, count=None, size_first=True)),
    # size words right after the direction word size it from behind
    ("up slightly", Clause(text="up slightly", phrase="up", size="small", size_words=("slightly",), reversed=False,
                           negated=False, count=None, size_last=True)),
    # an axis and a word that gives its sign: "smaller" is the negative way along y
    ("the y coordinate should be 1 cm smaller", Clause(text="y should be 1 cm smaller", phrase="", size="plain",
                                                       size_words=(), reversed=False, negated=False, count=None,
                                                       distance=1.0, axis="y", sign=-1, quantity_first=True,
                                                       signed=True)),
    # size words with no direction word are neither before nor after one
    ("the x coordinate should be a lot larger", Clause(text="x should be a lot larger", phrase="", size="large",
                                                       size_words=("a lot",), reversed=False, negated=False,
                                                       count=None, axis="x", signed=True)),
])
def test_a_clause_is_taken_apart_into_every_field(text, want):
    assert clause_of(REACHER, text) == want


@pytest.mark.parametrize("text, direction, moves", [
    ("not far enough right", (1, 0), (Move("right", None),)),
    ("not high enough", (0, 1), (Move("up", None),)),
    ("it is not low enough", (0, -1), (Move("down", None),)),
    ("the y coordinate should be 1 cm smaller", (0, -1), (Move("down", None),)),
])
def test_not_enough_and_a_signed_axis_ask_their_own_way(text, direction, moves):
    (c,) = Reader(REACHER, None).read(text).clauses
    assert (c.direction, c.moves) == (direction, moves)


def test_where_it_is_against_the_target_is_a_correction_read_once():
    # "slightly left of the target": it is left, so the ask is right, half a step
    (c,) = Reader(REACHER, None).read("it is slightly left of the target").clauses
    assert (c.direction, c.clause.reversed, c.clause.size, c.clause.size_words, c.lam) == ((1, 0), True, "small",
                                                                                         ("slightly",), 0.5)


def test_a_state_under_a_modal_is_the_way_to_go():
    # "make sure it is higher" asks up: it does not say where it is now
    (c,) = Reader(REACHER, None).read("make sure it is higher").clauses
    assert (c.direction, c.clause.reversed, c.clause.phrase, c.clause.notes) == ((0, 1), False,
                                                                                 "make sure it is higher", ())


def test_a_correction_said_twice_against_the_target_reverses_once():
    r = Reader(NAV2D, None).read("four cells too far up relative to the target")
    (c,) = r.clauses
    assert (c.direction, c.moves, c.clause.reversed, c.clause.count) == ((0, -1), (Move("down", 4),), True, 4)
    assert c.clause.notes == ("'too far' reverses the direction",)
    assert (r.ask.dx, r.ask.dy, r.ask.sized) == (0.0, -4.0, True)


def test_three_corrections_in_one_clause_reverse_the_direction():
    # "overshot", "too far" and "past the target" all say it went too far left: go right
    (c,) = Reader(REACHER, None).read("it overshot too far past the target to the left").clauses
    assert (c.direction, c.clause.reversed, c.moves) == ((1, 0), True, (Move("right", None),))


@pytest.mark.parametrize("text, message", [
    ("make x larger or smaller", "'make x larger or smaller' both increases and decreases x; say one"),
    ("move three left", "'three' has no unit: this domain reads distances with a unit (cm, mm, m, inches: 'move 3 cm "
                        "to the left') or in feedback steps ('2 steps left'), or a size in words ('a bit', 'a lot')"),
])
def test_a_clause_the_rules_cannot_size_or_sign_is_refused_saying_why(text, message):
    with pytest.raises(InvalidInput) as e:
        Reader(REACHER, None).read(text)
    assert str(e.value) == message
