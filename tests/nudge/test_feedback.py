"""The feedback grammar: every label renders to text and parses back; people's words parse; bad text
fails with an error that says what was expected."""

import math

import pytest

from nudge.domains import DOMAINS, get_domain
from nudge.domains.nav2d.spec import CELL
from nudge.errors import InvalidInput, UnknownDomain, UnknownWord


@pytest.mark.parametrize("name", sorted(DOMAINS))
def test_every_label_round_trips(name):
    d = DOMAINS[name]
    labels = d.all_labels()
    assert len(labels) == math.prod(len(g.words) for g in d.vocab.groups)
    for label in labels:
        assert d.parse(d.render(label)) == label, d.render(label)


@pytest.mark.parametrize("text, words", [
    ("reach higher", ("none", "up")),
    ("move up", ("none", "up")),
    ("Lower, please", ("none", "down")),
    ("move right", ("right", "none")),
    ("move a bit to the left", ("left", "none")),
    ("move down and to the left", ("left", "down")),
    ("go higher and to the right!", ("right", "up")),
    ("stay", ("none", "none")),
])
def test_reacher_synonyms(text, words):
    d = get_domain("reacher")
    assert d.vocab.words_of(d.parse(text)) == words


@pytest.mark.parametrize("text, cells", [
    ("move 7 right and 3 down", (7, -3)),
    ("go up five", (0, 5)),
    ("left 2 and up 3", (-2, 3)),
    ("move left", (-1, 0)),
    ("stay", (0, 0)),
])
def test_nav2d_counts(text, cells):
    d = get_domain("nav2d")
    got = d.direction_of(d.parse(text)) / CELL
    assert tuple(round(v) for v in got) == cells


def test_unknown_word_suggests_and_lists_vocabulary():
    with pytest.raises(UnknownWord) as e:
        get_domain("reacher").parse("reach hihger")
    assert e.value.word == "hihger" and e.value.suggestion == "higher"
    assert "higher" in e.value.vocabulary and "did you mean 'higher'" in str(e.value)


@pytest.mark.parametrize("text, needle", [
    ("", "empty"),
    ("   ", "empty"),
    ("move 3 right", "no sizes"),
    ("left and right", "both left and right"),
    ("up up", "twice"),
    ("move", "names no direction"),
    ("stay and move left", "both to stay and to move"),
])
def test_reacher_bad_text(text, needle):
    with pytest.raises(InvalidInput, match=needle):
        get_domain("reacher").parse(text)


def test_nav2d_bad_counts():
    d = get_domain("nav2d")
    with pytest.raises(InvalidInput, match="at most 30"):
        d.parse("move 31 right")
    with pytest.raises(InvalidInput, match="not followed by a direction"):
        d.parse("move right and 3")


def test_unknown_domain_names_the_served_ones():
    with pytest.raises(UnknownDomain, match="nav2d"):
        get_domain("pendulum")
    assert get_domain("").name == "reacher"
