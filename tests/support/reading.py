"""Feedback text read by the reader's rules alone, for the reader's tests: no sentence encoder, and no word
taken as a real one (so every typo correction the rules can make is made)."""

from __future__ import annotations

import pytest

from nudge.errors import InvalidInput
from nudge.text.reader import Reader


class RulesOnly:
    """The encoder's place in a Reader: consulting it fails the test (the rules must decide)."""

    is_word = staticmethod(lambda token: False)

    def read(self, phrase):
        raise AssertionError(f"the encoder was consulted for {phrase!r}")


def reading(domain, text):
    """The reader's reading of ``text`` on ``domain``, by the rules alone."""
    return Reader(domain, RulesOnly()).read(text)


def ask(domain, text) -> tuple[float, float, bool]:
    """(dx, dy, sized) of the reading's ask, in display units."""
    a = reading(domain, text).ask
    return a.dx, a.dy, a.sized


def refusal(domain, text) -> str:
    """The message of the InvalidInput the reading raises (the test fails when it reads the text)."""
    with pytest.raises(InvalidInput) as e:
        reading(domain, text)
    return str(e.value)
