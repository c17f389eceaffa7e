"""Verification: does a decoded trajectory do what the feedback asked, when executed?

Pure (numpy and nudge; the domains execute); the transport converts :class:`Verification` to the wire.

The domain executes the decoded trajectory (:meth:`nudge.domains.Domain.execute`: the reacher tracks it in
MuJoCo, nav2d snaps it to the grid and checks its moves); then every domain gets the same question of the
realized final position: how did it change against the original trajectory's final position
(:meth:`~nudge.domains.Domain.reference_final`), and is that the change asked for?

* The requested direction is ``domain.direction_of(label)`` normalized, times sign(scale) (scale is λ of
  Extrapolate; Adjust uses 1).
* A move (a label other than "stay", λ ≠ 0) passes the direction check when the realized change lies
  within ``ANGLE_THRESHOLD_DEG`` = 45° of the requested direction and its component along it reaches
  ``MIN_MOVE_FRACTION · min(|λ|, 1)`` of the requested length. Why 45°: it is the spacing of the reacher's
  8 feedback directions; a change inside the cone keeps at least cos 45° = 71% of its length along the
  request and never moves against any word of it (at worst it adds a neighbouring word, "up" becoming
  "up and to the right"). Half the spacing, 22.5°, would fail changes a person still calls "up", since a
  label's own sector is already ±20.5° wide at the step length (THRESHOLD = 0.35·STEP). Why 0.35: it is
  the reacher's THRESHOLD / STEP, the least change the data set calls a move; λ < 1 asks for
  proportionally less, λ > 1 for no more than λ = 1 (the arm's reach and the grid's walls bound the move).
* "stay" (or λ = 0) passes when the change gets the domain's own "none, none" label: within THRESHOLD per
  axis on the reacher, no cell on nav2d.
* A domain with a ``tracking_rmse_max`` (reacher: 0.05 rad of joint angle) also fails when the execution's
  RMSE exceeds it; one with move rules (nav2d) fails when a state is off the grid or a step is no legal move.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from nudge.domains import reacher
from nudge.domains.base import Domain
from nudge.errors import InvalidInput
from nudge.vocab import Label

ANGLE_THRESHOLD_DEG = 45.0
"""Largest angle between realized change and requested direction that passes (see module docstring)."""
MIN_MOVE_FRACTION = reacher.THRESHOLD / reacher.STEP
"""Least component along the request, as a fraction of the requested length at λ = 1 (0.35)."""


@dataclass
class Verification:
    # every check below passed
    passed: bool
    # one line for people, e.g. "fingertip moved 4.8 cm at 3° from 'reach higher' (≤ 45°): passed; ..."
    summary: str
    # (T, S) states actually reached: reacher simulated, nav2d snapped to the grid
    realized: np.ndarray
    # reacher: (T-1, 2) Reacher-v5 actions applied (replayable with env.step); nav2d: None
    actions: np.ndarray | None
    # reacher: RMSE of decoded vs realized joint angles (rad); nav2d: RMSE to the snapped path (arena units)
    tracking_rmse: float
    # (2,) final position of the decoded trajectory on the plane (reacher: FK fingertip, m)
    decoded_final: np.ndarray
    # (2,) final position reached (reacher: MuJoCo fingertip, m; nav2d: snapped cell, arena units)
    realized_final: np.ndarray
    # (2,) final position of the original trajectory
    original_final: np.ndarray
    # (2,) realized_final - original_final
    realized_change: np.ndarray
    # (2,) unit vector the feedback asks for, times sign(λ); zero for "stay" or λ = 0
    requested_direction: np.ndarray
    # angle between realized_change and requested_direction; None when no direction is asked for
    angle_deg: float | None
    # largest angle that passes
    angle_threshold_deg: float
    # the change is the one asked for (direction and size, or "small" for stay)
    direction_ok: bool
    # nav2d: steps whose snapped cells are more than one cell apart
    illegal_steps: list[int] = field(default_factory=list)
    # nav2d: states further than the tolerance from their cell
    off_grid_states: list[int] = field(default_factory=list)


@dataclass
class _Change:
    requested_direction: np.ndarray
    angle_deg: float | None
    ok: bool
    # e.g. "moved 4.8 cm at 3° from 'reach higher' (≤ 45°)"
    text: str


def _judge(domain: Domain, change: np.ndarray, label: Label, scale: float) -> _Change:
    """The direction check every domain shares; distances are told in the domain's display unit."""
    asked = domain.direction_of(label)
    asked_len = float(np.linalg.norm(asked))
    size = float(np.linalg.norm(change))
    moved = f"moved {domain.display(size)}"
    lam = "" if scale == 1.0 else f" at λ = {scale:g}"
    name = f"'{domain.render(label)}'{lam}"
    if asked_len == 0.0 or scale == 0.0:
        still = domain.label_of_displacement(np.zeros(2))
        ok = domain.label_of_displacement(change) == still
        return _Change(np.zeros(2), None, ok, f"{moved} for {name} ({'no change' if ok else 'too far to count as none'})")
    direction = asked / asked_len * math.copysign(1.0, scale)
    along = float(change @ direction)
    angle = math.degrees(math.acos(max(-1.0, min(1.0, along / size)))) if size > 0 else 180.0
    least = MIN_MOVE_FRACTION * min(abs(scale), 1.0) * asked_len
    aimed = angle <= ANGLE_THRESHOLD_DEG
    ok = aimed and along >= least
    text = f"{moved} at {angle:.0f}° from {name} ({'≤' if aimed else '>'} {ANGLE_THRESHOLD_DEG:.0f}°)"
    if aimed and not ok:
        text += (f", only {along * domain.display_scale:.1f} of the {domain.display(least)} wanted along it")
    return _Change(direction, angle, ok, text)


def _check_decoded(domain: Domain, decoded) -> np.ndarray:
    """The decoded trajectory is the model's output, which nothing else has checked: its shape, and that it
    is finite (a NaN would reach the simulator). The original is the caller's: the engine has validated it
    against the layout already."""
    a = np.asarray(decoded, np.float32)
    if a.shape != domain.layout.shape:
        raise InvalidInput(f"decoded trajectory has shape {a.shape}; expected {domain.layout.shape}")
    if not np.isfinite(a).all():
        raise InvalidInput(f"decoded trajectory holds a non-finite value at {tuple(np.argwhere(~np.isfinite(a))[0])}")
    return a


def verify(domain: Domain, original, decoded, label: Label, scale: float = 1.0) -> Verification:
    """Execute ``decoded`` (T, S) and check its final position changed from ``original``'s (T, S) the way
    ``label`` asks, scaled by ``scale`` (λ; 0 asks for no change). See the module docstring.

    ``original`` must be a valid trajectory of the domain (the engine passes the request's, checked once)."""
    label = domain.vocab.check(label)
    original, decoded = np.asarray(original, np.float32), _check_decoded(domain, decoded)
    if not math.isfinite(scale):
        raise InvalidInput(f"scale must be a finite number, got {scale}")
    ex = domain.execute(decoded)
    original_final = domain.reference_final(original)
    change = ex.final - original_final
    c = _judge(domain, change, label, float(scale))
    rmse_max = domain.tracking_rmse_max
    tracked = rmse_max is None or ex.rmse <= rmse_max
    passed = c.ok and tracked and ex.legal
    summary = f"{domain.plane_point} {c.text}" + (f", {ex.moves}" if ex.moves else "")
    summary += f": {'passed' if passed else 'failed'}"
    if rmse_max is not None:
        summary += (f"; tracking RMSE {ex.rmse * domain.rmse_scale:.4f} {domain.rmse_unit}"
                    + ("" if tracked else f" > {rmse_max} {domain.rmse_unit}"))
    return Verification(
        passed=passed, summary=summary, realized=ex.states, actions=ex.actions, tracking_rmse=ex.rmse,
        decoded_final=domain.final_position(decoded), realized_final=ex.final, original_final=original_final,
        realized_change=change, requested_direction=c.requested_direction, angle_deg=c.angle_deg,
        angle_threshold_deg=ANGLE_THRESHOLD_DEG, direction_ok=c.ok, illegal_steps=list(ex.illegal_steps),
        off_grid_states=list(ex.off_grid_states))
