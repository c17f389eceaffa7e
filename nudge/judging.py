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
    ax, ay, asked_len = _asked(domain, tuple(label))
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


@functools.lru_cache(maxsize=None)
def _asked(domain: Domain, label: Label) -> tuple[float, float, float]:
    """``domain.direction_of(label)`` as floats, and its length (bounded by the labels: 9 for reacher, 3600
    for nav2d, three floats each)."""
    ax, ay = np.asarray(domain.direction_of(label), np.float64).tolist()
    return ax, ay, math.hypot(ax, ay)
