"""What agents write around the directions: distances with units, signs, axes, final-position verbs and
the asks this service cannot carry out. Read out of the raw text before the rules (:mod:`nudge.text.rules`)
split it into clauses, because the rules' word tokenizer drops what matters here ("-3" and "2.5" lose
their sign and decimals, "+x" its sign, "2cm" is glued).

:func:`prepare` rewrites a text into one the rules read, and returns what it took out:

1. **Refusals first**, each with its reason: text that is not English (the message quotes the caller's
   own characters), asks about joints, speed or timing (:data:`OUT_OF_SCOPE`): this service changes where
   the plane point ends, and turning "rotate the elbow" into a move would be a misread.
2. **Quantities**: a number (digits with sign and decimals, or number words: "three", "an", "half a",
   "one and a half") followed by a unit (:data:`UNITS`: cm, mm, m, inches, feet, cells, steps) becomes one
   token ``qtya``, ``qtyb``, ... that the rules take as the clause's size. A number without a unit keeps
   its digits; the rules decide what it means in the domain (nav2d: cells; reacher: refused, naming
   the units it reads).
3. **Vectors and axes**: "(2, -1)", "dx=+2cm dy=0", "+3 in x", "the y coordinate", "positive x axis",
   "-y", "increase x" become direction words or an axis token (``xaxis``/``yaxis``) whose sign comes
   from its quantity.
4. **Words the rules would misread**: "end up", "finish", "stop" name where the point ends, not a
   direction ("end up further right" is right, not up and right); "upper", "top", "bottom", "north-east"
   and "corner" name corners.
"""

from __future__ import annotations

import difflib
import re
import unicodedata
from dataclasses import dataclass

from nudge.errors import InvalidInput

UNITS: dict[str, tuple[str, float]] = {}
"""Unit word -> (canonical unit, its size in that unit's family base: cm for lengths, 1 for counts)."""
for _words, _unit, _size in (
        (("cm", "cms", "centimeter", "centimeters", "centimetre", "centimetres", "centi"), "cm", 1.0),
        (("mm", "millimeter", "millimeters", "millimetre", "millimetres", "mil", "mils"), "cm", 0.1),
        (("m", "meter", "meters", "metre", "metres"), "cm", 100.0),
        (("dm", "decimeter", "decimeters", "decimetre", "decimetres"), "cm", 10.0),
        (("in", "inch", "inches", '"', "″"), "cm", 2.54),
        (("ft", "foot", "feet"), "cm", 30.48),
        (("cell", "cells", "square", "squares", "sq", "sqs", "tile", "tiles", "grid cell", "grid cells", "block",
          "blocks", "space", "spaces"), "cell", 1.0),
        (("step", "steps", "notch", "notches", "times"), "step", 1.0),
        (("unit", "units"), "", 1.0)):
    for _w in _words:
        UNITS[_w] = (_unit, _size)

NUMBER_WORDS = {w: float(i) for i, w in enumerate(
    "zero one two three four five six seven eight nine ten eleven twelve thirteen fourteen fifteen sixteen "
    "seventeen eighteen nineteen twenty".split())}
NUMBER_WORDS.update({"thirty": 30.0, "forty": 40.0, "fifty": 50.0, "a hundred": 100.0, "hundred": 100.0,
                     "three quarters of a": 0.75, "three quarters of an": 0.75, "three quarters": 0.75,
                     "a": 1.0, "an": 1.0, "one single": 1.0, "a full": 1.0, "a thousand": 1000.0, "thousand": 1000.0, "one full": 1.0, "a whole": 1.0,
                     "half a": 0.5, "half an": 0.5, "a half": 0.5, "half": 0.5, "a quarter": 0.25,
                     "quarter of a": 0.25, "a quarter of a": 0.25, "a couple of": 2.0, "a couple": 2.0,
                     "couple of": 2.0, "a few": 3.0, "few": 3.0, "a pair of": 2.0})
"""Numbers in words that may stand before a unit ("three centimetres", "an inch", "half a cm")."""

OUT_OF_SCOPE: dict[str, tuple[str, ...]] = {
    "joint": ("joint", "joints", "elbow", "shoulder", "wrist", "clockwise", "counterclockwise",
              "anticlockwise", "counter clockwise", "anti clockwise", "rotate", "rotation", "rotating", "twist",
              "bend", "flex", "extend the arm", "straighten", "torque", "torques", "theta", "radian", "radians",
              "degrees", "deg", "angle", "angles", "qpos", "link", "links"),
    "speed": ("faster", "slower", "quicker", "quickly", "slowly", "speed", "speeds", "velocity", "velocities",
              "accelerate", "decelerate", "acceleration", "hurry", "rapidly", "pace", "gently slow",
              "speed up", "slow down", "more quickly", "less quickly", "rush", "jerk", "smoother",
              "per second", "per sec", "a second"),
    "timing": ("earlier", "later", "sooner", "delay", "delayed", "timing", "millisecond", "milliseconds", "wait",
               "pause", "duration", "in half the time", "on time", "hold it there", "linger", "more time",
               "less time", "in time", "take longer", "takes longer", "quicker finish", "too long", "timesteps",
               "time steps", "fewer steps", "fewer timesteps"),
}
"""Asks about joints, speed or timing: refused, since feedback here changes where the plane point ends."""
SCOPE_REASON = {
    "joint": "asks about the arm's joints, but feedback here changes where the {point} ends",
    "speed": "asks about speed, but feedback here changes where the {point} ends, not how fast it gets there",
    "timing": "asks about timing, but feedback here changes where the {point} ends, not when",
}

FOREIGN_WORDS = frozenset(
    # Spanish, French, German, Italian, Portuguese, Dutch words for directions, sizes and requests
    "arriba abajo izquierda derecha mueve mover mueva más menos poco hacia por favor un una "
    "haut bas gauche droite déplace déplacer bouge plus moins peu vers s'il plaît le la les un une "
    "oben unten links rechts nach bewege bewegen mehr weniger etwas bitte ein eine nach "
    "sopra sotto sinistra destra muovi più meno poco verso per favore "
    "cima baixo esquerda direita mova mais menos pouco para "
    "omhoog omlaag rechts beweeg meer minder".split())
"""Words of other languages a caller might write feedback in: two or more, and no English direction word,
is a text in another language."""
MATH_LETTERS = frozenset("ΔδθφλμπΣ")
"""Greek letters a machine writes in English text ("Δy = +0.8 cm"): no sign of another language."""
ARROWS = {"↑": " up ", "↓": " down ", "←": " left ", "→": " right ", "↗": " up right ", "↖": " up left ",
          "↘": " down right ", "↙": " down left ", "⬆": " up ", "⬇": " down ", "⬅": " left ", "➡": " right "}
ENGLISH_DIRECTIONS = frozenset("up down left right higher lower upward downward leftward rightward".split())

FINAL_VERBS = ("ends up", "end up", "ended up", "ending up", "wind up", "winds up", "finish up", "finishes up",
               "ends", "end", "ended", "ending", "finish", "finishes", "finished", "finishing", "lands", "land",
               "landed", "stops", "stop", "stopped", "settles", "settle", "comes to rest", "come to rest",
               "terminates", "terminate", "come to a stop", "comes to a stop", "come to a halt", "comes to a halt",
               "halts", "halt", "arrives", "arrive", "final", "finally", "end point", "endpoint",
               "end position", "final position", "resting")
"""Words that say where the point ends: dropped, since "end up" is no "up"."""
PAST_FINAL = frozenset(("ended", "finished", "landed", "stopped", "settled", "terminated", "arrived", "halted"))
"""Of those, the past tense says where it is ("it finished a bit high"): kept as "ended" for the rules' state
reading (a state is corrected: the ask is the other way)."""

CORNERS = {"upper": "up", "top": "up", "bottom": "down", "northeast": "north east", "northwest": "north west",
           "southeast": "south east", "southwest": "south west", "ne": "north east", "nw": "north west",
           "se": "south east", "sw": "south west", "corner": "", "corners": "", "diagonal": " diagmark ",
           "diagonally": " diagmark ", "quadrant": "", "side": ""}
"""Corner words, rewritten into the rules' direction words ("upper left" -> "up left")."""

AXIS_TOKEN = {"x": "xaxis", "y": "yaxis"}
HORIZONTAL = re.compile(r"\b(?:the\s+)?horizontal(?:ly)?(?:\s+(?:position|placement|coordinate|component|offset))?\b")
VERTICAL = re.compile(r"\b(?:the\s+)?vertical(?:ly)?(?:\s+(?:position|placement|coordinate|component|offset))?\b")
_TARGET = (r"(?:the\s+|its\s+|my\s+|our\s+)?(?:target|goal|mark|desired\s+(?:position|point|spot|location|end)|"
           r"where\s+(?:i|we|you)\s+wanted\s+it|where\s+it\s+should\s+(?:be|end|have\s+ended)|set\s*point)")
REFERENCE = re.compile(rf"\b(below|above|under|over|beneath|left|right|higher|lower|further|farther)\s+"
                       rf"(?:of\s+|than\s+|from\s+)?{_TARGET}\b")
REFERENCE_IT = re.compile(r"\b(below|above|under|beneath|(?:left|right)\s+of)\s+it\b")
COORDINATED_REFERENCE = re.compile(
    rf"\b(below|above|under|over|beneath|left|right|higher|lower)(?:\s+of)?\s+and\s+((?:\S+\s+){{0,4}}?)"
    rf"(below|above|under|over|beneath|left|right|higher|lower)\s+(?:of\s+|than\s+|from\s+)?{_TARGET}\b")
"""Two sides against one reference ("1 cm above and 2 cm right of the goal"): both are corrections."""
RELATIVE_REFERENCE = re.compile(rf"\b(?:relative\s+to|with\s+respect\s+to|from|off)\s+{_TARGET}\b")
DIRECTION_WORDS = "up|down|left|right|higher|lower|upward|downward|leftward|rightward|north|south|east|west"
SIGNED_AXIS = {("x", 1): "right", ("x", -1): "left", ("y", 1): "up", ("y", -1): "down"}
INCREASE = ("increase", "increment", "add to", "raise", "bump up", "bump")
DECREASE = ("decrease", "decrement", "reduce", "subtract from", "lessen", "drop", "lower", "shrink")

_NUMBER = r"[+\-]?(?:\d+(?:\.\d+)?|\.\d+)"
_WORD_NUMBER = "|".join(sorted((re.escape(w) for w in NUMBER_WORDS), key=len, reverse=True))
_UNIT = "|".join(sorted((re.escape(u) for u in UNITS), key=len, reverse=True))
# "in" is a unit only where it cannot be the preposition ("3 in x", "2 in the y direction")
# "in" is a unit only where it cannot be the preposition ("3 in x", "2 in the y direction")
NOT_INCH = re.compile(r"\s*(?:x|y|the|a|an|this|that|its|it|positive|negative|plus|minus|[+\-]|total|each|both|one|"
                      r"front|place)\b")
QUANTITY = re.compile(
    rf"(?<![\w.])(?P<num>{_NUMBER}|(?:{_WORD_NUMBER}))(?P<half> and a half)?(?:\s*|-)(?P<unit>{_UNIT})(?![\w])"
    rf"(?P<after_half>\s+and\s+a\s+half\b)?", re.IGNORECASE)
RANGE = re.compile(rf"(?<![\w.])(?:between\s+(?P<lo>{_NUMBER})\s*(?:{_UNIT})?\s+and\s+(?P<hi>{_NUMBER})|"
                   rf"(?P<lo2>\d+(?:\.\d+)?)\s*(?:-|to)\s*(?P<hi2>\d+(?:\.\d+)?))\s*(?P<unit>{_UNIT})?(?![\w])")
"""A range of sizes ("2-3 cm", "between 4 and 6 mm", "1 to 2 cm"): its middle."""
CLOCK = re.compile(r"\b(?:at\s+)?t\s*=\s*\d+(?:\.\d+)?\s*s\b|\b\d{1,2}(?::\d\d)?\s*(?:am|pm)\b|\b\d+\s*/\s*\d+\b|"
                   r"#\s*\d+\b|\bseed\s*\d+\b")
"""Numbers that are no size: a timestamp ("t=3.2 s"), a time of day ("3am"), a score ("9/10"), an id ("#204")."""
INDEXED = re.compile(rf"\b(?:attempt|episode|rollout|trial|run|iteration|step|test|case|sample|figure|fig|frame|"
                     rf"turn|round|epoch|version|row|column|col|line|item|no)\s*(?:#|no\.?|number)?\s*\d+\b"
                     rf"(?!\s*(?:{_UNIT}|{DIRECTION_WORDS})\b)(?:\s*:)?")
"""An index in commentary ("on attempt 3", "episode 12", "Step 1:"): no size. A direction after it makes it a
move ("step 2 right")."""
GRID_SIZE = re.compile(r"\b\d+\s*(?:x|by|×)\s*\d+(?:\s+grid)?\b")
LIST_MARK = re.compile(r"(?:^|(?<=[\s,;:.]))\(?\d+[.)](?=\s)")
FIRST_MARK = re.compile(r"(?:^|[\s(:])\(?1[.)]\s")
SECOND_MARK = re.compile(r"[\s(,;]\(?2[.)]\s")
LIST_MARK_AFTER_PUNCTUATION = re.compile(r"(?:^|(?<=[,;:.!?]\s))\d+[.)](?=\s)")
NUMBERED_LIST = re.compile(r"\s*(?:1[.)]|\(1\))\s")
ORDINAL = re.compile(r"\b(?:\d+(?:st|nd|rd|th)|first(?:ly)?|second(?:ly)?|third(?:ly)?|finally|lastly)\b\s*[:,]?")
BULLET = re.compile(r"(?:^|(?<=\s))[-*•](?=\s)")
DIRECTION_COLON = re.compile(r"\b(up|down|left|right|x|y)\s*:")
COUNTED_NOUN = re.compile(r"\b(?:one|two|three|four|five|a couple of|a few|several|\d+)\s+(?:small\s+|minor\s+|quick\s+)?"
                          r"(?:adjustments?|changes?|things?|points?|tweaks?|corrections?|issues?|problems?|"
                          r"suggestions?|notes?|remarks?|attempts?|tries|episodes?|rollouts?|trials?|runs?)\b")
"""A count of things in commentary ("two small adjustments"): no size."""
PRONOUN_ONE = re.compile(r"\b(close|good|nice|great|that|this|the|which|last|other|another|each|any|no)\s+one\b")
LONG_UNITS = sorted(u for u in UNITS if len(u) >= 5)
MISSPELT_UNIT = re.compile(rf"(?<![\w.])(?P<num>{_NUMBER})\s*(?P<word>[a-z]{{5,}})\b")
"""A number before a word close to a long unit word ("2 centimetrs")."""
BARE_NUMBER = re.compile(rf"(?<![\w.]){_NUMBER}(?![\w.])")
VECTOR = re.compile(rf"[\(\[]\s*(?P<x>{_NUMBER})\s*(?P<ux>{_UNIT})?\s*[,;]\s*(?P<y>{_NUMBER})\s*(?P<uy>{_UNIT})?\s*"
                    rf"[\)\]]\s*(?P<unit>{_UNIT})?(?![\w])")
COMPONENT = re.compile(rf"(?:\b(?:d|delta\s*)|Δ)(?P<axis>[xy])(?:_(?P<key_unit>{_UNIT}))?\b\s*[\"']?\s*[=:]?\s*[\"']?\s*(?P<num>{_NUMBER})"
                       rf"\s*(?P<unit>{_UNIT})?(?![\w])", re.IGNORECASE)
BOTH_AXES = re.compile(rf"\b(?:(?P<verb>increase|decrease|raise|lower|reduce|add to|subtract from|shift|move)\s+)?"
                       rf"(?:both\s+)?(?:the\s+)?x\s+and\s+y(?:\s+(?:coordinates?|values?|components?))?\s+"
                       rf"(?:by\s+|each\s+by\s+)?(?P<num>{_NUMBER})\s*(?P<unit>{_UNIT})?(?![\w])")
"""One size for both axes: "increase both x and y by 1 cm"."""
PAIR = re.compile(rf"\b(?:delta|offset|displacement|shift|change|move|translation|dxdy|dx,\s*dy)\s*[:=]?\s*"
                  rf"(?P<x>{_NUMBER})\s*(?P<ux>{_UNIT})?\s*(?:,\s*|\s+)(?P<y>{_NUMBER})\s*(?P<uy>{_UNIT})?(?P<unit>)(?![\w.])")
"""Two numbers after a word for a change, no brackets: "delta: -1, -1"."""
AXIS_NUMBER = re.compile(rf"\b(?P<axis>[xy])\s*(?:[=:]\s*(?P<num>{_NUMBER})|(?P<snum>[+\-](?:\d+(?:\.\d+)?|\.\d+)))\s*"
                         rf"(?P<unit>{_UNIT})?(?![\w.])")
"""An axis with a signed number: "x+2", "y = -1 cm"."""
DECLARED_UNIT = re.compile(rf"(?<=[\}}\]\)])\s*(?P<unit4>{_UNIT})\s*$|[\(\[]\s*(?:in\s+)?(?P<unit>{_UNIT})\s*[\)\]]|\bin\s+(?P<unit2>cm|mm|centimet(?:er|re)s|"
                           rf"millimet(?:er|re)s|met(?:er|re)s|inches|cells)\b|_(?P<unit3>cm|mm|m|in|cells?)\b|\bunits?[\"']?\s*[=:]\s*[\"']?(?P<unit5>{_UNIT})\b[\"']?")
"""A unit stated once for the text's numbers: "displacement (cm): [1.2, -0.4]", "dx_cm", "in cm"."""
COMMA_DECIMAL = re.compile(rf"(?<![\d(\[,.])(\d+),(\d{{1,2}})(?=\s*(?:{_UNIT})\b)")
"""A decimal comma before a unit ("1,5 cm"); never inside a vector "(2,3)"."""
XML_TAG = re.compile(r"<[^<>]{0,64}>")
XML_ATTRIBUTE = re.compile(rf"\b(dx|dy|x|y)\s*=\s*[\"']\s*({_NUMBER})\s*({_UNIT})?\s*[\"']")
XML_ELEMENT = re.compile(rf"<(dx|dy|x|y)\b[^<>]{{0,48}}>\s*({_NUMBER})\s*</\1\s*>")
POSITION = re.compile(rf"\b(?:at|position|located|coordinates?|pos|is)\s*[:=]?\s*[\(\[]\s*{_NUMBER}\s*(?:{_UNIT})?\s*[,;]\s*"
                      rf"{_NUMBER}\s*(?:{_UNIT})?\s*[\)\]]\s*(?:{_UNIT})?(?![\w])")
RIGHT_ADVERB = re.compile(r"\bright(?=\s+(?:next to|at (?:the|its|a|my)|on (?:the|target)|there|here|now|away|where|"
                          r"beside|in front|behind|before|after|into|onto|up against|against)\b)")
RIGHT_JUDGED = re.compile(r"\b(exactly|just|quite|perfectly|all|looks|is|s|are|was|seems|spot|that's|thats)\s+right\b"
                          r"(?!\s*(?:of|side|hand|-hand|by|\d|qty|\+|-))")
HEDGES = re.compile(r"\b(?:more or less|give or take|or so|or thereabouts|something like|circa|not sure|i think|"
                    r"i guess|i reckon|i d say|i'd say|i would say|maybe|probably|perhaps|possibly|kinda|kind of|"
                    r"sort of|sorta|um+|uh+|hmm+|er|erm|abt|approximately|approx\.?|approximately|roughly|around|"
                    r"about|some\s+(?=\d))\b|~|(?<=\d)\s*-?ish\b|\bish\b")
"""Words that hedge a size without changing it ("more or less 2 cm" is 2 cm, and no "less")."""
PARTICLES = re.compile(r"\b(?:lines?|lined|lining|match(?:es)?|matched|catch(?:es)?|pick(?:s)?|set(?:s)?|make(?:s)?|"
                       r"shows?|show(?:ed)?|sum(?:s)?|add(?:s)? up to|line)\s+up\b|\bup to(?=\s+(?:the|a|an|its|it)\b)")
"""Verbs whose "up" is no direction ("so that it lines up with the target")."""
SIGNED_AXIS_RE = re.compile(r"(?<![\w])(?P<sign>[+\-])\s?(?P<axis>[xy])\b(?:[\s-]*(?:axis|direction))?")
AXIS_SIGN_RE = re.compile(r"\b(?P<axis>[xy])\s?(?P<sign>[+\-])(?![\w\d.])")
NAMED_AXIS_RE = re.compile(
    r"\b(?:the\s+)?(?P<dir>positive|negative|plus|minus|increasing|decreasing)\s+(?P<axis>[xy])\b"
    r"(?:[\s-]*(?:axis|direction|coordinate|value|component))?")
AXIS_RE = re.compile(
    r"\b(?:(?:in|along|on|of)\s+)?(?:the\s+)?(?P<axis>[xy])\b(?:[\s-]*(?:axis|direction|coordinate|value|component|"
    r"position))?", re.IGNORECASE)


@dataclass(frozen=True)
class Quantity:
    # the signed number as written ("-3", "2.5", "three")
    text: str
    # the signed value in ``unit``
    value: float
    # "cm" (any length, converted), "cell", "step" (feedback steps), or "" (no unit written)
    unit: str
    # the number carried a sign ("+3", "-1"): it sets the direction on an axis
    signed: bool = False


@dataclass(frozen=True)
class Prepared:
    # the text for the rules: quantities as ``qtya``..., axes as ``xaxis``/``yaxis``, final verbs dropped
    text: str
    # the quantities, in the order of their tokens
    quantities: tuple[Quantity, ...]
    # what was rewritten, for people
    notes: tuple[str, ...]
    # anything was rewritten (then the grammar, which knows none of it, is not asked)
    changed: bool


def token(i: int) -> str:
    """The i-th quantity's token: letters only, so the rules' tokenizer keeps it whole."""
    return "qty" + "abcdefghijklmnopqrstuvwxyz"[i]


def index_of(tok: str) -> int | None:
    return ord(tok[3]) - ord("a") if len(tok) == 4 and tok.startswith("qty") and tok[3].isalpha() else None


MAX_QUANTITIES = 8
"""Most quantities one text may hold (each clause takes one per axis; the rules read 4 clauses)."""


def _value(num: str, half: bool = False) -> tuple[float, bool]:
    n = num.strip().lower()
    signed = n[:1] in "+-"
    v = float(n) if n[:1].isdigit() or n[:1] in "+-." else NUMBER_WORDS[n]
    return v + (0.5 if half else 0.0), signed


def not_english(text: str) -> str | None:
    """Why ``text`` is not English feedback, or None: letters outside Latin script, or two or more words of
    other languages' direction vocabulary and none of English's."""
    letters = [c for c in text if c.isalpha() and c not in MATH_LETTERS]
    other = [c for c in letters if "LATIN" not in unicodedata.name(c, "")]
    if len(other) >= 2 and len(other) >= 0.3 * len(letters):
        return "it is not written in English (letters outside the Latin alphabet)"
    ws = re.findall(r"[^\W\d_]+(?:'[^\W\d_]+)?", text.lower())
    foreign = [w for w in ws if w in FOREIGN_WORDS]
    accented = [w for w in ws if any(unicodedata.decomposition(c) for c in w)]
    english = [w for w in ws if w in ENGLISH_DIRECTIONS]
    if not english and (len(set(foreign)) >= 2 or (accented and foreign)):
        return f"it reads as another language ({', '.join(repr(w) for w in (foreign or accented)[:3])})"
    return None


HOLD_LONGER = re.compile(r"\b(?:hold|stay|keep|remain|rest|wait)\b.*\b(?:longer|shorter|for (?:a|an|\d+)|more time|less time)\b")


def out_of_scope(text: str, point: str) -> str | None:
    """Why ``text`` asks what feedback here cannot change (joints, speed, timing), or None."""
    t = " " + " ".join(re.findall(r"[a-z]+|\d+", CLOCK.sub(" ", text.lower()))) + " "
    # "earlier" asks for timing after a verb of motion ("arrive earlier"), not "the confusion earlier"
    for word in ("earlier", "later", "sooner"):
        if f" {word} " in t and not re.search(rf" (?:go|move|reach|arrive|get|stop|finish|end|start|happen|come|be|"
                                               rf"react|respond)(?: \w+){{0,3}} {word} ", t):
            t = t.replace(f" {word} ", " ")
    seconds = re.search(r" (?:\d+|a|an|one|two|three|half a|a half|a couple of) (?:s|sec|secs|second|seconds|ms) ", t)
    if seconds and re.search(r" (?:a|one) (?:second|sec) (?:time|try|attempt|go|pass|round|look) ", t):
        seconds = None
    if seconds:
        return f"{SCOPE_REASON['timing'].format(point=point)} ({seconds.group(0).strip()!r})"
    if HOLD_LONGER.search(t):
        return f"{SCOPE_REASON['timing'].format(point=point)} ('{HOLD_LONGER.search(t).group(0).strip()}')"
    for kind, phrases in OUT_OF_SCOPE.items():
        hit = next((p for p in phrases if f" {p} " in t), None)
        if hit is not None:
            return f"{SCOPE_REASON[kind].format(point=point)} ({hit!r})"
    return None


def prepare(text: str, *, point: str = "fingertip") -> Prepared:
    """The rewrite above; raises InvalidInput for the refusals of step 1."""
    if not isinstance(text, str) or not text.strip():
        raise InvalidInput("feedback text is empty; try for example 'reach higher' or 'move 2 cm to the left'")
    why = not_english(text)
    if why is not None:
        raise InvalidInput(f"cannot read {text!r}: {why}; write the feedback in English, e.g. 'reach higher'")
    t = unicodedata.normalize("NFKC", text).replace("\u2212", "-").replace("\u2013", "-").replace("\u2019", "'")
    for arrow, words in ARROWS.items():
        t = t.replace(arrow, words)
    t = t.lower()
    # "not 100% sure": a percentage here is a hedge, never a size
    t = re.sub(r"(?<![\w.])\d+(?:\.\d+)?\s*(?:%|percent\b|per cent\b)", " ", t)
    why = out_of_scope(t, point)
    if why is not None:
        raise InvalidInput(f"cannot carry out {text!r}: it {why}; say where it should end instead, "
                           "e.g. 'move 2 cm to the left' or 'reach higher'")
    notes: list[str] = []
    quantities: list[Quantity] = []
    original = t

    def add(q: Quantity) -> str:
        if len(quantities) >= MAX_QUANTITIES:
            raise InvalidInput(f"feedback names more than {MAX_QUANTITIES} quantities; one per direction is read")
        quantities.append(q)
        return token(len(quantities) - 1)

    def unit_of(*units: str | None) -> tuple[str, float]:
        u = next((u for u in units if u), None) or default
        return UNITS.get(u.strip().lower(), ("", 1.0))

    def both(m: re.Match) -> str:
        unit, size = unit_of(m.group("unit"))
        v, signed = _value(m.group("num"))
        verb = m.group("verb") or ""
        q = [add(Quantity(m.group("num") + (m.group("unit") or ""), v * size, unit, signed)) for _ in range(2)]
        return f" {verb} {q[0]} xaxis and {verb} {q[1]} yaxis "

    def vector(m: re.Match) -> str:
        parts = []
        for axis in ("x", "y"):
            unit, size = unit_of(m.group("u" + axis), m.group("unit"))
            v, _ = _value(m.group(axis))
            parts.append(f"{add(Quantity(m.group(axis), v * size, unit, True))} {AXIS_TOKEN[axis]}")
        return " " + " and ".join(parts) + " "

    def component(m: re.Match) -> str:
        unit, size = unit_of(m.group("unit"), m.group("key_unit"))
        v, _ = _value(m.group("num"))
        return f" {add(Quantity(m.group('num'), v * size, unit, True))} {AXIS_TOKEN[m.group('axis').lower()]} "

    t = HEDGES.sub(" ", t)
    # "came up 4 cells short": no "up"
    t = re.sub(r"\b(c[oa]mes?|fell|falls?) up\b(?=[^.;]*\bshort\b)", " ", t)
    # "short of the target" has not reached it: no correction of a move past it
    t = re.sub(r"\b(?:short|shy) of (?:the |its )?(?:target|goal|mark)\b", " short ", t)
    t = PARTICLES.sub(" ", t)
    # "that's exactly right", "right next to the target": no direction "right"
    t = RIGHT_ADVERB.sub(" ", t)
    t = RIGHT_JUDGED.sub(lambda m: f"{m.group(1)} fine", t)
    declared = DECLARED_UNIT.search(t)
    default = ""
    if declared is not None:
        default = next(u for u in declared.groups() if u)
        t = t[:declared.start()] + " " + t[declared.end():]
    t = re.sub(r"[\(\[]\s*(?:dx|x|Δx|delta x)\s*,\s*(?:dy|y|Δy|delta y)\s*[\)\]]\s*[=:]?", " ", t)  # "(dx, dy) = (4, 0)"
    t = XML_ELEMENT.sub(lambda m: f" {m.group(1)}={m.group(2)} ", t)
    # a tag keeps only its components: <move dx="7" dy="0"/> is dx=7 dy=0
    t = XML_TAG.sub(lambda m: " " + " ".join(f"{a}={v}{u}" for a, v, u in XML_ATTRIBUTE.findall(m.group(0))) + " ", t)
    # "ended at (2.0, 6.0) cm, target at (4.0, 3.0)": positions, not changes
    t, positions = POSITION.subn(" ", t)
    if positions:
        notes.append("a position (x, y) is no change: passed over")
    t = COMMA_DECIMAL.sub(r"\1.\2", t)
    t = BOTH_AXES.sub(both, t)
    t = VECTOR.sub(vector, t)
    t = PAIR.sub(vector, t)
    t = COMPONENT.sub(component, t)

    def axis_number(m: re.Match) -> str:
        unit, size = unit_of(m.group("unit"))
        v, _ = _value(m.group("num") or m.group("snum"))
        return f" {add(Quantity(m.group(0).strip(), v * size, unit, True))} {AXIS_TOKEN[m.group('axis')]} "

    def ranged(m: re.Match) -> str:
        unit, size = unit_of(m.group("unit"))
        lo, _ = _value(m.group("lo") or m.group("lo2"))
        hi, _ = _value(m.group("hi") or m.group("hi2"))
        notes.append(f"{m.group(0).strip()!r}: the middle of the range")
        return f" {add(Quantity(m.group(0).strip(), (lo + hi) / 2 * size, unit, False))} "

    def misspelt(m: re.Match) -> str:
        close = difflib.get_close_matches(m.group("word"), LONG_UNITS, n=1, cutoff=0.8)
        if not close:
            return m.group(0)
        unit, size = UNITS[close[0]]
        v, signed = _value(m.group("num"))
        notes.append(f"{m.group('word')!r} read as {close[0]!r}")
        return f" {add(Quantity(m.group(0).strip(), v * size, unit, signed))} "

    def quantity(m: re.Match) -> str:
        if m.group("unit").lower() == "in" and NOT_INCH.match(m.string, m.end()):
            return m.group(0)
        unit, size = unit_of(m.group("unit"))
        v, signed = _value(m.group("num"), bool(m.group("half") or m.group("after_half")))
        return f" {add(Quantity(m.group(0).strip(), v * size, unit, signed))} "

    t = CLOCK.sub(" ", t)
    t = INDEXED.sub(" ", t)
    t = GRID_SIZE.sub(" ", t)
    # "1. go left 2. then down": list markers, when the text is a numbered list (else "by 3." ends a sentence)
    numbered = NUMBERED_LIST.match(t) or (FIRST_MARK.search(t) and SECOND_MARK.search(t))
    t = (LIST_MARK if numbered else LIST_MARK_AFTER_PUNCTUATION).sub(" , ", t)
    t = ORDINAL.sub(" , ", t)
    t = BULLET.sub(" , ", t)
    t = DIRECTION_COLON.sub(r"\1 ", t)
    t = PRONOUN_ONE.sub(r"\1", t)
    t = COUNTED_NOUN.sub(" ", t)
    t = AXIS_NUMBER.sub(axis_number, t)
    t = RANGE.sub(ranged, t)
    t = QUANTITY.sub(quantity, t)
    t = MISSPELT_UNIT.sub(misspelt, t)

    def bare(m: re.Match) -> str:
        v, signed = _value(m.group(0))
        unit, size = unit_of()
        if not unit and not signed and v == int(v) and "." not in m.group(0):
            return m.group(0)  # a whole unsigned number: the rules read it as they always have
        return f" {add(Quantity(m.group(0), v * size, unit, signed))} "

    t = BARE_NUMBER.sub(bare, t)
    # axes: signed ("+x", "x+", "positive x axis"), moved ("increase the y coordinate"), or named ("in x")
    t = SIGNED_AXIS_RE.sub(lambda m: f" {SIGNED_AXIS[(m.group('axis'), 1 if m.group('sign') == '+' else -1)]} ", t)
    t = AXIS_SIGN_RE.sub(lambda m: f" {SIGNED_AXIS[(m.group('axis'), 1 if m.group('sign') == '+' else -1)]} ", t)
    t = NAMED_AXIS_RE.sub(lambda m: f" {SIGNED_AXIS[(m.group('axis'), 1 if m.group('dir') in ('positive', 'plus', 'increasing') else -1)]} ", t)
    for words, sign in ((INCREASE, 1), (DECREASE, -1)):
        for w in words:
            t = re.sub(rf"\b{w}\s+(?:the\s+|its\s+)?(?P<axis>[xy])\b(?:[\s-]*(?:axis|coordinate|value|component|"
                       r"position))?", lambda m, s=sign: f" {SIGNED_AXIS[(m.group('axis'), s)]} ", t)
    t = AXIS_RE.sub(lambda m: f" {AXIS_TOKEN[m.group('axis').lower()]} ", t)
    t = HORIZONTAL.sub(" xaxis ", t)
    t = VERTICAL.sub(" yaxis ", t)
    # "2 cm below the target", "left of the goal", "relative to the target": where it is against where it
    # should be, a correction (the rules reverse "pastref")
    t = COORDINATED_REFERENCE.sub(lambda m: f"{m.group(1)} pastref and {m.group(2)}{m.group(3)} pastref", t)
    t = REFERENCE.sub(lambda m: f"{m.group(1)} pastref", t)
    if "pastref" in t:  # "3 cm right of the target and 2 cm above it": "it" is the target
        t = REFERENCE_IT.sub(lambda m: f"{m.group(1)} pastref", t)
    t = RELATIVE_REFERENCE.sub(" pastref ", t)
    for phrase in FINAL_VERBS:
        if phrase.endswith(" up"):
            # "end up further right": a particle; "finish up and to the right": a direction
            t, n = re.subn(rf"\b{re.escape(phrase)}\b(?!\s*(?:and\b|,|\.|;|!|\?|$|to the\b))", " ", t)
            if n:
                notes.append(f"{phrase!r} says where it ends, not 'up'")
            t = re.sub(rf"\b{re.escape(phrase.removesuffix(' up'))}\b(?= up\b)", " ", t)
        elif phrase in PAST_FINAL:
            t = re.sub(rf"\b{re.escape(phrase)}\b", " ended ", t)
        else:
            t = re.sub(rf"\b{re.escape(phrase)}\b", " ", t)
    for word, repl in CORNERS.items():
        t = re.sub(rf"\b{word}\b", f" {repl} ", t)
    # components one after the other ("dx=2 dy=-1", "x+2 y-1") are clauses of their own
    t = re.sub(r"(qty[a-z] [xy]axis)\s+(?=(?:and\s+)?qty[a-z] [xy]axis)", r"\1 and ", t)
    # "1 down 3 left": two sized moves in one run of words are two clauses
    t = re.sub(rf"((?:\d+|qty[a-z])\s+(?:{DIRECTION_WORDS}))\s+(?=(?:\d+|qty[a-z])\s+(?:{DIRECTION_WORDS})\b)", r"\1 and ", t)
    t = re.sub(r"\s+", " ", t).strip()
    for i, q in enumerate(quantities):
        shown = f"{q.value:g} {q.unit}" if q.unit else f"{q.value:g} (no unit)"
        notes.append(f"{q.text!r} -> {shown}")
    return Prepared(t, tuple(quantities), tuple(notes), t != re.sub(r"\s+", " ", original).strip())
