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
import itertools
import math
import re
from collections import Counter
from dataclasses import dataclass, field, replace
from typing import Callable

from nudge.asks import Ask
from nudge.text import sizes as mag
from nudge.errors import InvalidInput
from nudge.feedback import FILLER, NUMBER_WORDS, STAY, SYNONYMS, Move
from nudge.text.quantities import AXIS_TOKEN, Quantity, index_of

MAX_WORDS = 64
"""Longest feedback read, in words: a language model's feedback runs to two or three sentences (an
explanation of the error, then the ask); past this it is a document."""
MAX_CLAUSES = 8
"""Most clauses one feedback may have (each one is at most one encoder row)."""
COMMENTARY_SIMILARITY = 0.65
"""Beside a clause the lexicon reads, an encoder-read clause scoring below this similarity to every
direction prototype is commentary, passed over ("lift it" scores 0.82; "the position is nearly correct"
0.57, "to align with the target" 0.54)."""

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

NEEDS_CONTEXT = ("opposite", "other way", "reverse", "undo", "as before", "like before", "last time", "of the same",
                 "same amount", "same distance", "as much as before", "as far as before",
                 "same again", "same thing", "one more time", "once more", "repeat", "keep going", "carry on",
                 "that amount again", "do it again", "do that again",
                 "previous", "where it was", "go back", "the way it was", "same as", "other direction")
"""Phrases that only mean something relative to an earlier feedback."""

REVERSING = {"too much": mag.PLAIN, "too far": mag.PLAIN, "too": mag.PLAIN, "overshot": mag.PLAIN,
             "overshoot": mag.PLAIN, "overshooting": mag.PLAIN, "overshoots": mag.PLAIN, "went past": mag.PLAIN,
             "goes past": mag.PLAIN, "past the target": mag.PLAIN, "past the goal": mag.PLAIN,
             "of the target": mag.PLAIN, "of the goal": mag.PLAIN, "beyond the target": mag.PLAIN,
             "pastref": mag.PLAIN, "error": mag.PLAIN, "error vector": mag.PLAIN, "current error": mag.PLAIN, "not so": mag.SMALL,
             "not as": mag.SMALL, "not quite so": mag.SMALL, "not that": mag.SMALL,
             "not so far": mag.SMALL, "not as far": mag.SMALL, "not that far": mag.SMALL, "not so much": mag.SMALL,
             "less": mag.SMALL,
             "less far": mag.SMALL, "back off from": mag.SMALL, "away from": mag.PLAIN}
"""Corrections: each reverses its clause's direction, with the size it implies when no size word is
named ("less to the right" undoes a little of a right move; "you went too high" asks for a plain step down)."""

JUDGEMENTS = ("is fine", "is good", "is perfect", "looks good", "looks fine", "looks right", "is ok", "is okay",
              "is right", "is correct", "are fine", "are good", "is spot on", "s fine", "was fine", "was good",
              "looked fine", "looked good", "is accurate", "was correct", "was accurate")
"""Stay phrases that judge one part of the behaviour: set aside when another clause asks for a move ("the
height is good, but move 2 cm left")."""
STAY_PHRASES = ("where it is", "in place", "right where", *JUDGEMENTS, "no change", "do not move", "do not change", "leave it", "keep it", "is fine", "is good",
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
    "robot agent position spot there here way can't one in on at along from into onto should must ought "
    "shift nudge adjust bring put place set push pull offset translate displace relocate get end effector "
    "effectors tool gripper tip hand arm dot marker cursor point current currently than does trajectory "
    "behaviour behavior path motion movement episode approximately about roughly around approx exactly "
    "precisely short shy wish prefer think maybe lets let's grid square cell location location spot "
    "away over toward towards with respect relative needs our my his her their reaches reached "
    "goes went go going moved moving head heading d ll ve re s m only horizontally vertically delta "
    "displacement change reckon guess think believe suggest suggests suggested recommend recommended would "
    "suggestion based looking look looks seems seem given overall better plot frame rollout attempt next "
    "time observed error consistently needed necessary feasible if possible ideally so for thank thanks "
    "need needs required requires amount additional additionally extra further more keep keeping while "
    "present final location result resulting expected desired instead new coordinate coordinates value "
    "component axis towards target goal well come comes close where say like noticeable noticeably visible "
    "visibly adjustment ideal fix correct correction apply hello hi analysed analyzed analysis last recent most "
    "worth trying reviewing review after looked reach reaches i we which that distance magnitude size length dist "
    "somewhere cheers next noticed notice apologies sorry meant what wording unclear anything know "
    "change changes changed only mag dir region area zone mid trajectory compensate diagmark each way apiece "
    "matches match aligns align lines fits ended".split()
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
                 measure: str = "confidence", similarity: float = 0.0):
        # measure: "confidence" (the best direction's probability) or "similarity" (its score: the phrase is
        # like no direction phrase at all)
        self.phrase, self.confidence, self.threshold, self.nearest = phrase, confidence, threshold, nearest
        self.measure, self.similarity = measure, similarity
        super().__init__(f"cannot read {phrase!r} confidently ({measure} {confidence:.2f} < {threshold:.2f})")


class Doubtful(InvalidInput):
    """A phrase the encoder reads no direction from confidently (``read_phrase`` raises it), with how like a
    direction phrase it is at all (``similarity``): beside a clause the lexicon reads, one that is only
    loosely like a direction phrase is passed over as commentary; otherwise the text is refused."""

    def __init__(self, message: str, similarity: float = 0.0):
        super().__init__(message)
        self.similarity = similarity


class NotADirection(Doubtful):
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
    # how like a direction phrase it is at all (encoder: its best score; 1.0 for the lexicon)
    similarity: float = 1.0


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
    # a distance named with a unit (reacher), in the domain's display unit; negative reverses the direction
    distance: float | None = None
    # feedback steps named ("2 steps left", "3 times"): λ of an unsized clause
    steps: float | None = None
    # an axis named instead of a direction word ("+3 in x", "the y coordinate"): "x" or "y"
    axis: str | None = None
    # the sign the clause's number carried ("-3 right" is left): -1 reverses the direction
    sign: int = 1
    # the distance stood before the direction words ("2 cm up and to the left": it sizes the whole move)
    quantity_first: bool = False
    # a stay clause that judges a part as fine ("the height is good"), set aside beside a move
    judgement: bool = False
    # size words stood before the direction words ("slightly up and to the right": they size both)
    size_first: bool = False
    # a word gave the axis its sign ("larger", "reduce")
    signed: bool = False
    # size words came after the direction words ("up and to the left by a small amount": they size both)
    size_last: bool = False
    # its size is one axis's of several ("4 each way"), never a diagonal's length
    each: bool = False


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
    # words of the phrase the lexicon passed over to find its direction words ("further" in "end further
    # right" is known; "toward the goal" is not): the reading is then checked against the encoder's
    passed_over: tuple[str, ...] = ()
    # how like a direction phrase the clause is (the encoder's best score; 1.0 for the lexicon)
    similarity: float = 1.0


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
    # the change asked for, in the domain's display unit (nudge.asks): sized when any clause named a size
    ask: Ask | None = None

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


def parse_clause(text: str, *, sized: bool, is_word: IsWord | None = None,
                 quantities: tuple[Quantity, ...] = ()) -> Clause:
    """One clause -> its parts (see the module docstring, steps 2-6). With a dictionary ``is_word``,
    misspelt direction and size words are corrected first ("a littel higher", "lfet"). ``quantities``: the
    numbers with units :func:`nudge.text.quantities.prepare` took out of the text (its ``qtya`` tokens)."""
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
    held = HOLD_AXIS.search(joined)
    if held:
        # "it must not move left or right": one axis held, a constraint beside a move on the other
        return Clause(text=text, phrase="stay", size=mag.PLAIN, size_words=(), reversed=False, negated=False,
                      count=None, notes=("an axis held",), judgement=True)
    if (any(f" {p} " in joined for p in JUDGEMENTS) and tokens and tokens[0] not in IMPERATIVES
            and not any(index_of(t) is not None for t in tokens)):
        # "the swing to the left is fine": a judgement of what is, not a move
        return Clause(text=text, phrase="stay", size=mag.PLAIN, size_words=(), reversed=False, negated=False,
                      count=None, notes=("judged fine",), judgement=True)
    if any(f" {p} " in joined for p in STAY_PHRASES) and not any(t in SYNONYMS for t in tokens):
        # "keeping x unchanged" holds one axis: a constraint beside a move on the other, like a judgement
        judged = any(f" {p} " in joined for p in JUDGEMENTS) or any(t in AXIS_OF_TOKEN for t in tokens)
        return Clause(text=text, phrase="stay", size=mag.PLAIN, size_words=(), reversed=False, negated=False,
                      count=None, notes=("read as stay",), judgement=judged)
    # "the endpoint looks slightly low" says where it is: the ask is the other way
    if (STATE.search(f" {text} ") and not MODAL.search(f" {text} ") and not TARGET_STATE.search(f" {text} ")
            and not any(f" {p} " in f" {text} " for p in REVERSING)):
        text = STATE.sub(lambda m: f" {m.group(1)} {m.group(2).replace('too ', '')}too {m.group(3)} ", f" {text} ").strip()
    # "not far enough right" asks for more of the same direction
    text = NOT_ENOUGH.sub(lambda m: ("a bit further" if m.group(1) else "further") + (f" {m.group(2)}" if m.group(2) in
                                                                                     ("high", "low") else ""), text)
    text = re.sub(r"\b(?:stay|keep|steer|stay well) (?:well )?(?:away|clear) (?:from|of)\b", "avoid", text)
    # "don't go so far left" corrects a move that went too far: "not so far left"
    text = NOT_SO_FAR.sub(lambda m: f"not so {m.group(1)}", text)
    tokens = text.split()
    tokens, axis = _axis(tokens)
    axis_signed = False
    if axis is not None and any(t in STAY or t in AXIS_FINE for t in tokens) and not any(
            index_of(t) is not None for t in tokens):
        # "keeping x unchanged" holds one axis: a constraint beside a move on the other
        return Clause(text=text, phrase="stay", size=mag.PLAIN, size_words=(), reversed=False, negated=False,
                      count=None, notes=(f"{axis} held",), judgement=True)
    axis_sign = 1
    if axis is not None:
        # "the x coordinate should be 1 cm larger", "reduce the y by 0.5 cm": the word gives the sign
        ups, downs = [t for t in tokens if t in AXIS_UP], [t for t in tokens if t in AXIS_DOWN]
        axis_signed = bool(ups or downs)
        if ups and downs:
            raise InvalidInput(f"{text!r} both increases and decreases {axis}; say one")
        if downs:
            axis_sign = -1
        tokens = [t for t in tokens if t not in AXIS_UP and t not in AXIS_DOWN]
    first_direction = next((i for i, t in enumerate(tokens) if t in SYNONYMS), len(tokens))
    quantity_first = any(index_of(t) is not None for t in tokens[:first_direction])
    size_first = first_direction < len(tokens) and bool(_take(tokens[:first_direction], tuple(mag.SIZE_WORDS))[1])
    last_direction = max((i for i, t in enumerate(tokens) if t in SYNONYMS), default=-1)
    size_last = last_direction >= 0 and bool(_take(tokens[last_direction + 1:], tuple(mag.SIZE_WORDS))[1])
    tokens, distance, steps, sign, qnotes = _quantity(tokens, quantities, sized=sized)
    sign *= axis_sign
    notes += qnotes
    count = None
    if sized:
        tokens, count, more_notes = _count(tokens)
        notes += more_notes
    # "not too far" is a size; then "too far" is a correction, not the size "far"
    tokens, sizes = _take(tokens, _NOT_SIZES)
    tokens, reversing = _take(tokens, tuple(REVERSING))
    if "pastref" in reversing and len(reversing) > 1:
        # "four cells too far up relative to the target": one correction, said twice
        reversing = [r for r in reversing if r != "pastref"]
    tokens, more = _take(tokens, tuple(mag.SIZE_WORDS))
    sizes += more
    tokens, negating = _take(tokens, tuple(NEGATING))
    if not sized:
        numbers = [t for t in tokens if _number(t) is not None]
        if numbers:
            raise InvalidInput(f"{numbers[0]!r} has no unit: this domain reads distances with a unit (cm, mm, m, "
                               "inches: 'move 3 cm to the left') or in feedback steps ('2 steps left'), or a size in "
                               "words ('a bit', 'a lot')")
    classes = [mag.SIZE_WORDS[w] for w in sizes] or [REVERSING[w] for w in reversing]
    size = mag.strongest(classes)
    if reversing:
        notes.append(f"{reversing[0]!r} reverses the direction")
    if negating:
        notes.append(f"{negating[0]!r}: says what not to do")
    notes = typo_notes + notes
    return Clause(text=text, phrase=" ".join(tokens), size=size, size_words=tuple(sizes),
                  reversed=bool(reversing) and len(reversing) % 2 == 1,
                  negated=bool(negating) and not [r for r in reversing if r != "pastref"],
                  count=count, notes=tuple(notes), distance=distance, steps=steps, axis=axis, sign=sign,
                  quantity_first=quantity_first and distance is not None, size_first=size_first, size_last=size_last,
                  signed=axis is not None and axis_signed)


NOT_SO_FAR = re.compile(r"\b(?:do not|dont|don t|never|not)\s+(?:go|move|reach|get|be|end|come|travel)?\s*"
                        r"(?:quite\s+)?(?:so|as|that|too)\s+(far|much|high|low)\b")
NOT_ENOUGH = re.compile(r"\bnot\s+(?:go|get|reach|come|move|end|travel)?\s*(quite\s+)?(far|high|low|much)?\s*enough\b")
STATE = re.compile(r" ((?:is|are|was|keeps|kept) (?:landing|ending|stopping|finishing|sitting|coming out|coming in)|is|looks|"
                   r"seems|appears|sits|was|are|remains|stays|lands|landed|ended|s) ((?:(?:a|bit|little|slightly|tad|"
                   r"touch|way|much|far|somewhat|rather|quite|still|just|consistently|currently|to|the|too|already|"
                   r"now|noticeably|visibly|clearly|a lot|bit) )*)(high|low|higher|lower|above|below|left|right)\b"
                   r"(?! enough)")
TARGET_STATE = re.compile(r" (?:which|where|target|goal|pastref|it s target) (?:is|s|lies|sits) ")
"""The target's own place ("the goal, which is below you"): the way to go, not a state to correct."""
MODAL = re.compile(r" (should|must|needs?|has to|have to|ought|want|wants|would|could|let|make|try|please|can) ")
HOLD_AXIS = re.compile(r" (?:not|never|no|without) (?:\w+ ){0,3}(?:left or right|right or left|up or down|down or up|"
                       r"sideways|horizontally|vertically) ")
IMPERATIVES = frozenset("move go shift reach raise lower push pull bring put nudge adjust set drop lift make get end "
                        "finish try please".split())
AXIS_FINE = frozenset("accurate correct fine good ok okay perfect spot-on unchanged same".split())
"""Words that judge an axis as it is ("the reach is accurate horizontally"): the clause holds that axis."""
AXIS_UP = frozenset("larger bigger greater increase increased increasing add plus more higher".split())
AXIS_DOWN = frozenset("smaller less lesser decrease decreased decreasing reduce reduced subtract minus lower".split())
AXIS_OF_TOKEN = {v: k for k, v in AXIS_TOKEN.items()}


def _axis(tokens: list[str]) -> tuple[list[str], str | None]:
    """The clause's axis token ("+3 in x" -> "x"), taken out; two different axes in one clause are refused."""
    axes = {AXIS_OF_TOKEN[t] for t in tokens if t in AXIS_OF_TOKEN}
    if len(axes) > 1:
        raise InvalidInput("one clause names both x and y; give each its own, e.g. '+3 in x and -1 in y'")
    return [t for t in tokens if t not in AXIS_OF_TOKEN], (axes.pop() if axes else None)


def _quantity(tokens: list[str], quantities: tuple[Quantity, ...], *, sized: bool
              ) -> tuple[list[str], float | None, float | None, int, list[str]]:
    """The clause's quantity token -> (rest, distance in display units, feedback steps, sign, notes). On a
    sized domain (cells) a whole number of cells or steps becomes digits for :func:`_count`; a length unit
    or a fraction is refused there, saying why."""
    found = [(i, index_of(t)) for i, t in enumerate(tokens) if index_of(t) is not None]
    if not found:
        return tokens, None, None, 1, []
    if len(found) > 1:
        shown = " and ".join(quantities[k].text for _, k in found if k < len(quantities))
        raise InvalidInput(f"one clause names {len(found)} sizes ({shown}); one per direction, e.g. "
                           "'2 cm left and 1 cm up'")
    at, k = found[0]
    if k >= len(quantities):
        raise InvalidInput(f"cannot read {tokens[at]!r}")
    q = quantities[k]
    rest = tokens[:at] + tokens[at + 1:]
    sign = -1 if q.value < 0 else 1
    value = abs(q.value)
    if value == 0:  # "dy=0": nothing along this axis, whatever the unit
        return rest, 0.0, None, 1, []
    if sized:
        if q.unit == "cm":
            raise InvalidInput(f"{q.text!r} is a length, but this domain moves in whole cells: say cells, e.g. "
                               "'move 3 right'")
        if value != int(value):
            raise InvalidInput(f"this domain moves whole cells: {q.text!r} is {value:g}; say a whole number")
        return rest[:at] + [str(int(value))] + rest[at:], None, None, sign, []
    if q.unit == "cm":
        return rest, value, None, sign, []
    if q.unit == "step":
        return rest, None, value, sign, []
    if q.unit == "cell":
        raise InvalidInput(f"{q.text!r} counts cells, but this domain reads distances with a unit (cm, mm, m, "
                           "inches), e.g. 'move 3 cm to the left'")
    raise InvalidInput(f"{q.text!r} has no unit: this domain reads distances with a unit (cm, mm, m, inches: "
                       "'move 3 cm to the left') or in feedback steps ('2 steps left')")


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
        n = max(n, 0)  # "almost 0 right": no cell, not a cell the other way
        notes.append(f"{r!r} {counts[0]} -> {n}")
    return rest, n, notes


def lexicon_direction(phrase: str, *, keywords: bool = False, is_word: IsWord | None = None
                      ) -> tuple[Direction | None, str]:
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
            # a real word is never a misspelt direction word ("last night" has no "right" in it)
            close = ([] if is_word is not None and is_word(tok) else
                     difflib.get_close_matches(tok, vocabulary, n=1, cutoff=TYPO_CUTOFF))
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


def read_clause(clause: Clause, read_phrase: ReadPhrase, *, sized: bool, is_word: IsWord | None = None
                ) -> ClauseReading:
    """A clause -> its direction (lexicon first, then ``read_phrase``), reversed if corrected, and moves."""
    named = clause.count is not None or clause.distance is not None or clause.steps is not None
    if clause.phrase and _courtesy_only(clause.phrase):
        clause = replace(clause, phrase="")
    if not clause.phrase and clause.axis is None and named:
        raise InvalidInput(f"the size in {clause.text!r} is not followed by a direction; try 'move 7 right and "
                           "3 down' or 'move 2 cm to the left'")
    if not clause.phrase and clause.axis is None:
        if clause.reversed:
            # commentary beside a clause that reads ("given the observed error, ..."); alone, refused
            raise NotADirection(f"{clause.text!r} says it went too far but not which way, and this call has no "
                               "earlier feedback to refer to; say the direction, e.g. 'you went 1 cm too far right'")
        raise InvalidInput(f"{clause.text!r} names no direction; try for example 'reach higher' or "
                           "'move a bit to the left'")
    direction, path = lexicon_direction(clause.phrase, is_word=is_word) if clause.phrase else (None, "")
    passed_over: tuple[str, ...] = ()
    if direction is None or direction == (0, 0) and clause.axis is not None:
        direction = None
        if clause.axis is not None and not any(t in SYNONYMS for t in clause.phrase.split()):
            if not (named or clause.signed):
                raise NotADirection(f"{clause.text!r} names the {clause.axis} axis but not which way along it; say "
                                   f"'+{clause.axis}' or '-{clause.axis}', or give a signed size ('+2 cm in {clause.axis}')")
            # "+3 in x": the axis and the number's sign are the direction (other words are commentary)
            direction, path = ((1, 0) if clause.axis == "x" else (0, 1)), "rules"
            passed_over = tuple(t for t in clause.phrase.split() if t not in COURTESY and t not in STAY)
    if direction is None:
        # the grammar's direction words, when the clause has them, over the encoder's open vocabulary
        direction, path = lexicon_direction(clause.phrase, keywords=True, is_word=is_word)
        if direction == (0, 0):  # a stay word among unknown ones ("still too high") is no reading
            direction = None
        if direction is not None:
            passed_over = tuple(t for t in clause.phrase.split() if t not in SYNONYMS and t not in COURTESY
                                and t not in STAY and not difflib.get_close_matches(t, list(SYNONYMS), n=1,
                                                                                     cutoff=TYPO_CUTOFF))
    if direction is not None and clause.axis is not None:
        on_axis = direction[0] if clause.axis == "x" else direction[1]
        if not on_axis or direction[1 - ("x", "y").index(clause.axis)]:
            raise InvalidInput(f"{clause.text!r} names the {clause.axis} axis and a direction off it; say one")
    confidence, similarity = 1.0, 1.0
    if direction is None:
        r = read_phrase(clause.phrase)
        direction, confidence, path, similarity = r.direction, r.confidence, r.path, r.similarity
    if path == "grammar" and (clause.size_words or clause.reversed or clause.negated or named):
        path = "rules"
    if clause.reversed != (clause.sign < 0):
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
    lam = 1.0 if sized else clause.steps if clause.steps is not None else mag.lambda_of(clause.size)
    return ClauseReading(clause, direction, tuple(moves), lam, confidence, path, passed_over, similarity)


def read_text(text: str, read_phrase: ReadPhrase, *, sized: bool, grammar_read: bool = False,
              is_word: IsWord | None = None, quantities: tuple[Quantity, ...] = (), step: float = 1.0
              ) -> TextReading:
    """The whole text: clauses read and combined per axis; contradictions and empty readings are
    rejected, saying why. ``grammar_read``: the domain's grammar read this text already (the path is then
    "grammar" for the clauses the lexicon read without any rule). ``is_word``: see :func:`parse_clause`.
    ``quantities``: see :func:`parse_clause`. ``step``: one unsized feedback step along an axis, in display
    units (reacher 5 cm, nav2d 1 cell), which sizes an unsized clause beside a sized one."""
    clauses = [parse_clause(c, sized=sized, is_word=is_word, quantities=quantities) for c in clauses_of(text)]
    # a component of size zero ("dx=+2cm dy=0") asks nothing along its axis
    zero = [c for c in clauses if c.axis is not None and (c.distance == 0 or c.count == 0)]
    clauses = [c for c in clauses if c not in zero] or clauses
    # interjections ("higher, please", "no, lower") have nothing left to read once their words are out
    said = [c for c in clauses if not _empty(c)]
    clauses = _scope_sizes(_lend_sizes(said or clauses[:1]))
    readings, passed_over = [], []
    doubtful = []
    for c in clauses:
        try:
            readings.append(read_clause(c, read_phrase, sized=sized, is_word=is_word))
        except NotADirection as e:
            passed_over.append((c, e))
        except Doubtful as e:
            doubtful.append((c, e))
    if not readings:
        raise (passed_over + doubtful)[0][1]
    if doubtful:
        # an unsure clause is commentary only beside a clause the lexicon read, and only when it is loosely
        # like a direction phrase at all; otherwise the whole text is refused with its did-you-mean
        if not any(r.path != "encoder" and r.moves for r in readings) or any(
                e.similarity >= COMMENTARY_SIMILARITY for _, e in doubtful):
            raise doubtful[0][1]
        passed_over += [(c, None) for c, _ in doubtful]
    # beside a clause the lexicon read, a clause only the encoder could read and that is only loosely like
    # a direction phrase is commentary ("to align with the target, move one cell left"), not a second move
    lexical = [r for r in readings if r.path != "encoder" and r.moves]
    if lexical:
        loose = [r for r in readings if r.path == "encoder" and r.similarity < COMMENTARY_SIMILARITY]
        readings = [r for r in readings if r not in loose]
        passed_over += [(r.clause, None) for r in loose]
    active = [r for r in readings if not r.clause.negated]
    if not active:
        raise InvalidInput(f"feedback {text!r} only says what not to do ({readings[0].clause.notes[-1]}); "
                           "say which way "
                           "to go, e.g. 'move left' or 'a bit higher'")
    staying = [r for r in active if r.direction == (0, 0)]
    if staying and len(staying) < len(active) and all(r.clause.judgement for r in staying):
        active = [r for r in active if r.direction != (0, 0)]
        staying = []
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
        # a clause that repeats an earlier one's direction ("too high; it should be lower") adds nothing,
        # unless it alone names the size ("it stops short on the right, so end considerably further right")
        for axis in (0, 1):
            seen = by_axis.get(axis)
            if (seen is not None and seen is not r and r.direction[axis] and _sized_clause(r.clause)
                    and (not _sized_clause(seen.clause) or _measured(r.clause) and not _measured(seen.clause))
                    and not any(seen.direction[a] for a in (0, 1) if a != axis)):
                by_axis[axis] = r
                j = active.index(seen)
                active[j] = seen = replace(seen, moves=())
                moves[:] = [m for m in moves if (0 if m.direction in ("left", "right") else 1) != axis]
        seen = by_axis.get(0)
        if (all(r.direction) and seen is not None and seen is not r and by_axis.get(1) is seen
                and seen.direction == r.direction and _measured(r.clause) and not _measured(seen.clause)):
            # "toward the upper left, then 2 cm toward the upper left": the sized diagonal replaces the unsized one
            active[active.index(seen)] = replace(seen, moves=())
            moves[:] = [m for m in moves if m not in seen.moves]
            by_axis[0] = by_axis[1] = r
        for axis in (0, 1):
            seen = by_axis.get(axis)
            if (seen is not None and seen is not r and r.direction[axis] and not all(r.direction)
                    and all(seen.direction) and _measured(r.clause) and not _measured(seen.clause)):
                # "toward the upper left, then 2 cm up": the size is for one axis of a diagonal; which size
                # the other axis gets (none, the same, the diagonal's share) the words do not say
                raise InvalidInput(
                    f"feedback {text!r} is ambiguous: {r.clause.text!r} sizes the "
                    f"{direction_name(_axis_only(r.direction, axis))} part of {seen.clause.text!r}, which also moves "
                    f"{direction_name(_axis_only(seen.direction, 1 - axis))}. Name each axis's size, e.g. '2 cm right "
                    "and 1 cm up', or the diagonal's length, e.g. '2 cm diagonally up and to the right'")
        for axis in (0, 1):
            seen = by_axis.get(axis)
            if (seen is not None and seen is not r and r.direction[axis] and r.direction == seen.direction
                    and _measured(r.clause) and _measured(seen.clause) and ANOTHER.search(f" {r.clause.text} ")):
                # "2 cm right, then another 1 cm right": the sizes add up
                merged = replace(seen.clause, distance=(seen.clause.distance or 0) + (r.clause.distance or 0)
                                 if seen.clause.distance is not None else None,
                                 count=(seen.clause.count or 0) + (r.clause.count or 0) if seen.clause.count is not None
                                 else None)
                j = active.index(seen)
                moves[:] = [m for m in moves if (0 if m.direction in ("left", "right") else 1) != axis]
                merged_moves = tuple(Move(m.direction, merged.count if sized else None) for m in seen.moves)
                active[j] = by_axis[axis] = replace(seen, clause=merged, moves=merged_moves)
                moves.extend(merged_moves)
                notes.append(f"{r.clause.text!r} adds to {seen.clause.text!r}")
        own = tuple(m for m in r.moves if by_axis.get(0 if m.direction in ("left", "right") else 1) is r)
        if len(own) < len(r.moves):
            notes.append(f"{r.clause.text!r} repeats a direction already read")
            active[i] = r = replace(r, moves=own)
        moves.extend(r.moves)
    confidence = 1.0
    for r in readings:
        confidence *= r.confidence
    paths = {r.path for r in readings}
    path = "encoder" if "encoder" in paths else "rules" if "rules" in paths or not grammar_read else "grammar"
    notes = tuple(n for r in readings for n in r.clause.notes) + tuple(notes) + tuple(
        f"{c.text!r} names no direction: passed over" if e is not None else
        f"{c.text!r} reads as commentary beside the directions: passed over" for c, e in passed_over)
    kept = {id(r.clause): r for r in active}
    readings = [kept.get(id(r.clause), r) for r in readings]
    ask, ask_notes = _ask(active, sized=sized, step=step, diagonal="diagmark" in text.split())
    return TextReading(tuple(readings), tuple(moves), confidence, path, notes + ask_notes, ask)


def _ask(active: list[ClauseReading], *, sized: bool, step: float, diagonal: bool = False
         ) -> tuple[Ask, tuple[str, ...]]:
    """The clauses' change in display units. A distance sizes its clause's direction (a diagonal's
    distance is its length); a clause without one makes ``step`` times its λ when another clause is sized,
    and the ask stays unsized (one feedback step at λ) when none is. One sized clause beside bare
    directions on the other axis ("2 cm up and to the left") sizes their diagonal."""
    moving = [r for r in active if r.moves]
    if not moving:
        return Ask(0.0, 0.0, sized=any(r.clause.count is not None for r in active)), ()
    notes: list[str] = []
    if sized:
        dx = dy = 0.0
        for r in moving:
            for m in r.moves:
                v = SIGN[m.direction] * float(m.count or 0)
                if m.direction in ("left", "right"):
                    dx = v
                else:
                    dy = v
        named = any(r.clause.count is not None for r in moving)
        return Ask(dx, dy, sized=named, steps=1.0), ()
    with_distance = [r for r in moving if r.clause.distance is not None]
    bare = [r for r in moving if r.clause.distance is None and r.clause.steps is None and not r.clause.size_words
            and not r.clause.reversed]
    if (len(with_distance) == 1 and with_distance[0].clause.quantity_first and len(moving) == len(bare) + 1 and bare
            and moving.index(with_distance[0]) == 0):
        d = with_distance[0]
        combined = tuple(d.direction[i] or sum(b.direction[i] for b in bare) for i in (0, 1))
        if all(combined) and not all(d.direction) and not d.clause.each and not d.clause.reversed:
            # the grammar's own diagonal words ("3 cm up and to the right") or a diagonal named say it
            canonical = d.direction[0] == 0 and all(b.clause.text.split()[:2] == ["to", "the"] for b in bare)
            if not (diagonal or canonical):
                # "2 cm right and up": 2 cm along the diagonal, or 2 cm right and one step up? callers write both
                b = bare[0]
                raise InvalidInput(
                    f"{d.clause.text!r} with {b.clause.text!r} is ambiguous: did you mean {d.clause.distance:g} along the "
                    f"diagonal ('{d.clause.distance:g} diagonally {direction_name(combined)}'), or "
                    f"{d.clause.distance:g} {direction_name(d.direction)} and one step {direction_name(b.direction)}? "
                    "Name each axis's size, e.g. '2 cm right and 1 cm up'")
            notes.append(f"{d.clause.distance:g} is the length of the diagonal move")
            moving = [replace(d, direction=combined)]
    dx = dy = 0.0
    lams = []
    for r in moving:
        ux, uy = r.direction
        n = math.hypot(ux, uy)
        if r.clause.distance is not None:
            length = r.clause.distance
        else:
            length = r.lam * step
            lams.append(r.lam)
        dx, dy = dx + length * ux / n, dy + length * uy / n
    if not with_distance:
        if len(set(lams)) == 1:
            # one label at one λ: its nominal step is λ steps along the combined direction (a diagonal too)
            ux, uy = (sum(r.direction[i] for r in moving) for i in (0, 1))
            n = math.hypot(ux, uy)
            return Ask(lams[0] * step * ux / n, lams[0] * step * uy / n, sized=False, steps=lams[0]), tuple(notes)
        return Ask(dx, dy, sized=False, steps=max(lams)), tuple(notes)
    for r in moving:
        if r.clause.distance is None:
            notes.append(f"{r.clause.text!r} names no distance: {r.lam * step:g} (λ {r.lam:g} of a {step:g} step)")
    return Ask(dx, dy, sized=True), tuple(notes)


SIGN = {"right": 1, "left": -1, "up": 1, "down": -1}


def _bare(c: Clause) -> bool:
    """A clause of direction words only: no size, number, correction or negation."""
    return not _sized_clause(c) and not c.reversed and not c.negated and c.axis is None and c.phrase != "stay"


def _scope_sizes(clauses: list[Clause]) -> list[Clause]:
    """Size words before a clause's direction words size the bare clauses that follow it ("slightly up and
    to the right", "a lot down and left")."""
    out = list(clauses)
    for i, c in enumerate(out):
        if c.size_first and c.size_words and c.distance is None:
            for j in range(i + 1, len(out)):
                if not _bare(out[j]):
                    break
                out[j] = replace(out[j], size=c.size, size_words=c.size_words)
        if c.size_last and c.size_words and c.distance is None and i > 0 and not c.size_first:
            # "up and to the left by a small amount": the trailing size words size the bare clauses before
            for j in range(i - 1, -1, -1):
                if not _bare(out[j]):
                    break
                out[j] = replace(out[j], size=c.size, size_words=c.size_words)
    return out


def _lend_sizes(clauses: list[Clause]) -> list[Clause]:
    """A clause of size words alone ("higher, just a bit") gives its size to the clause before it (or,
    when first, the one after) and is dropped; a size said "each" goes to every bare direction it speaks of,
    before it ("up and left, 2 cm each") or after it ("2 cm each, up and left", "2 cm up and left each")."""
    out = list(clauses)
    i = 0
    while len(out) > 1 and i < len(out):
        c = out[i]
        lends_quantity = (_courtesy_only(c.phrase) and c.axis is None and not c.reversed and not c.negated
                          and (c.distance is not None or c.steps is not None or c.count is not None))
        if lends_quantity and "each" in c.phrase.split() and i > 0 and all(_bare(out[k]) for k in range(i)):
            # "up and left, 4 each way": the size of every axis named before
            for k in range(i):
                out[k] = replace(out[k], distance=c.distance, steps=c.steps, count=c.count, sign=out[k].sign * c.sign,
                                 each=True)
            del out[i]
            continue
        if ("each" in c.phrase.split() and _measured(c) and not c.reversed and not c.negated and i > 0
                and all(_bare(out[k]) for k in range(i))):
            # "up and left 2 cm each": the clause keeps its size and gives it to the bare directions before it
            for k in range(i):
                out[k] = replace(out[k], distance=c.distance, steps=c.steps, count=c.count, each=True)
            i += 1
            continue
        later = range(i + 1, len(out))
        if (_measured(c) and not c.reversed and not c.negated and later and all(_bare(out[k]) for k in later)
                and ("each" in c.phrase.split() or "each" in out[-1].phrase.split())):
            # "2 cm each, up and left", "2 cm up and to the left each": every bare direction after the size
            # gets it too (a size alone is dropped once given; a clause with its own direction keeps it)
            sign = c.sign if lends_quantity else 1
            for k in later:
                out[k] = replace(out[k], distance=c.distance, steps=c.steps, count=c.count, sign=out[k].sign * sign,
                                 each=True)
            if lends_quantity:
                del out[i]
            break
        if lends_quantity:
            # "higher, by 2 cm": the size goes to the clause before (or after) that has a direction
            j = i - 1 if i > 0 else i + 1
            t = out[j]
            if t.distance is None and t.steps is None and t.count is None and t.phrase:
                out[j] = replace(t, distance=c.distance, steps=c.steps, count=c.count, sign=t.sign * c.sign)
                del out[i]
                continue
        if not _courtesy_only(c.phrase) or not c.size_words or c.count is not None or c.reversed or c.negated:
            i += 1
            continue
        j = i - 1 if i > 0 else i + 1
        # a trailing size after bare clauses sizes them all ("up and to the left, a bit"), a leading one the
        # bare clauses after it ("a bit, up and left")
        if i > 0:
            targets = list(range(i)) if all(_bare(out[k]) for k in range(i)) else [j]
        else:
            targets = list(itertools.takewhile(lambda k: _bare(out[k]), range(1, len(out)))) or [j]
        for k in targets:
            t = out[k]
            out[k] = replace(t, size=mag.strongest([c.size, *([t.size] if t.size_words else [])]),
                             size_words=t.size_words + c.size_words)
        del out[i]
    return out


ANOTHER = re.compile(r" (?:another|an additional|additional|an extra|extra|a further) ")


def _measured(c: Clause) -> bool:
    """The clause names a number: a distance, a count or steps (more than size words)."""
    return c.distance is not None or c.count is not None or c.steps is not None


def _sized_clause(c: Clause) -> bool:
    """The clause names a size: a distance, a count, steps or size words."""
    return c.distance is not None or c.count is not None or c.steps is not None or bool(c.size_words)


def _courtesy_only(phrase: str) -> bool:
    """No word of ``phrase`` names a direction or "stay" ("" too)."""
    return all(t in COURTESY and t not in SYNONYMS and t not in STAY for t in phrase.split())


def _empty(c: Clause) -> bool:
    return c.count is None and c.distance is None and c.steps is None and c.axis is None and not c.size_words and not c.reversed and all(
        t in COURTESY and t not in SYNONYMS and t not in STAY for t in c.phrase.split())


def _axis_only(d: Direction, axis: int) -> Direction:
    return (d[0], 0) if axis == 0 else (0, d[1])
