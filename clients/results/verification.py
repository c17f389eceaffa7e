"""What executing a decoded trajectory showed: the states reached, how closely they tracked it, and whether
the change was the one the feedback asked for. Adjust and each Extrapolate step carry one when asked to verify.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from clients.results.convert import Point2, point2, tensor
from nudge.v1 import nudge_pb2 as pb
from nudge.wire import EXECUTOR_NAMES


@dataclass(frozen=True, eq=False)
class VerificationResult:
    # the server's verdict
    passed: bool
    # one line for people, written by the server
    summary: str
    # states actually reached, (length, state_dim)
    realized: np.ndarray
    # reacher: controls applied, (length - 1, 2) in [-1, 1]; None for nav2d
    actions: np.ndarray | None
    # reacher: rad between decoded and realized joint angles; nav2d: to the snapped path
    tracking_rmse: float
    # final plane position of the decoded trajectory
    decoded_final: Point2 | None
    # final plane position actually reached
    realized_final: Point2 | None
    # final plane position of the trajectory sent
    original_final: Point2 | None
    # realized_final - original_final
    realized_change: Point2 | None
    # unit vector of the direction the feedback asks for, times sign(lambda); (0, 0) for "stay" or lambda 0
    requested_direction: Point2 | None
    # angle between realized_change and requested_direction; 0.0 (unset on the wire) when no direction is asked
    angle_deg: float
    # the largest angle that passes
    angle_threshold_deg: float
    # the change is the one asked for: within the angle threshold and long enough along the direction (the
    # server's summary says by how much), or for "stay" small enough to count as no change
    direction_ok: bool
    # always empty from servers whose nav2d check walks the grid (legal by construction); older servers
    # listed the decoded path's steps that were no legal move
    illegal_steps: tuple[int, ...]
    # always empty likewise; older servers listed the decoded path's states off the grid
    off_grid_states: tuple[int, ...]
    # a sized ask was judged: its change asked for (plane units, as realized_change), whether the realized
    # length is within length_tolerance of it (plane units; 0 on a grid: exact cells), and the direction
    # tolerance; False / None / 0 for an unsized one (judged on direction_ok) or from an older server
    sized: bool = False
    asked_change: Point2 | None = None
    size_ok: bool = False
    length_tolerance: float = 0.0
    direction_tolerance_deg: float = 0.0
    # an unsized move of more than one step stopped well short of λ steps (the reach or a wall)
    saturated: bool = False
    # "" when the workspace allows the ask from this start; else why not (a sized ask with a limit fails)
    limit: str = ""
    # what executed it: "identified-dynamics" (the reacher's C loop or batch over MuJoCo's identified dynamics),
    # "mujoco" (MuJoCo stepped it: near the elbow's limit), "grid-walk" (nav2d); None from an older server
    executed_by: str | None = None


def verification_of(v: pb.Verification) -> VerificationResult:
    return VerificationResult(
        passed=v.passed, summary=v.summary, realized=tensor(v, "realized"), actions=tensor(v, "actions"),
        tracking_rmse=v.tracking_rmse, decoded_final=point2(v, "decoded_final"),
        realized_final=point2(v, "realized_final"), original_final=point2(v, "original_final"),
        realized_change=point2(v, "realized_change"), requested_direction=point2(v, "requested_direction"),
        angle_deg=v.angle_deg, angle_threshold_deg=v.angle_threshold_deg, direction_ok=v.direction_ok,
        illegal_steps=tuple(v.illegal_steps), off_grid_states=tuple(v.off_grid_states),
        sized=v.sized, asked_change=point2(v, "asked_change"), size_ok=v.size_ok,
        length_tolerance=v.length_tolerance, direction_tolerance_deg=v.direction_tolerance_deg,
        saturated=v.saturated, limit=v.limit, executed_by=EXECUTOR_NAMES.get(v.executed_by),
    )


def verification_in(msg) -> VerificationResult | None:
    """``msg``'s ``verification`` field; None unless verification was asked for."""
    return verification_of(msg.verification) if msg.HasField("verification") else None
