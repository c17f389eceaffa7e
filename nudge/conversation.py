"""A conversation: turns of feedback, each read as a change relative to the turns before it.

People and agents correct in turns ("reach higher" ... "a bit more" ... "no, I meant left" ... "undo").
The server keeps nothing between calls: the client keeps the turns (every answer returns its
:class:`Turn`) and sends them back with the next request, so any replica answers any turn. This module
holds what a turn is, the bounds on a history and its checks; :mod:`nudge.text.turns` reads a turn's words
against it, and ``service.turns`` executes it.

What a turn records, in the domain's display unit (reacher cm, nav2d cells):

==============  ===========================================================================================
 field           meaning
==============  ===========================================================================================
 ask             the turn's own change from the behaviour it started from ("again" repeats it, "less"
                 takes some of it back, "no, I meant left" replaces it)
 intended        the change since the start the turn aimed for: a target when sized (the next sized turn
                 aims at it plus its own change, so that realization errors do not add up), else what was
                 measured after it
 executed        the behaviour the turn executed (realized states when verified, else decoded): the next
                 turn starts there
 total           the measured change since the start after the turn
==============  ===========================================================================================

Behaviours are numbered as the turns are: behaviour 0 is the start, behaviour k what turn k executed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nudge.asks import Ask
from nudge.errors import InvalidInput

MAX_TURNS = 32
"""Most earlier turns one request may carry: a correction dialogue runs to a handful of turns; past this a
caller starts anew from the last executed behaviour (which keeps everything but the turn numbers)."""
MAX_CONVERSATION_BYTES = 256 * 1024
"""Largest encoded conversation a request may carry: 32 reacher turns (a 51 x 4 float32 behaviour each,
about 1 KB with its texts) take about 40 KB, so this leaves room for long texts and nav2d's 61 x 2 paths,
and stays far below the message limit."""
START_TOLERANCE = 1e-3
"""Largest difference (in the layout's own units) between the first state of the request's trajectory and
the conversation's start: anchored turns keep the first state, so more means another behaviour's history."""

KINDS = ("new", "more", "less", "undo", "restart", "replace")
"""How a turn refers to the turns before it (nudge.v1.TurnKind)."""


@dataclass(frozen=True)
class Turn:
    # the domain the turn ran in
    domain: str
    # what the turn said ("" for a structured ask)
    feedback: str
    # the turn's own change from the behaviour it started from, display units
    ask: Ask
    # the change since the start it aimed for (sized: a target; unsized: as measured)
    intended: Ask
    # (T, S) the behaviour it executed: realized when verified, else decoded
    executed: np.ndarray
    # one of KINDS
    kind: str = "new"
    # how it was read in terms of the history, for people
    read_as: str = ""
    # the turns (1-based) it refers to
    refers_to: tuple[int, ...] = ()
    # the measured change since the start after it, display units
    total: Ask | None = None
    # None: not verified; else whether the verification passed
    passed: bool | None = None
    # the behaviour its change started from: 0 the start, k what turn k executed
    started_from: int = 0


@dataclass(frozen=True)
class Conversation:
    # (T, S) the behaviour the conversation started from
    start: np.ndarray
    # the earlier turns, oldest first
    turns: tuple[Turn, ...] = ()

    def behaviour(self, k: int) -> np.ndarray:
        """Behaviour ``k``: 0 the start, k what turn k executed."""
        return self.start if k == 0 else self.turns[k - 1].executed

    @property
    def last(self) -> Turn | None:
        return self.turns[-1] if self.turns else None

    def intended_after(self, k: int) -> Ask:
        """The change since the start aimed for after turn ``k`` (none after turn 0)."""
        return Ask(0.0, 0.0, sized=True) if k == 0 else self.turns[k - 1].intended


def check_bounds(turns: int, encoded_bytes: int, *, max_turns: int = MAX_TURNS,
                 max_bytes: int = MAX_CONVERSATION_BYTES) -> None:
    """A conversation within the bounds Info states, checked before anything of it is decoded."""
    if turns > max_turns:
        raise InvalidInput(f"the conversation carries {turns} earlier turns; at most {max_turns} "
                           f"(Info: limits.max_turns): start a new conversation from the last turn's executed "
                           "behaviour")
    if encoded_bytes > max_bytes:
        raise InvalidInput(f"the conversation is {encoded_bytes} bytes encoded; at most {max_bytes} "
                           "(Info: limits.max_conversation_bytes): send fewer turns or shorter texts")


def check(conv: Conversation, *, domain: str, shape: tuple[int, ...], trajectory: np.ndarray) -> None:
    """A request's conversation fits it: every turn of this domain, every behaviour in the layout's shape,
    and the request's trajectory starting where the conversation started. Each error names what was
    expected."""
    if conv.start.shape != tuple(shape):
        raise InvalidInput(f"conversation.start has shape {list(conv.start.shape)}; expected {list(shape)} "
                           f"(domain {domain!r}): this history belongs to another trajectory layout")
    for k, t in enumerate(conv.turns, 1):
        if t.domain and t.domain != domain:
            raise InvalidInput(f"conversation turn {k} ran in domain {t.domain!r}, and this request is for "
                               f"{domain!r}: a conversation stays in one domain")
        if t.executed.shape != tuple(shape):
            raise InvalidInput(f"conversation turn {k}'s executed behaviour has shape {list(t.executed.shape)}; "
                               f"expected {list(shape)} (domain {domain!r})")
        if not 0 <= t.started_from < k:
            raise InvalidInput(f"conversation turn {k} started from behaviour {t.started_from}; expected 0 (the start) "
                               f"to {k - 1}: send the turn as its answer returned it")
        for name, a in (("ask", t.ask), ("intended_total", t.intended)):
            if not (math.isfinite(a.dx) and math.isfinite(a.dy) and math.isfinite(a.steps)):
                raise InvalidInput(f"conversation turn {k}'s {name} is not finite ({a.dx}, {a.dy}); send the "
                                   "turn as its answer returned it")
    gap = float(np.max(np.abs(trajectory[0].astype(np.float64) - conv.start[0]))) if len(trajectory) else 0.0
    if gap > START_TOLERANCE:
        raise InvalidInput(f"the trajectory's first state differs from the conversation's start by {gap:.3g} "
                           f"(at most {START_TOLERANCE:g}): every turn starts where the conversation started, "
                           "so this history belongs to another behaviour")
