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

from dataclasses import dataclass
from typing import TYPE_CHECKING

from nudge.text import sizes as mag
from nudge.domains import Domain
from nudge.errors import InvalidInput
from nudge.feedback import Move
from nudge.text.rules import WORDS_OF, ClauseReading, Direction, NotADirection, PhraseReading, Unsure, read_text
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


class Reader:
    def __init__(self, domain: Domain, encoder: TextEncoder | None):
        self.domain = domain
        self.encoder = encoder

    def read(self, text: str) -> Reading:
        d = self.domain
        try:
            grammar = d.parse(text)
        except InvalidInput as e:
            grammar, grammar_error = None, e
        try:
            tr = read_text(text, lambda phrase: self._phrase(phrase, text), sized=d.sized_moves,
                           grammar_read=grammar is not None,
                           is_word=None if self.encoder is None else self.encoder.is_word)
            label = d.label_of_moves(tr.moves)
        except InvalidInput:
            if grammar is None:
                if self.encoder is None:
                    raise grammar_error from None
                raise
            return Reading(grammar, ((grammar, 1.0),), mag.PLAIN, (), 1.0, "grammar",
                           notes=("read by the grammar; the rules could not read its size words",))
        if grammar is not None and label != grammar:
            return Reading(grammar, ((grammar, 1.0),), mag.PLAIN, (), 1.0, "grammar",
                           notes=("read by the grammar; the rules read it differently and were set aside",))
        active = [c for c in tr.clauses if c.moves]
        sizes = {c.clause.size for c in active} or {mag.PLAIN}
        lams = {c.lam for c in active} or {1.0}
        if len(lams) == 1:
            parts = ((label, lams.pop()),)
        else:
            parts = tuple((d.label_of_moves(c.moves), c.lam) for c in active)
        return Reading(label, parts, sizes.pop() if len(sizes) == 1 else "mixed", tr.size_words, tr.confidence,
                       tr.path, tr.clauses, tr.notes)

    def _phrase(self, phrase: str, text: str) -> PhraseReading:
        if self.encoder is None:
            self.domain.parse(text)  # raises the grammar's own error (unknown word, with the vocabulary)
            raise InvalidInput(f"cannot read {phrase!r}: this server has no sentence encoder (artifacts/text)")
        try:
            return self.encoder.read(phrase)
        except Unsure as e:
            options = " or ".join(repr(self.render(d)) for d, _ in e.nearest)
            why = ("it is like no direction phrase" if e.measure == "similarity" else "no direction stands out")
            error = NotADirection if e.measure == "similarity" else InvalidInput
            raise error(f"could not read {phrase!r} in {text!r} as a direction ({why}: {e.measure} "
                               f"{e.confidence:.2f} < {e.threshold:.2f}); did you mean {options}?") from None

    def render(self, direction: Direction) -> str:
        """A direction in the domain's canonical words ("reach higher"; nav2d: "move 1 up")."""
        moves = [Move(WORDS_OF[s][axis], 1 if self.domain.sized_moves else None)
                 for axis, s in enumerate(direction) if s]
        return self.domain.render(self.domain.label_of_moves(moves)) if direction != (0, 0) else "stay"
