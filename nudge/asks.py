"""The structured ask: the change of where the plane point ends, in the domain's display unit.

Every feedback text is read into one :class:`Ask` (:mod:`nudge.text`), and a caller may send one directly
instead of text. The answer returns it as "asked", so a caller sees what will be executed before it
trusts the result.

* **Sized** asks name the change to realize: reacher ``dx, dy`` in cm of the final fingertip, nav2d in
  whole cells. They are met in execution, within tolerance (:mod:`nudge.judging`).
* **Unsized** asks name a direction only ("reach higher", "a bit to the left"): they keep the feedback's
  one-step meaning, λ = ``steps`` along the label's vector, and ``dx, dy`` hold that nominal step (one
  step is ``Domain.step_display`` along an axis) so that a caller still sees a change in units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nudge.errors import InvalidInput
from nudge.judging import SIZE_TOLERANCE_MIN_DISPLAY

MAX_ASK_DISPLAY = 1000.0
"""Largest |dx| or |dy| read from a request, in display units: far beyond either domain's workspace, and
small enough that no arithmetic on it overflows."""


@dataclass(frozen=True)
class Ask:
    # change along x (right +), in the domain's display unit (reacher cm, nav2d cells)
    dx: float
    # change along y (up +), in the same unit
    dy: float
    # True: (dx, dy) is the change to realize; False: only its direction counts, at ``steps`` feedback steps
    sized: bool
    # feedback steps (λ along the label's vector) of an unsized ask ("a bit" 0.5); 1 for a sized ask
    steps: float = 1.0

    @property
    def length(self) -> float:
        return math.hypot(self.dx, self.dy)

    def plane(self, display_scale: float) -> np.ndarray:
        """(2,) the change in plane units (display units / ``display_scale``)."""
        return np.array([self.dx, self.dy], np.float64) / float(display_scale)

    def signs(self) -> tuple[int, int]:
        """(sign dx, sign dy), each -1, 0 or 1."""
        return (int(math.copysign(1, self.dx)) if self.dx else 0, int(math.copysign(1, self.dy)) if self.dy else 0)


def checked(dx: float, dy: float, sized: bool, steps: float, *, whole: bool, unit: str) -> Ask:
    """An ask from a request, validated: finite, in range, whole where the domain moves in whole units."""
    for name, v in (("dx", dx), ("dy", dy), ("steps", steps)):
        if not math.isfinite(v):
            raise InvalidInput(f"ask.{name} is {v}; expected a finite number")
        if abs(v) > MAX_ASK_DISPLAY:
            raise InvalidInput(f"ask.{name} is {v:g}; expected |{name}| <= {MAX_ASK_DISPLAY:g} ({unit})")
    if sized and whole and (dx != int(dx) or dy != int(dy)):
        raise InvalidInput(f"ask ({dx:g}, {dy:g}) is not whole: this domain moves in whole {unit}")
    if not sized and (dx, dy) == (0.0, 0.0) and steps != 0:
        raise InvalidInput("an unsized ask needs a direction: set dx and dy (their signs give it), or sized "
                           "with dx = dy = 0 to stay")
    return Ask(float(dx), float(dy), bool(sized), float(steps) if not sized else 1.0)


def render(ask: Ask, unit: str, *, whole: bool) -> str:
    """"2.0 cm left and 1.0 cm up" / nav2d "3 cells right"; "stay" for no change."""
    parts = []
    for v, pos, neg in ((ask.dx, "right", "left"), (ask.dy, "up", "down")):
        n = f"{abs(v):.0f}" if whole else f"{abs(v):.1f}"
        if float(n) != 0.0:
            # "1 cell", "3 cells"
            shown = unit[:-1] if n == "1" and unit.endswith("s") else unit
            parts.append(f"{n} {shown} {pos if v > 0 else neg}")
    return " and ".join(parts) or ("no change" if whole else f"no change (under 0.05 {unit})")


def nominal(domain, label, steps: float = 1.0) -> Ask:
    """The unsized ask of ``label`` at ``steps`` feedback steps: its direction's nominal step
    (``Domain.direction_of``) times ``steps``, in display units."""
    v = np.asarray(domain.direction_of(label), np.float64) * domain.display_scale * steps
    return Ask(float(v[0]), float(v[1]), sized=False, steps=steps)


def decompose(domain, ask: Ask) -> tuple[tuple[tuple[int, ...], float], ...]:
    """The ask as λ along the domain's two feedback directions that bracket it -> ((label, λ), ...), from
    each label's nominal displacement (``Domain.direction_of``): the open-loop start that closed-loop
    realization refines. "stay" for no change. For domains whose labels are sized moves (nav2d) the
    ask's own label."""
    target = ask.plane(domain.display_scale)
    if not target.any():
        return ((domain.label_of_displacement(np.zeros(2)), 1.0),)
    if domain.sized_moves:
        return ((domain.label_of_displacement(target), 1.0),)
    steps = feedback_steps(domain)
    angle = math.atan2(target[1], target[0])
    # the pair of neighbouring directions whose sector holds the ask's angle
    for (la, va, aa), (lb, vb, ab) in zip(steps, steps[1:] + steps[:1]):
        span = (ab - aa) % (2 * math.pi)
        if (angle - aa) % (2 * math.pi) <= span + 1e-12:
            lam_a, lam_b = np.linalg.solve(np.stack([va, vb], axis=1), target)
            parts = tuple((label, float(lam)) for label, lam in ((la, lam_a), (lb, lam_b)) if lam > 1e-9)
            return parts or ((la, 0.0),)
    raise AssertionError("the directions cover the circle")


def feedback_steps(domain) -> list:
    """Every label that names one direction (not "stay"), with its displacement and angle, by angle."""
    cached = _STEPS.get(domain.name)
    if cached is None:
        out = []
        for label in domain.all_labels():
            v = np.asarray(domain.direction_of(label), np.float64)
            if v.any():
                out.append((label, v, math.atan2(v[1], v[0]) % (2 * math.pi)))
        cached = _STEPS[domain.name] = sorted(out, key=lambda t: t[2])
    return cached


_STEPS: dict[str, list] = {}


def measured(domain, before: np.ndarray, after: np.ndarray) -> tuple[Ask, str]:
    """How the final position moved from ``before`` to ``after`` (T, S each), measured on the plane: the
    sized ask that asks for it (display units; whole cells on a grid) and its words with the size, "reach
    higher by about 4.8 cm" (nav2d "move 3 right and 2 up"). Under the sized rule's least tolerance
    (:data:`nudge.judging.SIZE_TOLERANCE_MIN_DISPLAY`) it is no move."""
    change = (domain.reference_final(after) - domain.reference_final(before)) * domain.display_scale
    if domain.sized_moves:
        change = np.rint(change)
    ask = Ask(float(change[0]) + 0.0, float(change[1]) + 0.0, sized=True)
    if domain.sized_moves:
        return ask, domain.render(domain.label_of_displacement(change / domain.display_scale))
    if ask.length < SIZE_TOLERANCE_MIN_DISPLAY:
        return ask, f"stay (the {domain.plane_point} moved {ask.length:.1f} {domain.display_unit})"
    # the words of the feedback direction the change leans on most (a 1 cm move still has a direction)
    label = max(decompose(domain, ask), key=lambda part: part[1])[0]
    return ask, f"{domain.render(label)} by about {ask.length:.1f} {domain.display_unit}"
