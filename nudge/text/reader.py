"""How the service reads a feedback text: the grammar first, then the rules with the sentence encoder.

1. The domain's grammar (:meth:`nudge.domains.Domain.parse`) is the exact path: a text it reads keeps the
   label it has always had. Its size words, which the grammar drops, now set λ (:mod:`nudge.text.sizes`),
   when the rules read the same label (they always do for the grammar's own words; if ever not, the
   grammar's label stands at λ = 1).
2. Any other text goes through :func:`nudge.text.rules.read_text`; a direction phrase the lexicon cannot read
   is read by :class:`nudge.text.encoder.TextEncoder`. Below its threshold the answer is
   INVALID_ARGUMENT naming the nearest readings in the domain's own words ("did you mean 'reach higher'
   or 'move up and to the right'?").
3. Without an encoder (no ``artifacts/text/``), text the grammar cannot read fails as it always has.

A :class:`Reading` says how the text was read: label, λ, size words, confidence and path; ``parts`` lists
the (label, λ) terms whose feedback vectors the engine sums (one term unless clauses differ in size:
"higher, and a bit to the left" is E_l(up) + 0.5 E_l(left)).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from nudge.asks import Ask, decompose
from nudge.domains import Domain
from nudge.errors import InvalidInput
from nudge.feedback import MAX_NUMBER_DIGITS, Move, clip
from nudge.text import sizes as mag
from nudge.text.quantities import Prepared, prepare, token
from nudge.text.rules import (WORDS_OF, ClauseReading, Direction, Doubtful, NotADirection, PhraseReading, Unsure,
                              read_text)
from nudge.vocab import Label

if TYPE_CHECKING:  # the engine imports this module; onnxruntime loads only with the encoder
    from nudge.text.encoder import TextEncoder


@dataclass(frozen=True)
class Reading:
    # the label read
    label: Label
    # (label, λ) terms whose E_l the engine sums into the feedback vector
    parts: tuple[tuple[Label, float], ...]
    # small, plain, large, or mixed (clauses of different sizes)
    size: str
    # the size words that set λ, as written ("a bit", "much")
    size_words: tuple[str, ...]
    # 1.0 for the grammar and the lexicon; the encoder's calibrated probability (product over clauses)
    confidence: float
    # "grammar", "rules" or "encoder"
    path: str
    # the clauses, as the rules read them (empty when the grammar's label stood alone)
    clauses: tuple[ClauseReading, ...] = ()
    # what the rules did, for people
    notes: tuple[str, ...] = ()
    # the change asked for, in the domain's display unit: what Adjust executes (nudge.asks)
    ask: Ask | None = None
    # every word was read by the grammar or the rules' own tables: no word passed over, guessed or encoded
    exact: bool = True


LONG_NUMBER = re.compile(rf"\d{{{MAX_NUMBER_DIGITS + 1},}}")
STRICT_CONFIDENCE = 0.9
"""Least confidence a reading needs when a request asks for strict reading (and is not exact)."""


class Reader:
    def __init__(self, domain: Domain, encoder: TextEncoder | None):
        self.domain = domain
        self.encoder = encoder
        # one unsized feedback step along an axis, in display units (reacher 5 cm, nav2d 1 cell)
        self.step = float(np.linalg.norm(domain.direction_of(domain.label_of_moves([Move("right", 1)])))
                          * domain.display_scale)
        # the longest change any start allows, in display units: the workspace's diameter
        outline = np.asarray(domain.workspace(), np.float64)
        self.reach = float(np.max(np.linalg.norm(outline[:, None] - outline[None], axis=-1))) * domain.display_scale
        self.extent = tuple(float(v) * domain.display_scale for v in np.ptp(outline, axis=0))

    def read(self, text: str) -> Reading:
        self._check_numbers(text)
        prepared = prepare(text, point=self.domain.plane_point)
        try:
            return self._read(text, prepared)
        except InvalidInput as e:
            # messages quote the caller's own words, never the rules' tokens
            if e.args and isinstance(e.args[0], str):
                e.args = (_restore(e.args[0], prepared),) + e.args[1:]
            raise

    def _read(self, text: str, prepared: Prepared) -> Reading:
        d = self.domain
        grammar = None
        if not prepared.changed:
            try:
                grammar = d.parse(text)
            except InvalidInput:
                pass
        try:
            tr = read_text(prepared.text, lambda phrase: self._phrase(phrase, text), sized=d.sized_moves,
                           grammar_read=grammar is not None,
                           is_word=None if self.encoder is None else self.encoder.is_word,
                           quantities=prepared.quantities, step=self.step)
            label = d.label_of_moves(tr.moves)
        except InvalidInput:
            # the rules' refusal stands over the grammar's word-by-word reading ("more of the same" needs an
            # earlier feedback; the grammar would read "same" as stay)
            raise
        disagree = grammar is not None and label != grammar
        self._check_passed_over(tr, text)
        active = [c for c in tr.clauses if c.moves]
        sizes = {c.clause.size for c in active} or {mag.PLAIN}
        lams = {c.lam for c in active} or {1.0}
        ask = tr.ask
        if ask is not None and ask.sized:
            self.check_reach(ask, repr(text))
        if ask is not None and ask.sized and not d.sized_moves:
            parts = decompose(d, ask)
            label = parts[0][0] if parts else label
        elif len(lams) == 1:
            parts = ((label, lams.pop()),)
        else:
            parts = tuple((d.label_of_moves(c.moves), c.lam) for c in active)
        exact = tr.path != "encoder" and not any(c.passed_over for c in tr.clauses) and not any(
            "read as" in n for n in tr.notes)
        clauses = tuple(replace(c, clause=replace(c.clause, text=_restore(c.clause.text, prepared),
                                                  phrase=_restore(c.clause.phrase, prepared))) for c in tr.clauses)
        notes = tuple(_restore(n, prepared) for n in tr.notes)
        if disagree:
            # the grammar reads words one by one ("right by 2 and up" gives the 2 to "up"); the rules read
            # clauses, and stand
            notes += (f"the word-by-word grammar reads {d.render(grammar)!r}; the clauses' reading stands",)
        if ask is not None and not ask.sized and ask.length > 0:
            size = f"{ask.length:.0f}" if d.sized_moves else f"{ask.length:.1f}"
            notes += (f"no size named: {ask.steps:g} feedback step{'s' * (ask.steps != 1)} (nominally {size} "
                      f"{d.display_unit}; Info's step_sizes has each direction's); name a distance to have it met "
                      "to tolerance",)
        return Reading(label, parts, sizes.pop() if len(sizes) == 1 else "mixed", tr.size_words, tr.confidence,
                       tr.path, clauses, notes, ask, exact)

    def _check_numbers(self, text: str) -> None:
        """A number of more digits than any size has is refused before it is parsed (Python's int parsing
        has a digit limit; no move needs five digits)."""
        m = LONG_NUMBER.search(text) if isinstance(text, str) else None
        if m is not None:
            d = self.domain
            accepted = (f"0..{self.extent[0]:.0f} {d.display_unit}" if d.sized_moves else
                        f"at most {self.reach:.0f} {d.display_unit} with its unit")
            raise InvalidInput(f"the number {clip(m.group(0), 12)} has {len(m.group(0))} digits; a move's size must be "
                               f"{accepted}, e.g. {d.examples[0]!r}")

    def check_reach(self, ask: Ask, what: str) -> None:
        """A sized ask no start allows (longer than the workspace is across, or wider along an axis) is
        refused before anything runs."""
        d = self.domain
        if ask.length > self.reach + 1e-9 or abs(ask.dx) > self.extent[0] + 1e-9 or abs(ask.dy) > self.extent[1] + 1e-9:
            raise InvalidInput(f"{what} asks for {ask.length:.3g} {d.display_unit}, more than the {d.plane_point} can "
                               f"move from any start (the workspace is {self.reach:.3g} {d.display_unit} across, "
                               f"{self.extent[0]:.3g} by {self.extent[1]:.3g} along x and y)")

    def _check_passed_over(self, tr, text: str) -> None:
        """A clause whose direction words were read among words the lexicon does not know ("toward the
        positive x axis") is read by the encoder too: when the encoder reads another direction confidently,
        the text is refused with both readings, never executed on either."""
        if self.encoder is None:
            return
        for c in tr.clauses:
            if not c.passed_over:
                continue
            try:
                r = self.encoder.read(c.clause.phrase)
            except (Unsure, InvalidInput):
                continue
            own = c.direction if c.clause.reversed == (c.clause.sign < 0) else (-c.direction[0], -c.direction[1])
            if r.direction != own and r.direction != (0, 0):
                raise InvalidInput(
                    f"{c.clause.phrase!r} in {text!r} is unclear: its words {', '.join(map(repr, c.passed_over))} are "
                    f"unknown, the direction words say {self.render(own)!r} and the sentence encoder reads "
                    f"{self.render(r.direction)!r}; did you mean {self.render(own)!r} or {self.render(r.direction)!r}?")

    def _phrase(self, phrase: str, text: str) -> PhraseReading:
        if self.encoder is None:
            self.domain.parse(text)  # raises the grammar's own error (unknown word, with the vocabulary)
            raise InvalidInput(f"cannot read {phrase!r}: this server has no sentence encoder (artifacts/text)")
        try:
            return self.encoder.read(phrase)
        except Unsure as e:
            options = " or ".join(repr(self.render(d)) for d, _ in e.nearest)
            why = ("it is like no direction phrase" if e.measure == "similarity" else "no direction stands out")
            error = NotADirection if e.measure == "similarity" else Doubtful
            raise error(f"could not read {phrase!r} in {text!r} as a direction ({why}: {e.measure} "
                        f"{e.confidence:.2f} < {e.threshold:.2f}); did you mean {options}?", e.similarity) from None

    def render(self, direction: Direction) -> str:
        """A direction in the domain's canonical words ("reach higher"; nav2d: "move 1 up")."""
        moves = [Move(WORDS_OF[s][axis], 1 if self.domain.sized_moves else None)
                 for axis, s in enumerate(direction) if s]
        return self.domain.render(self.domain.label_of_moves(moves)) if direction != (0, 0) else "stay"


def _restore(s: str, prepared: Prepared) -> str:
    """The rules' quantity and axis tokens back into the caller's words."""
    for i, q in enumerate(prepared.quantities):
        s = s.replace(token(i), q.text)
    return s.replace("xaxis", "x").replace("yaxis", "y")
