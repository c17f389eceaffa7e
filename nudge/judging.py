"""Did a behaviour's final position change the way a feedback asked? The one rule, for the service's
verification and for training's evaluations.

* The requested direction is ``domain.direction_of(label)`` normalized, times sign(scale) (scale is λ of
  Extrapolate; Adjust uses 1).
* A move (a label other than "stay", λ ≠ 0) passes when the realized change lies within
  ``ANGLE_THRESHOLD_DEG`` = 45° of the requested direction and its component along it reaches
  ``MIN_MOVE_FRACTION · min(|λ|, 1)`` of the requested length. Why 45°: it is the spacing of the reacher's
  8 feedback directions; a change inside the cone keeps at least cos 45° = 71% of its length along the
  request and never moves against any word of it (at worst it adds a neighbouring word, "up" becoming
  "up and to the right"). Half the spacing, 22.5°, would fail changes a person still calls "up", since a
  label's own sector is already ±20.5° wide at the step length (THRESHOLD = 0.35·STEP). Why 0.35: it is
  the reacher's THRESHOLD / STEP, the least change the data set calls a move; λ < 1 asks for
  proportionally less, λ > 1 for no more than λ = 1 (the arm's reach and the grid's walls bound the move).
* "stay" (or λ = 0) passes when the change gets the domain's own "none, none" label: within THRESHOLD per
  axis on the reacher, no cell on nav2d.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from nudge.domains.base import Domain
from nudge.domains.reacher.spec import STEP, THRESHOLD
from nudge.vocab import Label

ANGLE_THRESHOLD_DEG = 45.0
"""Largest angle between realized change and requested direction that passes (see module docstring)."""
MIN_MOVE_FRACTION = THRESHOLD / STEP
"""Least component along the request, as a fraction of the requested length at λ = 1 (0.35)."""


@dataclass(frozen=True)
class Judgement:
    # the change is the one asked for (direction and size, or no change for "stay")
    ok: bool
    # (2,) unit vector the feedback asks for, times sign(λ); zero for "stay" or λ = 0
    requested_direction: np.ndarray
    # angle between the change and requested_direction; None when no direction is asked for
    angle_deg: float | None
    # the change's component along requested_direction (plane units)
    along: float
    # the least component along it that passes (plane units; 0 for "stay")
    least: float


def judge(domain: Domain, change: np.ndarray, label: Label, scale: float = 1.0) -> Judgement:
    """Judge the (2,) ``change`` of the final position (plane units) against ``label`` times ``scale``."""
    # plain floats: two numbers each, and every verification judges (numpy calls on 2-vectors cost more
    # than their arithmetic, most of all when a server's call finds the caches cold)
    cx, cy = np.asarray(change, np.float64).tolist()
    ax, ay, asked_len = asked_step(domain, tuple(label))
    if asked_len == 0.0 or scale == 0.0:
        ok = domain.label_of_displacement(np.array([cx, cy])) == domain.label_of_displacement(np.zeros(2))
        return Judgement(ok, np.zeros(2), None, 0.0, 0.0)
    sign = math.copysign(1.0, scale)
    dx, dy = ax / asked_len * sign, ay / asked_len * sign
    size = math.hypot(cx, cy)
    along = cx * dx + cy * dy
    angle = math.degrees(math.acos(max(-1.0, min(1.0, along / size)))) if size > 0 else 180.0
    least = MIN_MOVE_FRACTION * min(abs(scale), 1.0) * asked_len
    return Judgement(angle <= ANGLE_THRESHOLD_DEG and along >= least, np.array([dx, dy]), angle, along, least)


@dataclass(frozen=True)
class Judgements:
    """:func:`judge` of n changes, as (n,) arrays (a batch's answers; the same values as one by one)."""
    # each change is the one asked for
    ok: np.ndarray
    # the angle to the requested direction; NaN where none is asked for ("stay", λ = 0)
    angle_deg: np.ndarray
    # the component along the requested direction (plane units)
    along: np.ndarray
    # the least component along it that passes (plane units; 0 for "stay")
    least: np.ndarray


def judge_rows(domain: Domain, changes: np.ndarray, labels, scales) -> Judgements:
    """:func:`judge` of each (2,) row of ``changes`` (n, 2) against its label and scale, bit for bit: the
    arithmetic in the same order on whole rows, the acos through :mod:`math` as there (numpy's may differ in
    the last bit); a row that asks for no move, or whose change is not finite (Python's min and max order a
    NaN unlike numpy's), is judged by :func:`judge` itself."""
    c = np.asarray(changes, np.float64).reshape(-1, 2)
    scale = np.asarray(scales, np.float64).reshape(-1)
    asked = np.array([asked_step(domain, tuple(label)) for label in labels], np.float64).reshape(-1, 3)
    ax, ay, asked_len = asked[:, 0], asked[:, 1], asked[:, 2]
    apart = (asked_len == 0.0) | (scale == 0.0) | ~np.isfinite(c).all(axis=1)
    sign = np.copysign(1.0, scale)
    with np.errstate(divide="ignore", invalid="ignore"):  # the rows set apart are judged below
        dx, dy = ax / asked_len * sign, ay / asked_len * sign
        size = np.array(list(map(math.hypot, c[:, 0].tolist(), c[:, 1].tolist())))
        along = c[:, 0] * dx + c[:, 1] * dy
        cosine = np.maximum(-1.0, np.minimum(1.0, along / size))
    angle = np.array([math.degrees(math.acos(v)) if s > 0 else 180.0 for v, s in zip(cosine.tolist(), size.tolist())])
    least = MIN_MOVE_FRACTION * np.minimum(np.abs(scale), 1.0) * asked_len
    ok = (angle <= ANGLE_THRESHOLD_DEG) & (along >= least)
    for i in np.flatnonzero(apart):
        j = judge(domain, c[i], tuple(labels[i]), float(scale[i]))
        ok[i], along[i], least[i] = j.ok, j.along, j.least
        angle[i] = np.nan if j.angle_deg is None else j.angle_deg
    return Judgements(ok, angle, along, least)


@functools.lru_cache(maxsize=None)
def asked_step(domain: Domain, label: Label) -> tuple[float, float, float]:
    """``domain.direction_of(label)`` (one step of the label) as floats, and its length (bounded by the labels: 9 for reacher, 3600
    for nav2d, three floats each)."""
    ax, ay = np.asarray(domain.direction_of(label), np.float64).tolist()
    return ax, ay, math.hypot(ax, ay)


# --- sized asks ------------------------------------------------------------------------------------------

SIZE_TOLERANCE_FRACTION = 0.15
"""A sized ask's realized length may miss the asked length by this fraction of it..."""
SIZE_TOLERANCE_MIN_DISPLAY = 0.5
"""...or by this many display units, whichever is larger (reacher: 5 mm, about the fingertip error a
0.02 rad joint error makes; below it a person cannot tell two reaches apart)."""
DIRECTION_TOLERANCE_DEG = 10.0
"""Largest angle between a sized ask and its realized change (a quarter of the 45° between two feedback
directions: "2 cm right" realized at 10° is still right, at 20° it drifts towards "up and right")."""
SATURATION_FRACTION = 0.6
"""An unsized move of more than one step saturates when its component along the ask reaches less than this
fraction of λ steps (the arm's reach or a wall stops it): reported in the verdict, which still judges the
direction as before."""


@dataclass(frozen=True)
class AskJudgement:
    # the realized change is the sized change asked for, within tolerance (exact cells on a grid)
    ok: bool
    # the realized length is within ``length_tolerance`` of the asked length
    length_ok: bool
    # the realized direction is within ``angle_tolerance_deg`` of the asked one
    angle_ok: bool
    # realized length minus asked length (plane units)
    length_error: float
    # angle between the realized change and the ask; None for an ask of no change
    angle_deg: float | None
    # the largest |length_error| that passes (plane units); 0 on a grid (exact cells)
    length_tolerance: float
    # the largest angle that passes
    angle_tolerance_deg: float


def length_tolerance(domain: Domain, asked_length: float) -> float:
    """Plane units a sized ask of ``asked_length`` (plane units) may miss by; 0 on a grid, whose cells
    are exact."""
    if domain.sized_moves:
        return 0.0
    return max(SIZE_TOLERANCE_FRACTION * asked_length, SIZE_TOLERANCE_MIN_DISPLAY / domain.display_scale)


def judge_ask(domain: Domain, change: np.ndarray, asked: np.ndarray) -> AskJudgement:
    """Judge the (2,) realized ``change`` against the (2,) sized ``asked`` change, both in plane units: on
    a grid (``sized_moves``) the same cells exactly; elsewhere the length within
    :func:`length_tolerance` and the direction within ``DIRECTION_TOLERANCE_DEG``."""
    cx, cy = np.asarray(change, np.float64).tolist()
    ax, ay = np.asarray(asked, np.float64).tolist()
    asked_len, size = math.hypot(ax, ay), math.hypot(cx, cy)
    tol = length_tolerance(domain, asked_len)
    error = size - asked_len
    if domain.sized_moves:
        s = domain.display_scale
        same = (round(cx * s), round(cy * s)) == (round(ax * s), round(ay * s))
        angle = None if asked_len == 0 else _angle(cx, cy, ax, ay)
        return AskJudgement(same, same, same, error, angle, 0.0, 0.0)
    if asked_len == 0.0:
        ok = size <= tol
        return AskJudgement(ok, ok, True, error, None, tol, DIRECTION_TOLERANCE_DEG)
    angle = _angle(cx, cy, ax, ay)
    length_ok, angle_ok = abs(error) <= tol, angle <= DIRECTION_TOLERANCE_DEG
    return AskJudgement(length_ok and angle_ok, length_ok, angle_ok, error, angle, tol, DIRECTION_TOLERANCE_DEG)


def _angle(cx: float, cy: float, ax: float, ay: float) -> float:
    size, asked = math.hypot(cx, cy), math.hypot(ax, ay)
    if size == 0.0 or asked == 0.0:
        return 180.0
    return math.degrees(math.acos(max(-1.0, min(1.0, (cx * ax + cy * ay) / (size * asked)))))


def saturated(along: float, scale: float, asked_length: float) -> bool:
    """An unsized move of |λ| > 1 steps whose component ``along`` the ask falls short of
    ``SATURATION_FRACTION`` of |λ| steps (``asked_length`` is one step, plane units)."""
    return abs(scale) > 1.0 and along < SATURATION_FRACTION * abs(scale) * asked_length


@functools.lru_cache(maxsize=None)
def _outline(domain: Domain) -> tuple[str, tuple[float, ...]]:
    """The workspace outline (``Domain.workspace``) as a shape with a closed form: ("disk", (cx, cy, r)) or
    ("box", (x0, y0, x1, y1)); every outline of this build is one of them (a test checks)."""
    pts = np.asarray(domain.workspace(), np.float64)
    steps = np.diff(pts, axis=0)
    if (np.isclose(steps, 0.0).any(axis=1)).all():  # every edge horizontal or vertical
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        return "box", (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))
    centre = pts[:-1].mean(axis=0)
    radii = np.linalg.norm(pts - centre, axis=1)
    if np.ptp(radii) <= 1e-9 * radii.max():
        return "disk", (float(centre[0]), float(centre[1]), float(radii.max()))
    raise ValueError(f"{domain.name}'s workspace outline is neither a disk nor a box")


def boundary(domain: Domain) -> str:
    """What bounds the workspace, for people: a grid's walls, an arm's reach."""
    return "walls" if domain.sized_moves else "reach"


def reachable_along(domain: Domain, start: np.ndarray, asked: np.ndarray) -> float:
    """The largest fraction t in [0, 1] of the ``asked`` change (plane units) from ``start`` that stays
    inside the workspace along the straight line; 0 when ``start`` itself is outside."""
    sx, sy = np.asarray(start, np.float64).tolist()
    ax, ay = np.asarray(asked, np.float64).tolist()
    kind, p = _outline(domain)
    eps = 1e-12
    if kind == "disk":
        cx, cy, r = p
        fx, fy = sx - cx, sy - cy
        if fx * fx + fy * fy > r * r * (1 + 1e-9):
            return 0.0
        a = ax * ax + ay * ay
        if a == 0.0:
            return 1.0
        b = fx * ax + fy * ay
        c = fx * fx + fy * fy - r * r
        t = (-b + math.sqrt(max(b * b - a * c, 0.0))) / a  # where the ray leaves the disk
        return min(1.0, max(0.0, t))
    x0, y0, x1, y1 = p
    if not (x0 - eps <= sx <= x1 + eps and y0 - eps <= sy <= y1 + eps):
        return 0.0
    t = 1.0
    for s0, a, lo, hi in ((sx, ax, x0, x1), (sy, ay, y0, y1)):
        if a > 0:
            t = min(t, (hi - s0) / a)
        elif a < 0:
            t = min(t, (lo - s0) / a)
    return max(0.0, t)
