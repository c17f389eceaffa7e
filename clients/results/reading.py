"""How the server reads feedback text: what free text a domain reads at all (:class:`Understanding`, from
Info), what a text parsed to (:class:`ParsedFeedback`), and how one text was read, clause by clause
(:class:`FeedbackReading`; check it before acting on an answer).
"""

from __future__ import annotations

from dataclasses import dataclass

from clients.results.ask import Ask, ask_in
from nudge.v1 import nudge_pb2 as pb


@dataclass(frozen=True, eq=False)
class Understanding:
    """What free text a server reads for a domain (its FeedbackUnderstanding)."""

    # False: only the grammar's words are read (no sentence encoder)
    encoder: bool
    # the encoder's export id, e.g. "text-1a2b3c4d5e6f" ("" without one)
    encoder_version: str
    # below these a direction phrase is refused with the nearest readings
    threshold: float
    min_similarity: float
    # size class -> (λ, its words)
    sizes: dict
    # words that reverse a clause, and phrases refused because they need an earlier feedback
    reversing: tuple[str, ...]
    needs_context: tuple[str, ...]
    max_words: int
    max_clauses: int
    # moves carry a number of cells (nav2d) rather than a step scaled by λ
    sized_moves: bool


@dataclass(frozen=True, eq=False)
class ParsedFeedback:
    # the canonical text of the parsed label, e.g. "reach higher"
    text: str
    # (group, word) per group, e.g. (("x", "none"), ("y", "up"))
    words: tuple[tuple[str, str], ...]

    def as_dict(self) -> dict[str, str]:
        return dict(self.words)


@dataclass(frozen=True, eq=False)
class ClauseReading:
    # the clause as read (lower case) and the phrase its direction came from
    text: str
    phrase: str
    # e.g. "up", "to the left", "stay"; "" for a negated clause
    direction: str
    lam: float
    size: str
    reversed: bool
    negated: bool
    confidence: float
    # "grammar", "rules" or "encoder"
    path: str


@dataclass(frozen=True, eq=False)
class FeedbackReading:
    """How the server read a feedback text (check it before acting on the answer)."""

    # canonical text of the label read, e.g. "move up and to the left"
    label_text: str
    # λ applied along the label's feedback vector (1 = the plain step)
    lam: float
    # small, plain, large or mixed
    size: str
    # the size words that set λ, as written
    size_words: tuple[str, ...]
    # 1 for the grammar, the rules and a structured ask; the encoder's calibrated probability otherwise
    confidence: float
    # "grammar", "rules", "encoder", or "ask" (no text: the request sent a structured ask)
    path: str
    clauses: tuple[ClauseReading, ...]
    # what the rules did, e.g. "'less' reverses the direction"
    notes: tuple[str, ...]
    # what will be executed, in display units: sized, or a direction at `steps` one-step sizes (whose dx, dy
    # hold that nominal step); None from a server from before asks
    ask: Ask | None = None
    # every word was read from the grammar's or the rules' own tables (nothing passed over, guessed or read
    # by the encoder)
    exact: bool = False


# ---- wire -> results -------------------------------------------------------------------------------------

PATH_NAMES = {pb.READING_PATH_GRAMMAR: "grammar", pb.READING_PATH_RULES: "rules", pb.READING_PATH_ENCODER: "encoder",
              pb.READING_PATH_ASK: "ask", pb.READING_PATH_CONVERSATION: "conversation"}


def understanding_of(d: pb.DomainInfo) -> Understanding | None:
    """A domain's understanding; None from a server that does not say."""
    if not d.HasField("understanding"):
        return None
    u = d.understanding
    return Understanding(u.encoder, u.encoder_version, u.threshold, u.min_similarity,
                         {s.name: (getattr(s, "lambda"), tuple(s.words)) for s in u.sizes}, tuple(u.reversing),
                         tuple(u.needs_context), u.max_words, u.max_clauses, u.sized_moves)


def feedback_of(p: pb.ParsedFeedback) -> ParsedFeedback:
    return ParsedFeedback(p.text, tuple((w.group, w.word) for w in p.words))


def reading_of(msg) -> FeedbackReading | None:
    """A response's ``reading`` field -> FeedbackReading; None when unset."""
    if not msg.HasField("reading"):
        return None
    r = msg.reading
    return FeedbackReading(
        label_text=r.label_text, lam=getattr(r, "lambda"), size=r.size, size_words=tuple(r.size_words),
        confidence=r.confidence, path=PATH_NAMES.get(r.path, "unknown"), notes=tuple(r.notes),
        ask=ask_in(r, "ask"), exact=r.exact,
        clauses=tuple(ClauseReading(c.text, c.phrase, c.direction, getattr(c, "lambda"), c.size, c.reversed, c.negated,
                                    c.confidence, PATH_NAMES.get(c.path, "unknown")) for c in r.clauses))
