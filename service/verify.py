"""Verification: does a decoded trajectory do what the feedback asked, when executed?

Pure core (numpy, nudge, the MuJoCo reacher); the gRPC layer converts :class:`Verification` to the wire.

Reacher: the decoded trajectory is tracked in MuJoCo (the Reacher-v5 model training used) by the
torque-limited computed-torque controller of :func:`nudge.domains.reacher_sim.track`. nav2d: the decoded
trajectory is snapped to the grid and checked for legal one-cell moves
(:func:`nudge.domains.nav2d.check_moves`). Both then ask the same question of the realized final position:
how did it change against the original trajectory's final position, and is that the change asked for?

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
* Reacher also fails when the tracking RMSE of the joint angles exceeds ``TRACKING_RMSE_MAX`` = 0.05 rad:
  the fingertip error that causes is about 0.05·(0.21 + 0.11) m ≈ 1.6 cm, below THRESHOLD (1.75 cm), so
  a passing change is not an artefact of poor tracking; the expert's own trajectories track to ~2e-4 rad.
* nav2d also fails when a state is off the grid or a step is not a legal one-cell move.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass, field

import numpy as np

from nudge.domains import nav2d, reacher
from nudge.domains.base import Domain
from nudge.domains.reacher_sim import ReacherSim, track
from nudge.errors import InvalidInput, UnknownDomain
from nudge.vocab import Label

ANGLE_THRESHOLD_DEG = 45.0
"""Largest angle between realized change and requested direction that passes (see module docstring)."""
MIN_MOVE_FRACTION = reacher.THRESHOLD / reacher.STEP
"""Least component along the request, as a fraction of the requested length at λ = 1 (0.35)."""
TRACKING_RMSE_MAX = 0.05
"""Largest tracking RMSE of the reacher's joint angles (rad) that passes."""


@dataclass
class Verification:
    passed: bool
    # every check below passed
    summary: str
    # one line for people, e.g. "fingertip moved 4.8 cm at 3° from 'reach higher' (≤ 45°): passed; ..."
    realized: np.ndarray
    # (T, S) states actually reached: reacher simulated, nav2d snapped to the grid
    actions: np.ndarray | None
    # reacher: (T-1, 2) Reacher-v5 actions applied (replayable with env.step); nav2d: None
    tracking_rmse: float
    # reacher: RMSE of decoded vs realized joint angles (rad); nav2d: RMSE to the snapped path (arena units)
    decoded_final: np.ndarray
    # (2,) final position of the decoded trajectory on the plane (reacher: FK fingertip, m)
    realized_final: np.ndarray
    # (2,) final position reached (reacher: MuJoCo fingertip, m; nav2d: snapped cell, arena units)
    original_final: np.ndarray
    # (2,) final position of the original trajectory
    realized_change: np.ndarray
    # (2,) realized_final - original_final
    requested_direction: np.ndarray
    # (2,) unit vector the feedback asks for, times sign(λ); zero for "stay" or λ = 0
    angle_deg: float | None
    # angle between realized_change and requested_direction; None when no direction is asked for
    angle_threshold_deg: float
    # largest angle that passes
    direction_ok: bool
    # the change is the one asked for (direction and size, or "small" for stay)
    illegal_steps: list[int] = field(default_factory=list)
    # nav2d: steps whose snapped cells are more than one cell apart
    off_grid_states: list[int] = field(default_factory=list)
    # nav2d: states further than the tolerance from their cell


_local = threading.local()


def reacher_sim() -> ReacherSim:
    """This thread's simulator (one MjData per thread over the shared model; the server runs a pool)."""
    sim = getattr(_local, "sim", None)
    if sim is None:
        sim = _local.sim = ReacherSim()
    return sim


@dataclass
class _Change:
    requested_direction: np.ndarray
    angle_deg: float | None
    ok: bool
    text: str
    # e.g. "moved 4.8 cm at 3° from 'reach higher' (≤ 45°)"


def _judge(domain: Domain, change: np.ndarray, label: Label, scale: float, unit: float, unit_name: str) -> _Change:
    """The direction check shared by both domains; ``unit`` converts plane units to ``unit_name``."""
    asked = domain.direction_of(label)
    asked_len = float(np.linalg.norm(asked))
    size = float(np.linalg.norm(change))
    moved = f"moved {size / unit:.1f} {unit_name}"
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
        text += f", only {along / unit:.1f} of the {least / unit:.1f} {unit_name} wanted along it"
    return _Change(direction, angle, ok, text)


def _check_shapes(domain: Domain, original, decoded) -> tuple[np.ndarray, np.ndarray]:
    out = []
    for what, t in (("original", original), ("decoded", decoded)):
        a = np.asarray(t, np.float64)
        if a.shape != domain.layout.shape:
            raise InvalidInput(f"{what} trajectory has shape {a.shape}; expected {domain.layout.shape}")
        if not np.isfinite(a).all():
            raise InvalidInput(f"{what} trajectory holds a non-finite value at {tuple(np.argwhere(~np.isfinite(a))[0])}")
        out.append(a)
    return out[0], out[1]


def _verify_reacher(domain: Domain, original, decoded, label, scale) -> Verification:
    tr = track(reacher_sim(), decoded)
    original_final = domain.final_position(original)
    change = tr.final_fingertip - original_final
    c = _judge(domain, change, label, scale, 0.01, "cm")
    tracked = tr.rmse <= TRACKING_RMSE_MAX
    passed = c.ok and tracked
    rmse = f"tracking RMSE {tr.rmse:.4f} rad" + ("" if tracked else f" > {TRACKING_RMSE_MAX} rad")
    return Verification(
        passed=passed, summary=f"fingertip {c.text}: {'passed' if passed else 'failed'}; {rmse}",
        realized=tr.states, actions=tr.actions, tracking_rmse=tr.rmse,
        decoded_final=domain.final_position(decoded), realized_final=tr.final_fingertip,
        original_final=original_final, realized_change=change, requested_direction=c.requested_direction,
        angle_deg=c.angle_deg, angle_threshold_deg=ANGLE_THRESHOLD_DEG, direction_ok=c.ok)


def _verify_nav2d(domain: Domain, original, decoded, label, scale) -> Verification:
    moves = nav2d.check_moves(decoded)
    snapped = moves["snapped"]
    original_final = domain.final_position(nav2d.check_moves(original)["snapped"])
    realized_final = domain.final_position(snapped).astype(np.float64)
    change = realized_final - original_final
    c = _judge(domain, change, label, scale, nav2d.CELL, "cells")
    passed = c.ok and moves["legal"]
    legal = (f"all {domain.layout.length - 1} moves legal" if moves["legal"] else
             f"{len(moves['illegal_steps'])} illegal steps, {len(moves['off_grid_states'])} states off the grid")
    rmse = float(np.sqrt(np.mean((decoded - snapped) ** 2)))
    return Verification(
        passed=passed, summary=f"agent {c.text}, {legal}: {'passed' if passed else 'failed'}",
        realized=snapped, actions=None, tracking_rmse=rmse,
        decoded_final=domain.final_position(decoded), realized_final=realized_final,
        original_final=original_final, realized_change=change, requested_direction=c.requested_direction,
        angle_deg=c.angle_deg, angle_threshold_deg=ANGLE_THRESHOLD_DEG, direction_ok=c.ok,
        illegal_steps=moves["illegal_steps"], off_grid_states=moves["off_grid_states"])


_CHECKS = {reacher.REACHER.name: _verify_reacher, nav2d.NAV2D.name: _verify_nav2d}


def verify(domain: Domain, original, decoded, label: Label, scale: float = 1.0) -> Verification:
    """Execute ``decoded`` (T, S) and check its final position changed from ``original``'s (T, S) the way
    ``label`` asks, scaled by ``scale`` (λ; 0 asks for no change). See the module docstring."""
    check = _CHECKS.get(domain.name)
    if check is None:
        raise UnknownDomain(f"no verification for domain {domain.name!r}; verified domains are {sorted(_CHECKS)}")
    label = domain.vocab.check(label)
    original, decoded = _check_shapes(domain, original, decoded)
    if not math.isfinite(scale):
        raise InvalidInput(f"scale must be a finite number, got {scale}")
    return check(domain, original, decoded, label, float(scale))
