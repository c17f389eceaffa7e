"""The reading rules at their edges (nudge.text.rules): corrections that cancel, a correction beside a
negation word, the word and clause limits at exactly the limit and one past it, and the typo rule's edit
limit (one edit, two from seven letters), its shortest word and its per-clause budget. Each expected
reading is the documented rule applied by hand."""

from __future__ import annotations

import pytest

from nudge.errors import InvalidInput
from nudge.text import sizes as mag
from nudge.text.rules import (MAX_CLAUSES, MAX_TYPOS, MAX_WORDS, TYPO_MIN_LETTERS, PhraseReading, clauses_of,
                              correct_typos, correctable, edit_distance, known_words, read_text)


def never(phrase):
    raise AssertionError(f"the encoder was asked to read {phrase!r}")


def asked():
    """A stand-in encoder that records what it was asked and reads everything as "right"."""
    calls = []

    def read(phrase):
        calls.append(phrase)
        return PhraseReading((1, 0), 0.9, "encoder")

    read.calls = calls
    return read


def no_word(_):
    return False


def directions(text, read=never, **kw):
    return [m.direction for m in read_text(text, read, sized=False, **kw).moves]


# --- corrections and negation --------------------------------------------------------------------------


@pytest.mark.parametrize("text, want, reversed_", [
    ("too far less to the right", ["right"], False),  # two corrections: reversed twice
    ("less too far to the left", ["left"], False),
    ("overshot too far to the left", ["left"], False),
    ("too far to the right", ["left"], True),  # one: reversed
    ("less to the right", ["left"], True),
])
def test_two_corrections_cancel(text, want, reversed_):
    r = read_text(text, never, sized=False)
    assert [m.direction for m in r.moves] == want
    assert r.clauses[0].clause.reversed is reversed_


@pytest.mark.parametrize("text, want", [
    ("do not go too far to the right", ["left"]),  # "do not ... too far" corrects, it does not negate
    ("never too far right", ["left"]),
    ("not too high", ["down"]),
    ("without going too far right", ["left"]),
])
def test_a_correction_is_not_a_negation(text, want):
    r = read_text(text, never, sized=False)
    assert [m.direction for m in r.moves] == want
    assert not r.clauses[0].clause.negated and r.clauses[0].clause.reversed


def test_a_negation_alone_says_what_not_to_do():
    with pytest.raises(InvalidInput, match="only says what not to do"):
        read_text("not left", never, sized=False)
    assert directions("not left, right") == ["right"]


# --- bounded cost --------------------------------------------------------------------------------------


def test_exactly_max_words_are_read_and_one_more_is_refused():
    assert MAX_WORDS == 64
    text = "please " * 62 + "move left"  # 64 words
    assert directions(text) == ["left"]
    with pytest.raises(InvalidInput, match="feedback has 65 words; at most 64 are read"):
        read_text("please " + text, never, sized=False)


def test_words_count_contractions_as_two():
    # "don't" is "do not": 63 pleases and "don't" make 65
    with pytest.raises(InvalidInput, match="feedback has 65 words"):
        clauses_of("please " * 63 + "don't")
    assert len(clauses_of("please " * 62 + "don't")) == 1


def test_exactly_max_clauses_are_read_and_one_more_is_refused():
    assert MAX_CLAUSES == 8
    assert directions(", ".join(["left"] * 8)) == ["left"]
    with pytest.raises(InvalidInput, match="feedback has 9 clauses; at most 8 are read"):
        read_text(", ".join(["left"] * 9), never, sized=False)


# --- typos ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("a, b, d", [
    ("left", "left", 0), ("lfet", "left", 1),  # an adjacent swap is one edit
    ("kitten", "sitting", 3), ("", "abc", 3), ("abc", "", 3),
    ("ca", "abc", 3),  # optimal string alignment: a swapped pair is not edited again (Damerau would say 2)
    ("rxgxt", "right", 2), ("sligthy", "slightly", 2), ("right", "rihgt", 1), ("ab", "ba", 1),
])
def test_edit_distance_by_hand(a, b, d):
    assert edit_distance(a, b) == d == edit_distance(b, a)


@pytest.mark.parametrize("tok, read_as", [
    ("lfet", "left"),  # 4 letters, one edit
    ("rxgxt", None),  # 5 letters, two edits from "right": one edit is the limit below seven letters
    ("hgihre", None),  # 6 letters, two edits from "higher"
    ("sligthy", "slightly"),  # exactly 7 letters, two edits: the limit is two from seven
    ("rigthwad", "rightward"),
    ("lft", None),  # 3 letters: never corrected, whatever the distance
    ("dwn", None),  # 3 letters, though one edit from "down" alone
    ("slgihtlxx", None),  # 9 letters, three edits from "slightly" alone: two is the limit
    ("hgher", "higher"),  # one letter short: a deletion is one edit
    ("rigjt", "right"),  # a substitution changes two letter counts and is still one edit
    ("slightlx", "slightly"),  # ... from seven letters too
    ("lesss", "less"), ("tooo", "too"),  # the corrections' own words
    ("abit", "bit"),  # a one-word size word; "a bit" is two words, never a typo's reading
])
def test_the_typo_rule_edit_limit(tok, read_as):
    out, notes = correct_typos([tok], no_word, correctable(), known_words())
    assert out == [read_as or tok]
    assert notes == ([f"{tok!r} read as {read_as!r}"] if read_as else [])


def test_the_typo_limits_are_the_documented_ones():
    assert (TYPO_MIN_LETTERS, MAX_TYPOS) == (4, 8)


def test_a_two_edit_typo_of_a_short_word_goes_to_the_encoder():
    read = asked()
    assert directions("go rxgxt", read, is_word=no_word) == ["right"]
    assert read.calls == ["go rxgxt"]  # not corrected by the rules: the encoder read it
    assert directions("go lfet", never, is_word=no_word) == ["left"]


def test_a_word_the_rules_know_is_never_corrected():
    # each is one edit from exactly one word typos are corrected into (more, west, north, too, lot, east, right)
    known = ["move", "went", "worth", "tool", "plot", "least", "eight", "past", "away"]
    assert correct_typos(known, no_word, correctable(), known_words()) == (known, [])


def test_a_correct_word_is_left_as_it_is_without_a_note():
    assert correct_typos(["left", "slightly"], no_word, correctable()) == (["left", "slightly"], [])


def test_a_real_word_is_never_corrected():
    assert correct_typos(["lfet"], lambda w: w == "lfet", correctable(), known_words()) == (["lfet"], [])
    assert correct_typos(["lift"], lambda w: w == "lift", correctable(), known_words()) == (["lift"], [])


def test_at_most_max_typos_unknown_words_are_tried_per_clause():
    junk = [f"qqqq{c}" for c in "abcdefgh"]  # 8 unknown words, none near any word
    out, notes = correct_typos(junk + ["lfet"], no_word, correctable(), known_words())
    assert out[-1] == "lfet" and notes == []  # the ninth unknown word is not tried
    out, notes = correct_typos(junk[1:] + ["lfet"], no_word, correctable(), known_words())
    assert out[-1] == "left" and notes == ["'lfet' read as 'left'"]


def test_a_typo_two_words_are_equally_near_is_left_alone():
    # "lot" and "left" are both two edits from "lfte": no one nearest word
    assert correct_typos(["lfte"], no_word, correctable(), known_words()) == (["lfte"], [])


# --- sizes -----------------------------------------------------------------------------------------------


def test_size_classes_and_their_lambda():
    assert (mag.lambda_of(mag.SMALL), mag.lambda_of(mag.PLAIN), mag.lambda_of(mag.LARGE)) == (0.5, 1.0, 2.0)
    assert mag.strongest([]) == mag.PLAIN
    assert mag.strongest([mag.LARGE, mag.SMALL]) == mag.SMALL  # a hedge wins
    assert mag.strongest([mag.PLAIN, mag.LARGE]) == mag.LARGE
    assert mag.strongest([mag.PLAIN]) == mag.PLAIN
