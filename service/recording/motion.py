"""What a call's trajectories did over time, for Adjust and Extrapolate: their time series
(``service.recording.series``) and the body replaying the executed one in 3-D (``service.recording.arm``).
The plane and the embedding are ``service.recording.scene``'s."""

from __future__ import annotations

from typing import Sequence

import numpy as np
import rerun as rr

from nudge.domains import Domain

from service.recording import arm, series
from service.recording.scene import COLORS, REALIZED


def lambda_colours(n: int) -> list[tuple[int, int, int]]:
    """One blue per λ, from pale (the first) to dark (the last): the order of the λ values reads off the
    shade, and every path stays visible on white."""
    pale, dark = np.array([150, 190, 245]), np.array([10, 40, 130])
    return [tuple(int(v) for v in pale + (dark - pale) * (k / max(n - 1, 1))) for k in range(n)]


def log_adjust(rec: rr.RecordingStream, d: Domain, original: np.ndarray, adjusted: np.ndarray,
               realized: np.ndarray | None, actions: np.ndarray | None, goal: np.ndarray) -> None:
    lines = [("original", "original", original, COLORS["original"]),
             ("adjusted", "decoded", adjusted, COLORS["adjusted"])]
    if realized is not None:
        lines.append((REALIZED, "realized", realized, COLORS[REALIZED]))
    series.log_states(rec, d, lines, points=(REALIZED,))
    if realized is not None:
        series.log_torques(rec, d, actions)
        series.log_tracking(rec, d, adjusted, realized, COLORS[REALIZED])
    arm.log_body(rec, d, adjusted if realized is None else realized, target=goal,
                 traces=[(name, tr, colour) for name, _, tr, colour in lines])


def log_extrapolate(rec: rr.RecordingStream, d: Domain, original: np.ndarray, lambdas: np.ndarray,
                    trajectories: Sequence[np.ndarray], realized: Sequence[np.ndarray | None],
                    actions: Sequence[np.ndarray | None] | None, goals: np.ndarray) -> None:
    """Every λ's decoded path as one line per field (shaded by λ), tracking error and torques per verified
    λ, and the body replaying the λ nearest 1 (the ask itself), executed where it was verified."""
    colours = lambda_colours(len(lambdas))
    names = [f"lambda_{k}" for k in range(len(lambdas))]
    lines = [("original", "original", original, COLORS["original"])]
    lines += [(names[k], f"λ={lam:.3g}", trajectories[k], colours[k]) for k, lam in enumerate(lambdas)]
    series.log_states(rec, d, lines)
    actions = [None] * len(lambdas) if actions is None else list(actions)
    for k, lam in enumerate(lambdas):
        if realized[k] is not None:
            series.log_tracking(rec, d, trajectories[k], realized[k], colours[k], line=(names[k], f"λ={lam:.3g}"))
            series.log_torques(rec, d, actions[k], line=(names[k], f" λ={lam:.3g}"), colour=colours[k])
    shown = int(np.argmin(np.abs(np.asarray(lambdas, np.float64) - 1.0)))
    body = trajectories[shown] if realized[shown] is None else realized[shown]
    arm.log_body(rec, d, body, target=goals[shown],
                 traces=[(name, tr, colour) for name, _, tr, colour in lines])
