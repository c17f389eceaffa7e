"""Reading a conversation's turn against the turns before it (:mod:`nudge.conversation`).

A turn's words may refer back. Each kind reads as a change of the behaviour it starts from, in the
domain's display unit, from the last turn's own change ``L`` (its ``ask``):

=============  ==================================================  ==========================================
 kind           words (examples)                                    change
=============  ==================================================  ==========================================
 more           "again", "once more", "more", "a bit more",         ``f L`` from where the robot is:
                "much more", "2 cm more", "one more" (nav2d)        again/more 1, a bit 0.5, much 2; a
                                                                    quantity ``q`` is ``q`` along ``L``
 less           "less", "too far", "back a little", "a bit less",   ``-f L``: less/too far 0.5, a bit 0.25,
                "one less", "1 cm less", "not so much"              much 0.75; a quantity ``q`` back along ``L``
 undo           "undo", "go back", "scratch that", "undo the        the behaviour before the turns undone,
                last two", "undo turn 2"                            exactly ("undo turn 2" of an earlier turn:
                                                                    its change taken back from here)
 restart        "back to the start", "to the original", "reset"     the start, exactly
 replace        "no, I meant left", "I meant 2 cm up", "the other   from the behaviour before the last turn:
                way", "left instead"                                the new change (unsized words keep ``L``'s
                                                                    size), or ``-L`` for "the other way"
 new            "and 3 down", "now up", "perfect, now slightly      a change of its own from where the robot
                higher"                                             is, read as any feedback
=============  ==================================================  ==========================================

"more" and "less" clauses sum with plain clauses in one turn ("a bit more, and 1 cm up"); several "back"
clauses are one correction, at the most specific size named ("too far, back a little" is back a little).
In a conversation a bare number takes the display unit ("and 3 down" after "3 cm left" is 3 cm down).

Pure: the caller hands in ``read_plain``, which reads a text that does not refer back into an
:class:`~nudge.asks.Ask` (the service's reader, with its encoder and refusals).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Callable

from nudge.asks import Ask, render
from nudge.conversation import Conversation
from nudge.errors import InvalidInput
from nudge.text import sizes as mag
from nudge.text.quantities import NUMBER_WORDS, UNITS

MORE_FACTOR = {mag.SMALL: 0.5, mag.PLAIN: 1.0, mag.LARGE: 2.0}
"""Of the last change that "a bit more", "more" and "much more" add: the size words' own λ."""
LESS_FACTOR = {mag.SMALL: 0.25, mag.PLAIN: 0.5, mag.LARGE: 0.75}
"""Of the last change that "a bit less", "less" ("too far") and "much less" take back: a correction
without a size halves the last change (it went too far, not the wrong way), and stays short of undoing it."""

ACKS = frozenset("perfect great good nice ok okay yes yeah yep cool thanks thank you excellent awesome better "
                 "lovely alright fine much that s is that's it almost close closer nearly getting there well done "
                 "job wow super brilliant hmm hm um uh ah oh sure fantastic please thx cheers".split())
"""Words of a clause that only acknowledges ("perfect", "that's better", "good job"): set aside."""
FILLER = frozenset("a an the please now just go move it that this you went was were is bit still even some by "
                   "again please can could would do make then also ok so only little tiny way one s".split())
"""Words a referring clause may hold beside its keyword, its size words and its quantity."""
DIRECTION_WORDS = frozenset("up down left right higher lower upward downward leftward rightward north south east west "
                            "above below under over top bottom".split())

AGAIN = re.compile(r"^(?:(?:do |repeat )?(?:it |that |the same(?: thing)? |same )?again|once more|one more time|"
                   r"repeat(?: it| that| the last(?: one| ask| change)?)?|same again|(?:the )?same(?: thing| amount| "
                   r"distance)?(?: again)?|keep going|carry on|continue|go on|more of the same|do (?:it|that) again|"
                   r"(?P<count>twice|two times|three times|2 times|3 times|2x|3x)(?: more)?|"
                   r"(?P<more_count>two|three|2|3) more times)$")
MORE = re.compile(r"\b(?:more|further|farther|extra)\b")
LESS = re.compile(r"\b(?:less|too far|too much|overshot|overshoot|went past|back|back off|pull back|not so much|"
                  r"not as much|not that much|not so far|not as far|not that far|tone it down|dial it back|"
                  r"ease off|smaller)\b")
UNDO = re.compile(r"^(?:undo(?: it| that| this| the last(?: one| ask| change| turn| step| move)?)?|take (?:that|it) back|"
                  r"scratch that|revert(?: it| that| the last(?: one| change| turn)?)?|cancel(?: it| that| the last"
                  r"(?: one| change)?)?|go back|back|put it back|never mind|(?:go )?back to (?:where it was|before|the "
                  r"previous(?: one)?|how it was|the last one)|(?:go back to )?the previous (?:one|version|"
                  r"behaviou?r)|the way it was)$")
UNDO_COUNT = re.compile(r"^undo (?:the )?(?:last )?(?P<n>two|three|four|five|2|3|4|5|both)(?: turns| changes| steps| "
                        r"asks| moves| ones)?$")
UNDO_TURN = re.compile(r"^undo (?:turn|step|change|ask) (?P<k>\d+)$|^undo the (?P<ord>first|second|third|fourth|fifth) "
                       r"(?:turn|step|change|ask|one)$")
RESTART = re.compile(r"^(?:(?:go |get )?back to (?:the )?(?:start|beginning|original(?: one| behaviou?r| path)?|first "
                     r"(?:one|version)|initial(?: one| behaviou?r)?)|(?:go |return )?to the original(?: one)?|start (?:over|"
                     r"again|from scratch)|from scratch|reset(?: it| everything)?|undo (?:everything|all(?: of it)?|all "
                     r"(?:the )?changes|it all)|revert (?:everything|all|to the (?:start|original))|as it was (?:at first|"
                     r"originally|at the start)|the original(?: one| behaviou?r| trajectory| path)?)$")
OPPOSITE = re.compile(r"^(?:(?:go |move )?(?:the )?(?:other|opposite) (?:way|direction)(?: round)?|the opposite|"
                      r"reverse(?: it| that| (?:the )?direction)?|wrong (?:way|direction)|(?:go )?in reverse|"
                      r"(?:the )?(?:other|opposite) (?:way|direction) instead)$")
LEADING = re.compile(r"^(?:(?:hmm+|hm|um+|uh+|ok(?:ay)?|alright|well|so|now|then|and|just|please|let s|lets|let us|"
                     r"can you|could you|would you|will you|can we|could we|i d like you to|i want you to|"
                     r"i would like you to|you should|try to|go ahead and|kindly|maybe|perhaps)\s+)+")
TRAILING = re.compile(r"(?:\s+(?:please|thanks|thank you|for me|now|then|again please|ok|okay))+$")
"""Courtesy around a referring clause ("hmm, let's go back to the start", "reset please")."""
REPLACE_CLAUSE = frozenset({"no", "nope", "wrong", "not that", "not that way", "not like that", "sorry", "oops",
                            "no no", "that s wrong", "that is wrong", "that s not it", "not quite", "wait", "no wait",
                            "hold on", "no hold on", "actually", "no actually", "sorry no", "no sorry", "oops no",
                            "my bad", "my mistake", "correction", "whoops", "no no no", "that s not what i meant",
                            "that is not what i meant", "not what i meant", "wrong direction", "wrong way"})
"""A clause that says the last turn was misread; the clauses after it replace the last turn's change."""
REPLACE_PREFIX = re.compile(r"^(?:no |nope |sorry )?(?:i meant|i mean|i said|i wanted|i asked for|what i meant (?:was|is)|"
                            r"make it|it should be|it should have been|should be|rather|instead)\b\s*")
INSTEAD = re.compile(r"\s+instead$")
ORDINALS = {"first": 1, "second": 2, "third": 3, "fourth": 4, "fifth": 5}
COUNTS = {"two": 2, "three": 3, "four": 4, "five": 5, "both": 2, "2": 2, "3": 3, "4": 4, "5": 5}
_UNITS = "|".join(sorted((re.escape(u) for u in UNITS if u not in ('"', "\u2033")), key=len, reverse=True))
NUMBER = re.compile(r"(?<![\w.])(?P<num>\d+(?:\.\d+)?|\.\d+|" + "|".join(
    sorted((re.escape(w) for w in NUMBER_WORDS if w not in ("a", "an")), key=len, reverse=True)) +
    r")(?:\s*(?P<unit>" + _UNITS + r"))?(?![\w])")
BARE_NUMBER = re.compile(r"(?<![\w.])(\d+(?:\.\d+)?|" + "|".join(
    sorted((re.escape(w) for w in NUMBER_WORDS if " " not in w and w not in ("a", "an", "few", "half")),
           key=len, reverse=True)) + rf")(?![\w.])(?!\s*(?:{_UNITS})(?!\w))")
"""A number with no unit after it ("3 down", "two more"): in a conversation it takes the display unit."""


@dataclass(frozen=True)
class Units:
    """What a domain's sizes are in: its display unit ("cm", "cells"), and whether it moves in whole ones."""

    # the display unit, as Info states it
    unit: str
    # nav2d: whole cells, per axis
    whole: bool

    @property
    def family(self) -> str:
        """The quantities' unit family of this domain: "cm" for lengths, "cell" for cells."""
        return "cell" if self.whole else "cm"


@dataclass(frozen=True)
class TurnPlan:
    # one of nudge.conversation.KINDS
    kind: str
    # the behaviour the turn starts from: 0 the start, k what turn k executed (len(turns): where it is)
    base: int
    # the change from there, display units; None: the turn is behaviour ``base`` itself, exactly
    ask: Ask | None
    # how it was read in terms of the history, for people
    read_as: str
    # the turns (1-based) it refers to
    refers_to: tuple[int, ...] = ()
    # the plain text read as its own feedback, when the whole turn is one ("" when it refers back)
    plain: str = ""

    @property
    def returns(self) -> bool:
        """The turn is an earlier behaviour itself ("undo", "back to the start"), not a change."""
        return self.ask is None and not self.plain


def read_turn(text: str, conv: Conversation, units: Units, read_plain: Callable[[str], Ask]) -> TurnPlan:
    """How ``text`` reads against ``conv`` (see the module docstring); a text that refers to nothing earlier
    is a ``new`` plan whose ``plain`` is the text itself. Refers back with no history: InvalidInput."""
    n = len(conv.turns)
    said = _clauses(text)
    clauses = [c for c in said if not _is_ack(c)]
    if not clauses:
        return TurnPlan("new", n, Ask(0.0, 0.0, sized=True), "an acknowledgement: no change", ())
    replacing = False
    while clauses and clauses[0] in REPLACE_CLAUSE and not (len(clauses) == 1 and OPPOSITE.match(clauses[0])):
        replacing, clauses = True, clauses[1:]
    if clauses:
        m = REPLACE_PREFIX.match(clauses[0])
        if m and clauses[0][m.end():]:
            replacing, clauses[0] = True, clauses[0][m.end():]
        if INSTEAD.search(clauses[-1]):
            replacing, clauses[-1] = True, INSTEAD.sub("", clauses[-1])
    if not clauses:
        raise InvalidInput(f"{text!r} says the last turn was wrong but not what is wanted; say it, e.g. "
                           f"'no, I meant {'move 3 left' if units.whole else 'move 2 cm to the left'}'")
    whole = " ".join(clauses)
    if RESTART.match(whole):
        _needs_history(text, n)
        return TurnPlan("restart", 0, None, f"back to the start: undoes turn{'s 1-' if n > 1 else ' '}{n}",
                        tuple(range(1, n + 1)))
    undo = _undo(whole, text, conv, units)
    if undo is not None:
        return undo
    if OPPOSITE.match(whole):
        last = _last(text, conv)
        flipped = Ask(-last.dx + 0.0, -last.dy + 0.0, last.sized, last.steps)
        return TurnPlan("replace", conv.last.started_from, flipped, f"replaces turn {n} ({_shown(last, units)}) with the other way, "
                        f"{_shown(flipped, units)}, from the behaviour before it", (n,))
    kinds = [_referring(c, units) for c in clauses]
    if not any(kinds):
        # nothing set aside: the caller's own words, as any feedback is read
        plain = text if clauses == said and not replacing else ", ".join(clauses)
        if replacing:
            return _replace(text, plain, conv, units, read_plain)
        return TurnPlan("new", n, None, "", (), plain=with_unit(plain, units) if n else plain)
    last = _last(text, conv)
    if not (last.dx or last.dy):
        raise InvalidInput(f"{text!r} refers to the last turn's change, and turn {n} asked for no change; say which "
                           "way, e.g. 'move left'")
    # several "back" (or "more") clauses are one correction, at the most specific size named
    refs = {}
    for k in kinds:
        if k is not None and (k[0] not in refs or _specific(k) > _specific(refs[k[0]])):
            refs[k[0]] = k
    change, parts = None, []
    for kind, size, quantity, count in refs.values():
        delta, said = _relative(kind, size, quantity, count, last, units)
        change = delta if change is None else _add(change, delta)
        parts.append(said)
    plain = [c for c, k in zip(clauses, kinds) if k is None]
    if plain:
        extra = read_plain(with_unit(", ".join(plain), units))
        change = _add(change, extra, sized=True)
        parts.append(f"and {_shown(extra, units)} from there")
    kind = "less" if "less" in refs and "more" not in refs else "more"
    return TurnPlan(kind, n, change, f"{'; '.join(parts)} (turn {n} asked {_shown(last, units)})", (n,))


# --- the pieces ------------------------------------------------------------------------------------------

BREAK = re.compile(r"[,;!?:]+|\.(?!\d)|\b(?:and then|and|then|but|plus|while|also)\b")
"""Where a turn's clauses break: the rules' breaks, but a decimal point is no full stop ("1.5 cm")."""


def _clauses(text: str) -> list[str]:
    t = text.lower().replace("\u2019", "'").replace("'", " ")
    t = re.sub(r"[^\w\s.,;:!?+-]", " ", t)
    out = []
    for part in BREAK.split(t):
        words = " ".join((part or "").split())
        words = TRAILING.sub("", LEADING.sub("", words)).strip()
        if words:
            out.append(words)
    return out


def _is_ack(clause: str) -> bool:
    return all(w in ACKS for w in clause.split())


def _needs_history(text: str, n: int) -> None:
    if n == 0:
        raise InvalidInput(f"{text!r} refers to an earlier turn, and this is the conversation's first: there is "
                           "nothing to refer to yet; say the change itself, e.g. 'move 2 cm to the left'")


def _last(text: str, conv: Conversation) -> Ask:
    _needs_history(text, len(conv.turns))
    return conv.last.ask


def _undo(whole: str, text: str, conv: Conversation, units: Units) -> TurnPlan | None:
    n = len(conv.turns)
    m = UNDO_COUNT.match(whole)
    if m or UNDO.match(whole):
        _needs_history(text, n)
        count = COUNTS[m.group("n")] if m else 1
        if count > n:
            raise InvalidInput(f"{text!r} undoes {count} turns, and the conversation has {n}; say 'back to the "
                               "start' to undo them all")
        undone = tuple(range(n - count + 1, n + 1))
        to = "the start" if n == count else f"the behaviour after turn {n - count}"
        named = ", ".join(f"{k} ({_shown(conv.turns[k - 1].ask, units)})" for k in undone)
        return TurnPlan("undo", n - count, None, f"undoes turn{'s' * (count > 1)} {named}: back to {to}", undone)
    m = UNDO_TURN.match(whole)
    if m:
        _needs_history(text, n)
        k = int(m.group("k")) if m.group("k") else ORDINALS[m.group("ord")]
        if not 1 <= k <= n:
            raise InvalidInput(f"{text!r} names turn {k}, and the conversation has turns 1 to {n}")
        own = conv.turns[k - 1].ask
        if k == n:
            return TurnPlan("undo", n - 1, None, f"undoes turn {n} ({_shown(own, units)}): back to "
                            f"{'the start' if n == 1 else f'the behaviour after turn {n - 1}'}", (n,))
        back = Ask(-own.dx + 0.0, -own.dy + 0.0, own.sized, own.steps)
        return TurnPlan("undo", n, back, f"undoes turn {k} ({_shown(own, units)}): {_shown(back, units)} from where "
                        "the robot is, keeping the turns after it", (k,))
    return None


def _replace(text: str, plain: str, conv: Conversation, units: Units, read_plain) -> TurnPlan:
    last = _last(text, conv)
    n = len(conv.turns)
    new = read_plain(with_unit(plain, units))
    if not new.sized and new.steps == 1.0 and (new.dx or new.dy):
        new = _sized_like(new, last, units)
    return TurnPlan("replace", conv.last.started_from, new, f"replaces turn {n} ({_shown(last, units)}) with {_shown(new, units)}, "
                    "from the behaviour before it", (n,))


def _sized_like(new: Ask, last: Ask, units: Units) -> Ask:
    """Words with no size that replace a change keep its size: "3 cm right", then "no, I meant up", is 3 cm up."""
    if not last.sized:
        return Ask(new.dx, new.dy, sized=False, steps=last.steps)
    if units.whole:
        cells = max(abs(last.dx), abs(last.dy))
        return Ask(math.copysign(cells, new.dx) if new.dx else 0.0, math.copysign(cells, new.dy) if new.dy else 0.0,
                   sized=True)
    scale = last.length / new.length
    return Ask(new.dx * scale, new.dy * scale, sized=True)


def _referring(clause: str, units: Units):
    """A clause that refers to the last change -> (kind, size class, quantity or None, count), else None."""
    m = AGAIN.match(clause)
    if m:
        word = m.group("count") or m.group("more_count")
        count = {"twice": 2, "two times": 2, "2 times": 2, "2x": 2, "three times": 3, "3 times": 3, "3x": 3,
                 "two": 2, "three": 3, "2": 2, "3": 3}.get(word, 1) if word else 1
        return ("more", mag.PLAIN, None, count)
    if "more time" in clause:
        return None
    kind = "less" if LESS.search(clause) else "more" if MORE.search(clause) else None
    if kind is None:
        return None
    rest = LESS.sub(" ", clause) if kind == "less" else MORE.sub(" ", clause)
    if kind == "less":
        rest = MORE.sub(" ", rest)  # "a bit more back"
    quantity = None
    q = NUMBER.search(rest)
    if q:
        quantity = _quantity(q, units, clause)
        rest = rest[:q.start()] + " " + rest[q.end():]
    classes = []
    for phrase in sorted(mag.SIZE_WORDS, key=len, reverse=True):
        if re.search(rf"(?<!\w){re.escape(phrase)}(?!\w)", rest):
            classes.append(mag.SIZE_WORDS[phrase])
            rest = re.sub(rf"(?<!\w){re.escape(phrase)}(?!\w)", " ", rest)
    leftover = [w for w in rest.split() if w not in FILLER]
    if any(w in DIRECTION_WORDS for w in leftover) or leftover:
        return None  # "a bit more to the left" names its direction: a plain clause
    if "way too" in clause or "much too" in clause or "far too" in clause:
        classes.append(mag.LARGE)
    size = mag.strongest([c for c in classes if c != mag.PLAIN]) if classes else mag.PLAIN
    return (kind, size, quantity, 1)


def _quantity(m: re.Match, units: Units, clause: str) -> float:
    num = m.group("num")
    value = float(num) if num[0].isdigit() or num[0] == "." else NUMBER_WORDS[num]
    unit = m.group("unit")
    family, factor = UNITS.get(unit, (units.family, 1.0)) if unit else (units.family, 1.0)
    if family not in (units.family, "step", ""):
        raise InvalidInput(f"{m.group(0)!r} in {clause!r} is in {family}s, and this domain moves in {units.unit}")
    if family == "step":
        raise InvalidInput(f"{m.group(0)!r} in {clause!r}: say how much more in {units.unit}, or 'again'")
    value *= factor
    if units.whole and value != int(value):
        raise InvalidInput(f"{m.group(0)!r} in {clause!r} is not a whole number of {units.unit}")
    return value


def _specific(k) -> int:
    return 2 if k[2] is not None else 1 if k[1] != mag.PLAIN else 0


def _relative(kind: str, size: str, quantity: float | None, count: int, last: Ask, units: Units
              ) -> tuple[Ask, str]:
    """The change a "more"/"less" clause asks for from the last change ``last``, and its words."""
    sign = 1.0 if kind == "more" else -1.0
    if quantity is not None:
        if units.whole:
            delta = Ask(math.copysign(quantity, last.dx) * sign if last.dx else 0.0,
                        math.copysign(quantity, last.dy) * sign if last.dy else 0.0, sized=True)
        else:
            unit = quantity / last.length
            delta = Ask(last.dx * unit * sign, last.dy * unit * sign, sized=True)
        said = f"{_shown(delta, units)} ({'more' if sign > 0 else 'back'} along the last change)"
        return delta, said
    f = (MORE_FACTOR[size] * count) if kind == "more" else LESS_FACTOR[size]
    f *= sign
    if units.whole:
        # whole cells (an unsized grid move is its one nominal cell): at least one cell per axis it moved,
        # halves rounded up
        fx = math.copysign(max(1.0, math.floor(abs(f * last.dx) + 0.5)), f * last.dx) if last.dx else 0.0
        fy = math.copysign(max(1.0, math.floor(abs(f * last.dy) + 0.5)), f * last.dy) if last.dy else 0.0
        delta = Ask(fx + 0.0, fy + 0.0, sized=True)
    else:
        delta = Ask(last.dx * f + 0.0, last.dy * f + 0.0, last.sized, abs(last.steps * f) if not last.sized else 1.0)
    if kind == "more":
        said = "the last change again" if f == 1.0 else f"{abs(f):g} times the last change more"
    else:
        said = f"{abs(f):g} of the last change taken back"
    return delta, f"{said}: {_shown(delta, units)}"


def _add(a: Ask, b: Ask, sized: bool = False) -> Ask:
    """Two changes of one turn summed (unsized ones at their nominal size when they meet a sized one)."""
    if not (a.sized or b.sized or sized):
        # two unsized changes in one direction keep their steps
        return Ask(a.dx + b.dx, a.dy + b.dy, sized=False, steps=a.steps + b.steps)
    return Ask(a.dx + b.dx + 0.0, a.dy + b.dy + 0.0, sized=True)


def _shown(ask: Ask, units: Units) -> str:
    text = render(ask, units.unit, whole=units.whole)
    return text if ask.sized else f"{text}, unsized ({ask.steps:g} step{'s' * (ask.steps != 1)})"


def with_unit(text: str, units: Units) -> str:
    """Bare numbers take the display unit ("3 down" -> "3 cm down"): in a conversation they continue turns
    that were asked in it. nav2d reads bare numbers as cells already."""
    if units.whole:
        return text
    return BARE_NUMBER.sub(lambda m: f"{m.group(1)} {units.unit}", text)
