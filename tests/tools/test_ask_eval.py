"""The ask evaluation's rows and its scoring rule: every row's expected value is in the grammar the scorer
reads, the held-out split shares no text with tune, and a reading is scored right only when its ask is the
expected one (checked here on asks built by hand)."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from nudge.asks import Ask
from nudge.domains import NAV2D, REACHER
from tools import ask_eval

DOMAINS = ("reacher", "nav2d")


@pytest.mark.parametrize("domain", DOMAINS)
def test_rows_parse_and_the_held_out_split_is_disjoint(domain):
    tune, heldout = ask_eval.load(domain, "tune"), ask_eval.load(domain, "heldout")
    assert len(tune) >= 300 and len(heldout) >= 100
    for row in tune + heldout:
        ask_eval.expected(row)  # raises on anything outside the grammar
    assert not {r.text.lower() for r in tune} & {r.text.lower() for r in heldout}
    assert len({r.category for r in heldout}) >= 15


def reading(ask: Ask, size: str = "plain"):
    return SimpleNamespace(ask=ask, reading=SimpleNamespace(size=size))


def served(domain):
    return SimpleNamespace(domain=domain)


def test_a_sized_reading_is_right_only_within_two_percent():
    want = ("sized", (-3.0, 0.0))
    assert ask_eval.read_right(served(REACHER), reading(Ask(-3.05, 0.0, True)), want)
    assert not ask_eval.read_right(served(REACHER), reading(Ask(-3.2, 0.0, True)), want)
    assert not ask_eval.read_right(served(REACHER), reading(Ask(-3.0, 0.0, False)), want)  # unsized is not sized


def test_an_unsized_reading_needs_its_direction_and_steps():
    want = ("unsized", (-1, 1), 0.5)
    assert ask_eval.read_right(served(REACHER), reading(Ask(-1.77, 1.77, False, 0.5)), want)
    assert not ask_eval.read_right(served(REACHER), reading(Ask(-1.77, 1.77, False, 1.0)), want)
    assert not ask_eval.read_right(served(REACHER), reading(Ask(0.0, 2.5, False, 0.5)), want)
    # nav2d: the reading's size class decides (a bit = one cell)
    assert ask_eval.read_right(served(NAV2D), reading(Ask(-1, 1, False), "small"), want)


def test_direction_right_is_the_signs_alone():
    assert ask_eval.direction_right(reading(Ask(2.0, -0.1, True)), ("sized", (3.0, -1.0)))
    assert not ask_eval.direction_right(reading(Ask(2.0, 0.0, True)), ("sized", (3.0, -1.0)))
