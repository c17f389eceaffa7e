"""A conversation's turn, as an Adjust answer returns it (``AdjustResult.turn``): how the turn was read
against the turns before it, its own change and the total since the start, and the behaviour it executed,
where the next turn starts. Changes are in the domain's display unit (reacher cm, nav2d cells).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from clients.arrays import from_tensor
from clients.results.ask import Ask, ask_of
from nudge.v1 import nudge_pb2 as pb

KIND_NAMES = {v.number: v.name.removeprefix("TURN_KIND_").lower() for v in pb.TurnKind.DESCRIPTOR.values
              if v.number != pb.TURN_KIND_UNSPECIFIED}
"""The wire's TurnKind -> its name ("more", "undo", ...), from the proto itself."""


@dataclass(frozen=True, eq=False)
class TurnResult:
    # what the turn said ("" for a structured ask)
    feedback: str
    # "new", "more", "less", "undo", "restart" or "replace"
    kind: str
    # how it was read in terms of the history: "the last change again: 3.0 cm left (turn 1 asked ...)"
    read_as: str
    # the turn's own change from the behaviour it started from
    ask: Ask
    # the change since the conversation's start it aimed for (sized: a target; unsized: as measured)
    intended_total: Ask
    # the measured change since the start after it
    total: Ask
    # (length, state_dim) the behaviour it executed (realized when verified): the next turn starts here
    executed: np.ndarray
    # the turns (1-based) it refers to
    refers_to: tuple[int, ...]
    # None: not verified; else whether it passed
    passed: bool | None
    # the behaviour its change started from: 0 the start, k what turn k executed
    started_from: int


def turn_of(t: pb.Turn) -> TurnResult:
    return TurnResult(t.feedback, KIND_NAMES.get(t.kind, "unknown"), t.read_as, ask_of(t.ask),
                      ask_of(t.intended_total), ask_of(t.total), from_tensor(t.executed), tuple(t.refers_to),
                      t.passed if t.verified else None, t.started_from)


def turn_in(msg) -> TurnResult | None:
    """``msg``'s ``turn``; None outside a conversation (or from an older server)."""
    return turn_of(msg.turn) if msg.HasField("turn") else None
