"""Prototype phrasings of each direction: what the encoder compares a direction phrase with.

Direction phrases are what remains of a clause once the rules (``nudge.text.rules``) have taken out size
words, corrections, negation and numbers, so prototypes hold no size words. They are built from a few
verbs and many ways to name each direction; none of them is taken from the evaluation phrasings.
"""

from __future__ import annotations

import itertools

from nudge.text.rules import Direction

VERBS = ("move", "go", "shift", "bring it", "push it", "slide", "take it", "put it", "head", "steer", "aim")

NAMES: dict[Direction, tuple[str, ...]] = {
    (0, 1): ("up", "higher", "upward", "upwards", "toward the top", "to the top", "north", "above",
             "up top", "skyward", "toward the ceiling"),
    (0, -1): ("down", "lower", "downward", "downwards", "toward the bottom", "to the bottom", "south", "below",
              "toward the floor", "down low"),
    (1, 0): ("right", "to the right", "rightward", "rightwards", "east", "toward the right side",
             "to the right-hand side", "right side", "clockwise side"),
    (-1, 0): ("left", "to the left", "leftward", "leftwards", "west", "toward the left side",
              "to the left-hand side", "left side"),
    (1, 1): ("up and to the right", "up and right", "right and up", "up-right", "upper right", "toward the top right",
             "northeast", "diagonally up and right", "higher and further right"),
    (-1, 1): ("up and to the left", "up and left", "left and up", "up-left", "upper left", "toward the top left",
              "northwest", "diagonally up and left", "higher and further left"),
    (1, -1): ("down and to the right", "down and right", "right and down", "down-right", "lower right",
              "toward the bottom right", "southeast", "diagonally down and right", "lower and further right"),
    (-1, -1): ("down and to the left", "down and left", "left and down", "down-left", "lower left",
               "toward the bottom left", "southwest", "diagonally down and left", "lower and further left"),
}
"""Ways to name each moving direction (combined with every verb)."""

OWN_VERBS: dict[Direction, tuple[str, ...]] = {
    (0, 1): ("raise it", "lift it", "lift", "raise", "elevate it", "climb", "rise", "go up", "move up", "reach higher",
             "reach up", "come up", "bump it up", "hike it up", "pull it up"),
    (0, -1): ("drop it", "lower it", "drop", "sink", "descend", "come down", "reach lower", "bring it down",
              "go down", "pull it down", "dip", "let it fall"),
    (1, 0): ("go right", "scoot right", "veer right", "step right", "reach further right", "drift right", "bear right"),
    (-1, 0): ("go left", "scoot left", "veer left", "step left", "reach further left", "drift left", "bear left"),
}
"""Verbs that name a direction by themselves."""

STAY = ("stay", "stay there", "stay put", "keep it where it is", "leave it", "leave it as it is", "hold still",
        "hold position", "no change", "that is fine", "that is perfect", "it is good as is", "keep it the same",
        "keep still", "remain in place", "nothing", "it is right where it should be", "leave it alone",
        "good as it is", "fine as is")
"""Phrasings of "stay"."""


def phrasings() -> list[tuple[Direction, str]]:
    """Every prototype: (direction, phrasing), grouped by direction in ``nudge.text.rules.DIRECTIONS`` order."""
    out: list[tuple[Direction, str]] = []
    for d, names in NAMES.items():
        seen = set()
        for verb, name in itertools.product(("",) + VERBS, names):
            text = f"{verb} {name}".strip()
            if text not in seen:
                seen.add(text)
                out.append((d, text))
        for text in OWN_VERBS.get(d, ()):
            if text not in seen:
                seen.add(text)
                out.append((d, text))
    out += [((0, 0), s) for s in STAY]
    return out
