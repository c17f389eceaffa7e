"""Reading feedback text: the words a person types, and how they map to directions.

Both domains speak of the same four directions on the plane; they differ in whether a move has a size
(nav2d: "move 7 right") or not (reacher: "move right", a fixed step). Each domain builds its grammar from
:func:`read_moves`, which turns text into ``(direction, count)`` pairs and rejects what it cannot read
with an error that lists what it can.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass

from nudge.errors import InvalidInput, UnknownWord

DIRECTIONS = ("right", "left", "up", "down")
AXIS_OF = {"right": "x", "left": "x", "up": "y", "down": "y"}
SIGN_OF = {"right": 1, "left": -1, "up": 1, "down": -1}

SYNONYMS = {
    "right": "right", "rightward": "right", "rightwards": "right", "east": "right",
    "left": "left", "leftward": "left", "leftwards": "left", "west": "left",
    "up": "up", "upward": "up", "upwards": "up", "higher": "up", "high": "up", "above": "up",
    "north": "up", "raise": "up", "raised": "up", "raising": "up",
    "down": "down", "downward": "down", "downwards": "down", "lower": "down", "low": "down",
    "below": "down", "south": "down", "lowered": "down", "lowering": "down",
}
"""Every word a person might use for a direction, mapped to the canonical one."""

FILLER = frozenset(
    "move go reach a bit little tiny slightly to the and please more further farther then it your arm hand "
    "tip fingertip toward towards direction side of by cell cells step steps just somewhat tad "
    "also now try over".split()
)
"""Words that carry no label: they are read and dropped."""

NUMBER_WORDS = {
    w: i for i, w in enumerate(
        "zero one two three four five six seven eight nine ten eleven twelve thirteen fourteen fifteen "
        "sixteen seventeen eighteen nineteen twenty".split()
    )
}
NUMBER_WORDS.update({"thirty": 30})

STAY = frozenset({"stay", "same", "nothing", "unchanged", "still", "noop", "nop"})

MAX_TEXT_CHARS = 4096
"""Longest text :func:`read_moves` reads at all, whatever the caller allows (the service caps lower, with
``--max-feedback-chars``): every step below is then bounded."""
MAX_NUMBER_DIGITS = 4
"""Longest number read as a move's size: far above any grid, and far below Python's int-parsing limit."""
MAX_SUGGEST_CHARS = 32
"""Longest unknown word a did-you-mean is looked up for (difflib is quadratic in the word's length)."""


@dataclass(frozen=True)
class Move:
    # one of DIRECTIONS
    direction: str
    # how many cells, or None where the text gave no number
    count: int | None


def known_words(with_numbers: bool) -> list[str]:
    words = set(SYNONYMS) | set(FILLER) | set(STAY)
    if with_numbers:
        words |= set(NUMBER_WORDS)
    return sorted(words)


def tokenize(text: str) -> list[str]:
    return re.findall(r"[a-z]+|\d+", text.lower())


def clip(text: str, limit: int = 48) -> str:
    """``text`` for an error message: its repr, cut to about ``limit`` characters."""
    return repr(text) if len(text) <= limit else repr(text[:limit]) + f"... ({len(text)} characters)"


def read_moves(text: str, *, with_numbers: bool, example: str, max_count: int | None = None) -> list[Move]:
    """Text -> the moves it names, in order; ``[]`` means "stay".

    Every direction word counts, fillers are dropped, anything else is an :class:`UnknownWord` that
    suggests the nearest known word. Each axis may be named once. ``max_count`` (the largest size a
    move may have) only words the error for a number too long to read.
    """
    if not isinstance(text, str) or not text.strip():
        raise InvalidInput(f"feedback text is empty; try for example {example!r}")
    if len(text) > MAX_TEXT_CHARS:
        raise InvalidInput(f"feedback text has {len(text)} characters; at most {MAX_TEXT_CHARS}, e.g. {example!r}")
    tokens = tokenize(text)
    if not tokens:
        raise InvalidInput(f"feedback {clip(text)} has no words; try for example {example!r}")
    vocabulary = known_words(with_numbers)
    moves: list[Move] = []
    pending: int | None = None
    stay = False
    previous = ""
    for tok in tokens:
        if tok.isdigit() or tok in NUMBER_WORDS:
            if not with_numbers:
                raise InvalidInput(
                    f"this domain's feedback has no sizes (every move is one fixed step), so {tok!r} "
                    f"cannot be read; try for example {example!r}"
                )
            if len(tok) > MAX_NUMBER_DIGITS:
                accepted = f"0..{max_count}" if max_count is not None else f"at most {MAX_NUMBER_DIGITS} digits"
                raise InvalidInput(f"the number {clip(tok, 12)} has {len(tok)} digits; a move's size must be "
                                   f"{accepted}, e.g. {example!r}")
            count = int(tok) if tok.isdigit() else NUMBER_WORDS[tok]
            # "left 2" gives the number to the direction just before it, "2 left" to the one after
            if moves and moves[-1].count is None and previous in SYNONYMS:
                moves[-1] = Move(moves[-1].direction, count)
            else:
                pending = count
        elif tok in SYNONYMS:
            moves.append(Move(SYNONYMS[tok], pending))
            pending = None
        elif tok in STAY:
            stay = True
        elif tok in FILLER:
            pass
        else:
            close = (difflib.get_close_matches(tok, vocabulary, n=1, cutoff=0.6)
                     if len(tok) <= MAX_SUGGEST_CHARS else [])
            raise UnknownWord(tok, close[0] if close else None, vocabulary)
        previous = tok
    if pending is not None:
        raise InvalidInput(f"the number {pending} in {clip(text)} is not followed by a direction; try {example!r}")
    if stay and moves:
        raise InvalidInput(f"feedback {clip(text)} asks both to stay and to move")
    if not stay and not moves:
        raise InvalidInput(f"feedback {clip(text)} names no direction; try for example {example!r}")
    seen: dict[str, Move] = {}
    for m in moves:
        axis = AXIS_OF[m.direction]
        if axis in seen and seen[axis].direction != m.direction:
            raise InvalidInput(f"feedback {clip(text)} names both {seen[axis].direction} and {m.direction}")
        if axis in seen:
            raise InvalidInput(f"feedback {clip(text)} names {m.direction} twice; say it once")
        seen[axis] = m
    return moves
