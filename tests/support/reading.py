"""Feedback text read by the reader's rules alone, for the reader's tests: no sentence encoder. By default no
word is taken as a real one (so every typo correction the rules can make is made)."""

from __future__ import annotations

import pytest

from nudge.errors import InvalidInput
from nudge.text.reader import Reader
from nudge.text.rules import NotADirection


class RulesOnly:
    """The encoder's place in a Reader: consulting it fails the test (the rules must decide)."""

    is_word = staticmethod(lambda token: False)

    def read(self, phrase):
        raise AssertionError(f"the encoder was consulted for {phrase!r}")


class EveryWordKnown:
    """Every word is a real word (no typo is corrected) and no phrase reads as a direction: what the encoder
    would leave to the rules."""

    is_word = staticmethod(lambda token: True)

    def read(self, phrase):
        raise NotADirection(f"{phrase!r} is no direction here")


def reading(domain, text, encoder=None):
    """The reader's reading of ``text`` on ``domain``, by the rules alone (``encoder``: default RulesOnly)."""
    return Reader(domain, encoder or RulesOnly()).read(text)


def ask(domain, text) -> tuple[float, float, bool]:
    """(dx, dy, sized) of the reading's ask, in display units."""
    a = reading(domain, text).ask
    return a.dx, a.dy, a.sized


def refusal(domain, text) -> str:
    """The message of the InvalidInput the reading raises (the test fails when it reads the text)."""
    with pytest.raises(InvalidInput) as e:
        reading(domain, text)
    return str(e.value)
