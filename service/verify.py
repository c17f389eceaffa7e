"""Verification: does a decoded trajectory do what the feedback asked, when executed?

Pure (numpy and nudge; the domains execute); the transport converts :class:`Verification` to the wire.

The domain executes the decoded trajectory from its first state (:meth:`nudge.domains.Domain.execute`: the
reacher tracks it with the dynamics identified from its MuJoCo model in a C loop, MuJoCo stepping near the
elbow's joint limit; on nav2d an agent follows it with legal one-cell moves), and the verification names
what ran it (``executed_by``); then every domain gets the same question of the realized final position: how did it change against the original trajectory's final position
(:meth:`~nudge.domains.Domain.reference_final`), and is that the change asked for?

* The change is judged by the one rule training's evaluations use too, :func:`nudge.judging.judge` (its
  docstring says why 45° and 0.35 of the step).
* A domain with a ``tracking_rmse_max`` (reacher: 0.05 rad of joint angle) also fails when the execution's
  RMSE exceeds it; nav2d's walks are legal by construction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nudge.domains.base import Domain
from nudge.errors import InvalidInput
from nudge.asks import Ask, render
from nudge.judging import (ANGLE_THRESHOLD_DEG, Judgement, asked_step, boundary, judge, judge_ask, reachable_along,
                           saturated)
from nudge.vocab import Label


@dataclass
class Verification:
    # every check below passed
    passed: bool
    # one line for people, e.g. "fingertip moved 4.8 cm at 3° from 'reach higher' (≤ 45°): passed; ..."
    summary: str
    # (T, S) states actually reached: reacher tracked (see executed_by), nav2d walked on the grid by legal moves
    realized: np.ndarray
    # reacher: (T-1, 2) Reacher-v5 actions applied (replayable with env.step); nav2d: None
    actions: np.ndarray | None
    # reacher: RMSE of decoded vs realized joint angles (rad); nav2d: RMSE of the walk to the path (arena units)
    tracking_rmse: float
    # (2,) final position of the decoded trajectory on the plane (reacher: FK fingertip, m)
    decoded_final: np.ndarray
    # (2,) final position reached (reacher: MuJoCo's fingertip at the last state, m; nav2d: the walk's final
    # cell, arena units)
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
    # what executed the decoded trajectory, one of nudge.domains.base.EXECUTORS: "identified-dynamics" (the
    # reacher's C loop or numpy batch over MuJoCo's identified dynamics), "mujoco" (MuJoCo stepped it: near
    # the elbow's joint limit), "grid-walk" (nav2d)
    executed_by: str
    # (2,) the sized change asked for (plane units); None for an unsized ask, judged by direction as above
    asked_change: np.ndarray | None = None
    # sized asks: the realized length is within length_tolerance of the asked length; None when unsized
    size_ok: bool | None = None
    # sized asks: the largest miss of the asked length that passes (plane units; 0 on a grid: exact cells)
    length_tolerance: float = 0.0
    # sized asks: the largest angle from the asked direction that passes
    direction_tolerance_deg: float = 0.0
    # an unsized move of more than one step stopped well short of λ steps (judging.saturated)
    saturated: bool = False
    # "" when the workspace allows what was asked from this start; else why not ("beyond the reach: at most
    # 3.1 cm right from this start")
    limit: str = ""


def _describe(domain: Domain, change: np.ndarray, label: Label, scale: float, j: Judgement) -> str:
    """The judgement in words, distances in the domain's display unit."""
    moved = f"moved {domain.display(math.hypot(*np.asarray(change, np.float64).tolist()))}"
    name = f"'{domain.render(label)}'" + ("" if scale == 1.0 else f" at λ = {scale:g}")
    if j.angle_deg is None:
        return f"{moved} for {name} ({'no change' if j.ok else 'too far to count as none'})"
    aimed = j.angle_deg <= ANGLE_THRESHOLD_DEG
    text = f"{moved} at {j.angle_deg:.0f}° from {name} ({'≤' if aimed else '>'} {ANGLE_THRESHOLD_DEG:.0f}°)"
    if aimed and not j.ok:
        text += f", only {j.along * domain.display_scale:.1f} of the {domain.display(j.least)} wanted along it"
    return text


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
    _check_scale(scale)
    return judge_execution(domain, original, decoded, label, scale, domain.execute(decoded))


def verify_many(domain: Domain, originals, decoded, labels: list[Label], scales: list[float],
                checkpoint=None, asked: list | None = None) -> list[Verification]:
    """:func:`verify` of each of (n, T, S) ``decoded`` against its original (``originals`` (n, T, S), or one
    (T, S) for all), label and scale, or its sized ask (``asked``: (2,) plane units or None, per item); the
    domain executes them together (:meth:`Domain.execute_many`, which calls ``checkpoint`` now and then: it
    raises to stop)."""
    decoded = np.stack([_check_decoded(domain, x) for x in decoded])
    originals = np.asarray(originals, np.float32)
    if originals.ndim == 2:
        originals = np.broadcast_to(originals, decoded.shape)
    labels = [domain.vocab.check(label) for label in labels]
    for scale in scales:
        _check_scale(scale)
    if not len(decoded) == len(originals) == len(labels) == len(scales):
        raise InvalidInput(f"{len(decoded)} decoded trajectories for {len(originals)} originals, {len(labels)} "
                           f"labels and {len(scales)} scales; expected as many of each")
    if asked is not None and len(asked) != len(decoded):
        raise InvalidInput(f"{len(asked)} sized asks for {len(decoded)} decoded trajectories; expected as many")
    asked = asked if asked is not None else [None] * len(decoded)
    return [judge_execution(domain, o, x, label, scale, ex, a) for o, x, label, scale, ex, a in
            zip(originals, decoded, labels, scales, domain.execute_many(decoded, checkpoint), asked)]


def _check_scale(scale: float) -> None:
    if not math.isfinite(scale):
        raise InvalidInput(f"scale must be a finite number, got {scale}")


def judge_execution(domain: Domain, original: np.ndarray, decoded: np.ndarray, label: Label, scale: float,
                    ex, asked: np.ndarray | None = None, limit: str = "") -> Verification:
    """The verdict on one execution ``ex`` of ``decoded``: against ``label`` at λ ``scale`` (an unsized
    ask), or against the sized change ``asked`` (plane units) when given. ``limit``: why the workspace
    does not allow the ask from this start, when the caller has found so already."""
    original_final = domain.reference_final(original)
    change = ex.final - original_final
    tracked = domain.tracked(ex)
    if asked is not None:
        return _judge_sized(domain, original_final, decoded, ex, change, np.asarray(asked, np.float64), tracked,
                            limit)
    j = judge(domain, change, label, float(scale))
    ax, ay, step = asked_step(domain, label)
    if not limit and step and reachable_along(domain, original_final, (ax * scale, ay * scale)) < 1.0:
        limit = f"λ {float(scale):g} steps reach beyond the {boundary(domain)} from this start"
    sat = j.angle_deg is not None and saturated(j.along, float(scale), step)
    passed = j.ok and tracked
    summary = f"{domain.plane_point} {_describe(domain, change, label, float(scale), j)}"
    summary += f", {ex.moves}" if ex.moves else ""
    summary += f": {'passed' if passed else 'failed'}"
    if sat:
        summary += (f"; saturated: {domain.display(j.along)} along it of the {domain.display(abs(float(scale)) * step)}"
                    " that λ steps would make")
    if limit:
        summary += f"; {limit}"
    summary += _tracking(domain, ex, tracked)
    return Verification(
        passed=passed, summary=summary, realized=ex.states, actions=ex.actions, tracking_rmse=ex.rmse,
        decoded_final=domain.final_position(decoded), realized_final=ex.final, original_final=original_final,
        realized_change=change, requested_direction=j.requested_direction, angle_deg=j.angle_deg,
        angle_threshold_deg=ANGLE_THRESHOLD_DEG, direction_ok=j.ok, saturated=sat, limit=limit,
        executed_by=ex.executed_by)


def _tracking(domain: Domain, ex, tracked: bool) -> str:
    """The summary's tracking clause, for a domain that tracks: the RMSE and what ran it; "" for one that walks."""
    rmse_max = domain.tracking_rmse_max
    if rmse_max is None:
        return ""
    return (f"; tracking RMSE {ex.rmse * domain.rmse_scale:.4f} {domain.rmse_unit}"
            + ("" if tracked else f" > {rmse_max} {domain.rmse_unit}") + f" ({domain.executors[ex.executed_by]})")


def _judge_sized(domain: Domain, original_final, decoded, ex, change, asked, tracked: bool, limit: str
                 ) -> Verification:
    """The verdict on a sized ask: the realized change within tolerance of ``asked`` (judging.judge_ask)."""
    if not limit and asked.any() and reachable_along(domain, original_final, asked) < 1.0:
        limit = f"beyond the {boundary(domain)} from this start"
    j = judge_ask(domain, change, asked)
    passed = j.ok and tracked and not limit
    unit = domain.display_unit
    shown = lambda v: render(Ask(*(np.asarray(v) * domain.display_scale).tolist(), sized=True), unit,  # noqa: E731
                             whole=domain.sized_moves)
    if domain.sized_moves:
        rule = "the exact cells wanted"
    else:
        rule = f"tolerance {domain.display(j.length_tolerance)} and {j.angle_tolerance_deg:.0f}°"
    moved = shown(change)
    summary = (f"{domain.plane_point} {'did not move' if moved.startswith('no change') else 'moved ' + moved} for "
               f"the asked {shown(asked)} ({rule})")
    if j.angle_deg is not None and not domain.sized_moves:
        summary += f", {domain.display(abs(j.length_error))} {'long' if j.length_error > 0 else 'short'} at {j.angle_deg:.0f}°"
    summary += f", {ex.moves}" if ex.moves else ""
    summary += f": {'passed' if passed else 'failed'}"
    if limit:
        summary += f"; {limit}"
    summary += _tracking(domain, ex, tracked)
    n = float(np.hypot(*asked))
    return Verification(
        passed=passed, summary=summary, realized=ex.states, actions=ex.actions, tracking_rmse=ex.rmse,
        decoded_final=domain.final_position(decoded), realized_final=ex.final, original_final=original_final,
        realized_change=change, requested_direction=asked / n if n else np.zeros(2),
        angle_deg=j.angle_deg, angle_threshold_deg=j.angle_tolerance_deg, direction_ok=j.ok,
        executed_by=ex.executed_by, asked_change=asked, size_ok=j.length_ok, length_tolerance=j.length_tolerance,
        direction_tolerance_deg=j.angle_tolerance_deg, limit=limit)
