"""Reading feedback as people and language models write it: the rules around the grammar.

The grammar (:mod:`nudge.feedback`) reads a fixed word list exactly and stays the first, exact path. Text
it cannot read goes through these rules, which split it and take out what the grammar has no words for:

1. **Clauses**: ``,`` ``;`` ``.`` and the words "and", "then", "but", "plus" split a text ("higher, and a
   bit to the left" is two clauses). Each clause gets one direction; clauses on the same axis must agree.
2. **Context**: "the opposite way", "undo that", "as before" refer to an earlier feedback, which a
   stateless server does not have: rejected, saying so (:data:`NEEDS_CONTEXT`).
3. **Numbers** (domains whose moves have sizes, nav2d): digits, number words up to thirty, "a couple", "a
   few", and relative phrases ("a bit more than 5" = 6, :data:`nudge.text.sizes.RELATIVE`).
4. **Size words** -> a size class and λ (:mod:`nudge.text.sizes`).
5. **Corrections** reverse the clause's direction: "less to the right" is left (a small move unless a size
   is named), "you went too high" and "overshot to the left" are down and right (:data:`REVERSING`).
6. **Negation**: "don't go left" says what not to do; it is dropped when another clause names a
   direction ("not left, right"), and rejected when it is all the text says.
7. What is left of a clause is its **direction phrase**, read by :func:`lexicon_direction` when every word
   is a direction word or a filler (after correcting typos of direction words), else by the sentence
   encoder (``nudge.text.encoder``), which the caller hands in as ``read_phrase``.

Bounded cost: a text of more than :data:`MAX_WORDS` words or :data:`MAX_CLAUSES` clauses is rejected
before anything is encoded.
"""

from __future__ import annotations

import difflib
import functools
import re
from collections import Counter
from dataclasses import dataclass, field
from typing import Callable

from nudge.text import sizes as mag
from nudge.errors import InvalidInput
from nudge.feedback import FILLER, NUMBER_WORDS, STAY, SYNONYMS, Move

MAX_WORDS = 48
"""Longest feedback read, in words: feedback is a sentence or two; past this it is a document."""
MAX_CLAUSES = 4
"""Most clauses one feedback may have (each one is at most one encoder row)."""

Direction = tuple[int, int]
"""(dx, dy), each -1, 0 or 1: the sign of the change asked for along x (right +) and y (up +)."""
DIRECTIONS: tuple[Direction, ...] = ((0, 1), (0, -1), (1, 0), (-1, 0), (1, 1), (-1, 1), (1, -1), (-1, -1), (0, 0))
"""The nine directions a clause can name (the last one is "stay")."""
WORDS_OF = {1: ("right", "up"), -1: ("left", "down")}


def direction_name(d: Direction) -> str:
    """(1, 1) -> "up and to the right": the reacher's wording, used in messages of both domains."""
    dx, dy = d
    parts = ([("up" if dy > 0 else "down")] if dy else []) + ([f"to the {'right' if dx > 0 else 'left'}"] if dx else [])
    return " and ".join(parts).removeprefix("to the ") if len(parts) == 1 else " and ".join(parts) or "stay"


CLAUSE_BREAK = re.compile(r"[,;.!?:]+|\b(?:and then|and|then|but|plus|while|also)\b")
CONJUNCTION_ONLY = frozenset({"and", "then", "but", "plus", "while", "also", "and then"})

NEEDS_CONTEXT = ("opposite", "other way", "reverse", "undo", "as before", "like before", "last time",
                 "previous", "where it was", "go back", "the way it was", "same as", "other direction")
"""Phrases that only mean something relative to an earlier feedback."""

REVERSING = {"too much": mag.PLAIN, "too far": mag.PLAIN, "too": mag.PLAIN, "overshot": mag.PLAIN,
             "overshoot": mag.PLAIN, "overshooting": mag.PLAIN, "went past": mag.PLAIN, "not so": mag.SMALL,
             "not as": mag.SMALL, "not quite so": mag.SMALL, "not that": mag.SMALL,
             "not so far": mag.SMALL, "not as far": mag.SMALL, "not that far": mag.SMALL, "not so much": mag.SMALL,
             "less": mag.SMALL,
             "less far": mag.SMALL, "back off from": mag.SMALL, "away from": mag.PLAIN}
"""Corrections: each reverses its clause's direction, with the size it implies when no size word is
named ("less to the right" undoes a little of a right move; "you went too high" asks for a plain step down)."""

STAY_PHRASES = ("no change", "do not move", "do not change", "leave it", "keep it", "is fine", "is good",
                "is perfect", "as it is", "as is", "stay put", "hold still", "already reaches", "do nothing")
"""A clause holding one of these asks to stay, whatever else it says ("no change is needed")."""

NEGATING = ("do not", "dont", "don t", "not", "never", "no more", "stop going", "stop moving", "without",
            "avoid", "no", "instead of", "rather than", "except", "anything but")
"""A clause with one of these says what not to do."""

NUMBER_PHRASES = {"a couple of": 2, "a couple": 2, "couple of": 2, "a few": 3, "few": 3, "several": 4,
                  "a dozen": 12, "half a dozen": 6, "a single": 1, "single": 1}
"""Counts in words beyond the grammar's number words (nav2d only)."""

COURTESY = frozenset(
    "please could can would will you i we want need like it its is was be should just maybe perhaps kindly "
    "thanks thank hey ok okay so that this lets let us me went were are am do does did make have has "
    "needs needed bit an end effector target point position goal final could you'd i'd that's now slightly "
    "robot agent position spot there here way can't one".split()
) | FILLER
"""Words the lexicon may drop: politeness, pronouns, auxiliaries, the grammar's own fillers."""

TYPO_CUTOFF = 0.8
"""difflib ratio from which an unknown word is read as a direction word ("rigth" -> "right")."""
_NOT_SIZES = tuple(w for w in mag.SIZE_WORDS if w.startswith("not "))
TYPO_MIN_LETTERS = 4
"""Shorter words are never corrected: at three letters one edit reaches too many words."""
MAX_TYPOS = 8
"""Unknown words per clause tried as typos (each costs a distance to every candidate word): bounds the cost
of a text of made-up words."""

IsWord = Callable[[str], bool]
"""A dictionary: True for a real word ("lift"), which is never corrected into a direction word ("left")."""


@functools.lru_cache(maxsize=1024)
def _letters(word: str) -> Counter:
    return Counter(word)


def edit_distance(a: str, b: str) -> int:
    """Optimal string alignment distance: insertions, deletions, substitutions and adjacent swaps."""
    d = [[0] * (len(b) + 1) for _ in range(len(a) + 1)]
    for i in range(len(a) + 1):
        d[i][0] = i
    for j in range(len(b) + 1):
        d[0][j] = j
    for i in range(1, len(a) + 1):
        for j in range(1, len(b) + 1):
            cost = a[i - 1] != b[j - 1]
            d[i][j] = min(d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost)
            if i > 1 and j > 1 and a[i - 1] == b[j - 2] and a[i - 2] == b[j - 1]:
                d[i][j] = min(d[i][j], d[i - 2][j - 2] + 1)
    return d[-1][-1]


def correct_typos(tokens: list[str], is_word: IsWord, known: frozenset[str], words_read: frozenset[str] = frozenset()
                  ) -> tuple[list[str], list[str]]:
    """Tokens that are no word of the dictionary nor of ``words_read`` (every word the rules know) and one
    edit (two from seven letters) from exactly one nearest word of ``known`` become that word ->
    (tokens, notes)."""
    out, notes = [], []
    tried = 0
    for tok in tokens:
        if (tok in known or tok in words_read or len(tok) < TYPO_MIN_LETTERS or tok.isdigit() or is_word(tok)
                or tried >= MAX_TYPOS):
            out.append(tok)
            continue
        tried += 1
        limit = 2 if len(tok) >= 7 else 1
        letters = Counter(tok)
        # k edits change the letter counts by at most 2k: a cheap test before the quadratic distance
        dist = {w: edit_distance(tok, w) for w in known if abs(len(w) - len(tok)) <= limit
                and sum(((letters - _letters(w)) + (_letters(w) - letters)).values()) <= 2 * limit}
        best = min(dist.values(), default=limit + 1)
        nearest = [w for w, v in dist.items() if v == best]
        if best <= limit and len(nearest) == 1:
            notes.append(f"{tok!r} read as {nearest[0]!r}")
            out.append(nearest[0])
        else:
            out.append(tok)
    return out, notes


class Unsure(InvalidInput):
    """A phrase the encoder cannot read confidently (INVALID_ARGUMENT): the message names the nearest
    readings; ``nudge.text.reader`` words them in the domain's canonical texts."""

    def __init__(self, phrase: str, confidence: float, threshold: float, nearest: tuple[tuple[Direction, float], ...],
                 measure: str = "confidence"):
        # measure: "confidence" (the best direction's probability) or "similarity" (its score: the phrase is
        # like no direction phrase at all)
        self.phrase, self.confidence, self.threshold, self.nearest = phrase, confidence, threshold, nearest
        self.measure = measure
        super().__init__(f"cannot read {phrase!r} confidently ({measure} {confidence:.2f} < {threshold:.2f})")


class NotADirection(InvalidInput):
    """A phrase about no direction at all (``read_phrase`` raises it): passed over as commentary when
    another clause of the text names a direction ("Based on the trajectory, move slightly up")."""


@dataclass(frozen=True)
class PhraseReading:
    """What a direction phrase was read as."""

    # (dx, dy)
    direction: Direction
    # 1.0 for the lexicon; the encoder's calibrated probability otherwise
    confidence: float
    # "grammar", "rules" or "encoder"
    path: str
    # the next most likely directions with their probabilities (encoder only), best first
    alternatives: tuple[tuple[Direction, float], ...] = ()


ReadPhrase = Callable[[str], PhraseReading]
"""A direction phrase -> its reading; raises InvalidInput when it cannot be read confidently."""


@dataclass(frozen=True)
class Clause:
    # the clause as written (lower case)
    text: str
    # what is left after size words, corrections, negation and numbers are taken out
    phrase: str
    # the size class (nudge.text.sizes) and the words that set it
    size: str
    size_words: tuple[str, ...]
    # a correction reversed the direction (the words that did it in ``notes``)
    reversed: bool
    # the clause says what not to do
    negated: bool
    # nav2d: cells named (None = none named)
    count: int | None
    # what the rules did, for people: "'less' reverses the direction"
    notes: tuple[str, ...] = ()


@dataclass(frozen=True)
class ClauseReading:
    clause: Clause
    # the direction asked for, after any reversal
    direction: Direction
    # the moves it makes (nudge.feedback.Move); empty for "stay" or a negated clause
    moves: tuple[Move, ...]
    # λ this clause asks for (nudge.text.sizes)
    lam: float
    confidence: float
    path: str


@dataclass(frozen=True)
class TextReading:
    """A whole feedback text, read: the domain turns its moves into a label."""

    clauses: tuple[ClauseReading, ...]
    # the moves of every clause that is not negated, one per axis at most
    moves: tuple[Move, ...]
    # product of the clauses' confidences
    confidence: float
    # "grammar" when the grammar read the text, "encoder" when any clause needed it, else "rules"
    path: str
    notes: tuple[str, ...] = field(default_factory=tuple)

    @property
    def size_words(self) -> tuple[str, ...]:
        return tuple(w for c in self.clauses for w in c.clause.size_words)


def words(text: str) -> list[str]:
    """Lower-case words and numbers; "don't" -> "do not"."""
    t = text.lower().replace("\u2019", "'").replace("n't", " not").replace("'", " ")
    return re.findall(r"[a-z]+|\d+", t)


def clauses_of(text: str) -> list[str]:
    """Split at punctuation and conjunctions; a text of too many words or clauses is rejected."""
    if not isinstance(text, str) or not text.strip():
        raise InvalidInput("feedback text is empty; try for example 'reach higher' or 'move a bit to the left'")
    n = len(words(text))
    if n > MAX_WORDS:
        raise InvalidInput(f"feedback has {n} words; at most {MAX_WORDS} are read (one or two sentences)")
    t = text.lower().replace("\u2019", "'")
    parts = [" ".join(words(p)) for p in CLAUSE_BREAK.split(t) if p and p.strip() not in CONJUNCTION_ONLY]
    parts = [p for p in parts if p]
    if not parts:
        raise InvalidInput(f"feedback {text!r} has no words; try for example 'reach higher'")
    if len(parts) > MAX_CLAUSES:
        raise InvalidInput(f"feedback has {len(parts)} clauses; at most {MAX_CLAUSES} are read")
    return parts


@functools.lru_cache(maxsize=16)
def _longest_first(phrases: tuple[str, ...]) -> tuple[tuple[str, tuple[str, ...]], ...]:
    return tuple((p, tuple(p.split())) for p in sorted(phrases, key=lambda s: -len(s.split())))


def _take(tokens: list[str], phrases: tuple[str, ...]) -> tuple[list[str], list[str]]:
    """Remove every occurrence of the phrases (longest first) from ``tokens`` -> (rest, phrases found)."""
    found, rest = [], list(tokens)
    present = set(rest)
    for p, ws in _longest_first(phrases):
        if ws[0] not in present:
            continue
        ws = list(ws)
        i = 0
        while i + len(ws) <= len(rest):
            if rest[i:i + len(ws)] == ws:
                found.append(p)
                del rest[i:i + len(ws)]
            else:
                i += 1
    return rest, found


def _number(tok: str) -> int | None:
    if tok.isdigit():
        return int(tok)
    return NUMBER_WORDS.get(tok)


@functools.lru_cache(maxsize=1)
def known_words() -> frozenset[str]:
    """Every word of every table the rules read: never taken for a typo."""
    phrases = [*mag.SIZE_WORDS, *mag.RELATIVE, *mag.RELATIVE_DOUBLE, *REVERSING, *NEGATING, *NEEDS_CONTEXT,
               *STAY_PHRASES, *NUMBER_PHRASES]
    return frozenset(w for p in phrases for w in p.split()) | COURTESY | STAY | frozenset(NUMBER_WORDS) | frozenset(
        SYNONYMS)


@functools.lru_cache(maxsize=1)
def correctable() -> frozenset[str]:
    """The words typos are corrected into: direction words and one-word size words."""
    return frozenset(SYNONYMS) | frozenset(w for w in mag.SIZE_WORDS if " " not in w) | {"less", "too"}


def parse_clause(text: str, *, sized: bool, is_word: IsWord | None = None) -> Clause:
    """One clause -> its parts (see the module docstring, steps 2-6). With a dictionary ``is_word``,
    misspelt direction and size words are corrected first ("a littel higher", "lfet")."""
    tokens = text.split()
    typo_notes: list[str] = []
    if is_word is not None:
        tokens, typo_notes = correct_typos(tokens, is_word, correctable(), known_words())
        text = " ".join(tokens)
    joined = f" {text} "
    for p in NEEDS_CONTEXT:
        if f" {p} " in joined:
            raise InvalidInput(f"{p!r} refers to an earlier feedback, which this server does not keep (each call "
                               "stands alone); name the direction instead, e.g. 'move left' or 'reach higher'")
    notes: list[str] = []
    if any(f" {p} " in joined for p in STAY_PHRASES):
        return Clause(text=text, phrase="stay", size=mag.PLAIN, size_words=(), reversed=False, negated=False,
                      count=None, notes=("read as stay",))
    count = None
    if sized:
        tokens, count, notes = _count(tokens)
    # "not too far" is a size; then "too far" is a correction, not the size "far"
    tokens, sizes = _take(tokens, _NOT_SIZES)
    tokens, reversing = _take(tokens, tuple(REVERSING))
    tokens, more = _take(tokens, tuple(mag.SIZE_WORDS))
    sizes += more
    tokens, negating = _take(tokens, tuple(NEGATING))
    if not sized:
        numbers = [t for t in tokens if _number(t) is not None]
        if numbers:
            raise InvalidInput(f"this domain's feedback has no sizes (every move is one fixed step), so {numbers[0]!r} "
                               "cannot be read; say the size in words ('a bit', 'a lot') or try 'reach higher'")
    classes = [mag.SIZE_WORDS[w] for w in sizes] or [REVERSING[w] for w in reversing]
    size = mag.strongest(classes)
    if reversing:
        notes.append(f"{reversing[0]!r} reverses the direction")
    if negating:
        notes.append(f"{negating[0]!r}: says what not to do")
    notes = typo_notes + notes
    return Clause(text=text, phrase=" ".join(tokens), size=size, size_words=tuple(sizes),
                  reversed=bool(reversing) and len(reversing) % 2 == 1, negated=bool(negating) and not reversing,
                  count=count, notes=tuple(notes))


def _count(tokens: list[str]) -> tuple[list[str], int | None, list[str]]:
    """nav2d: take the clause's number (and a relative phrase before it) out of its tokens."""
    tokens, found = _take(tokens, tuple(NUMBER_PHRASES))
    counts = [NUMBER_PHRASES[f] for f in found]
    notes = []
    rest = []
    i = 0
    while i < len(tokens):
        n = _number(tokens[i])
        if n is None:
            rest.append(tokens[i])
        else:
            counts.append(n)
        i += 1
    if len(counts) > 1:
        raise InvalidInput(f"clause {' '.join(tokens)!r} names {len(counts)} numbers; one per direction, e.g. "
                           "'move 7 right and 3 down'")
    if not counts:
        return rest, None, notes
    n = counts[0]
    rest, relative = _take(rest, tuple(mag.RELATIVE) + tuple(mag.RELATIVE_DOUBLE))
    if relative:
        r = relative[0]
        n = 2 * n if r in mag.RELATIVE_DOUBLE else n + mag.RELATIVE[r]
        notes.append(f"{r!r} {counts[0]} -> {n}")
    return rest, max(n, 0), notes


def lexicon_direction(phrase: str, *, keywords: bool = False) -> tuple[Direction | None, str]:
    """A direction phrase -> (direction, path) when every word is a direction word, a stay word or a filler
    (a word close to a direction word counts as that word: path "rules"); (None, "") otherwise. A phrase
    naming both directions of an axis is refused (never handed to the encoder to pick one).

    ``keywords``: other words are passed over instead ("the fingertip should end higher" is up, path
    "rules"), so that a sentence naming its direction in the grammar's words is read by those words."""
    dx = dy = 0
    path = "grammar"
    stay = False
    vocabulary = list(SYNONYMS)
    for tok in phrase.split():
        word = tok
        if tok not in SYNONYMS and tok not in STAY and tok not in COURTESY:
            close = difflib.get_close_matches(tok, vocabulary, n=1, cutoff=TYPO_CUTOFF)
            if not close and keywords:
                path = "rules"
                continue
            if not close:
                return None, ""
            word, path = close[0], "rules"
        if word in STAY:
            stay = True
        elif word in SYNONYMS:
            d = SYNONYMS[word]
            if d in ("right", "left"):
                if dx and dx != (1 if d == "right" else -1):
                    raise InvalidInput(f"{phrase!r} names both left and right; say one")
                dx = 1 if d == "right" else -1
            else:
                if dy and dy != (1 if d == "up" else -1):
                    raise InvalidInput(f"{phrase!r} names both up and down; say one")
                dy = 1 if d == "up" else -1
    if stay and (dx or dy):
        return None, ""
    if not stay and not dx and not dy:
        return None, ""
    return (dx, dy), path


def read_clause(clause: Clause, read_phrase: ReadPhrase, *, sized: bool) -> ClauseReading:
    """A clause -> its direction (lexicon first, then ``read_phrase``), reversed if corrected, and moves."""
    if not clause.phrase and clause.count is not None:
        raise InvalidInput(f"the number {clause.count} in {clause.text!r} is not followed by a direction; "
                           "try 'move 7 right and 3 down'")
    if not clause.phrase:
        raise InvalidInput(f"{clause.text!r} names no direction; try for example 'reach higher' or "
                           "'move a bit to the left'")
    direction, path = lexicon_direction(clause.phrase)
    if direction is None:
        # the grammar's direction words, when the clause has them, over the encoder's open vocabulary
        direction, path = lexicon_direction(clause.phrase, keywords=True)
        if direction == (0, 0):  # a stay word among unknown ones ("still too high") is no reading
            direction = None
    confidence = 1.0
    if direction is None:
        r = read_phrase(clause.phrase)
        direction, confidence, path = r.direction, r.confidence, r.path
    if path == "grammar" and (clause.size_words or clause.reversed or clause.negated or clause.count is not None):
        path = "rules"
    if clause.reversed:
        direction = (-direction[0], -direction[1])
    moves: list[Move] = []
    if not clause.negated:
        for axis, sign in (("x", direction[0]), ("y", direction[1])):
            if sign:
                word = WORDS_OF[sign][0 if axis == "x" else 1]
                count = clause.count if sized else None
                if sized and count is None:
                    count = mag.NAV2D_LARGE_CELLS if clause.size == mag.LARGE else 1
                moves.append(Move(word, count))
    lam = 1.0 if sized else mag.lambda_of(clause.size)
    return ClauseReading(clause, direction, tuple(moves), lam, confidence, path)


def read_text(text: str, read_phrase: ReadPhrase, *, sized: bool, grammar_read: bool = False,
              is_word: IsWord | None = None) -> TextReading:
    """The whole text: clauses read and combined per axis; contradictions and empty readings are
    rejected, saying why. ``grammar_read``: the domain's grammar read this text already (the path is then
    "grammar" for the clauses the lexicon read without any rule). ``is_word``: see :func:`parse_clause`."""
    clauses = [parse_clause(c, sized=sized, is_word=is_word) for c in clauses_of(text)]
    # interjections ("higher, please", "no, lower") have nothing left to read once their words are out
    said = [c for c in clauses if not _empty(c)]
    clauses = _lend_sizes(said or clauses[:1])
    readings, passed_over = [], []
    for c in clauses:
        try:
            readings.append(read_clause(c, read_phrase, sized=sized))
        except NotADirection as e:
            passed_over.append((c, e))
    if not readings:
        raise passed_over[0][1]
    active = [r for r in readings if not r.clause.negated]
    if not active:
        raise InvalidInput(f"feedback {text!r} only says what not to do ({readings[0].clause.notes[-1]}); "
                           "say which way "
                           "to go, e.g. 'move left' or 'a bit higher'")
    staying = [r for r in active if r.direction == (0, 0)]
    if staying and len(staying) < len(active):
        raise InvalidInput(f"feedback {text!r} asks both to stay and to move")
    by_axis: dict[int, ClauseReading] = {}
    moves: list[Move] = []
    notes: list[str] = []
    for i, r in enumerate(active):
        for axis in (0, 1):
            if r.direction[axis]:
                seen = by_axis.get(axis)
                if seen is not None and seen.direction[axis] != r.direction[axis]:
                    raise InvalidInput(f"feedback {text!r} contradicts itself: {seen.clause.text!r} asks "
                                       f"{direction_name(_axis_only(seen.direction, axis))}, {r.clause.text!r} asks "
                                       f"{direction_name(_axis_only(r.direction, axis))}")
                if seen is None:
                    by_axis[axis] = r
        # a clause that repeats an earlier one's direction ("too high; it should be lower") adds nothing
        own = tuple(m for m in r.moves if by_axis.get(0 if m.direction in ("left", "right") else 1) is r)
        if len(own) < len(r.moves):
            notes.append(f"{r.clause.text!r} repeats a direction already read")
            active[i] = r = ClauseReading(r.clause, r.direction, own, r.lam, r.confidence, r.path)
        moves.extend(r.moves)
    confidence = 1.0
    for r in readings:
        confidence *= r.confidence
    paths = {r.path for r in readings}
    path = "encoder" if "encoder" in paths else "rules" if "rules" in paths or not grammar_read else "grammar"
    notes = tuple(n for r in readings for n in r.clause.notes) + tuple(notes) + tuple(
        f"{c.text!r} names no direction: passed over" for c, _ in passed_over)
    kept = {id(r.clause): r for r in active}
    readings = [kept.get(id(r.clause), r) for r in readings]
    return TextReading(tuple(readings), tuple(moves), confidence, path, notes)


def _lend_sizes(clauses: list[Clause]) -> list[Clause]:
    """A clause of size words alone ("higher, just a bit") gives its size to the clause before it (or,
    when first, the one after) and is dropped."""
    out = list(clauses)
    i = 0
    while len(out) > 1 and i < len(out):
        c = out[i]
        if c.phrase or not c.size_words or c.count is not None or c.reversed or c.negated:
            i += 1
            continue
        j = i - 1 if i > 0 else i + 1
        t = out[j]
        out[j] = Clause(t.text, t.phrase, mag.strongest([c.size, *([t.size] if t.size_words else [])]),
                        t.size_words + c.size_words, t.reversed, t.negated, t.count, t.notes)
        del out[i]
    return out


def _empty(c: Clause) -> bool:
    return c.count is None and not c.size_words and not c.reversed and all(
        t in COURTESY and t not in SYNONYMS and t not in STAY for t in c.phrase.split())


def _axis_only(d: Direction, axis: int) -> Direction:
    return (d[0], 0) if axis == 0 else (0, d[1])
