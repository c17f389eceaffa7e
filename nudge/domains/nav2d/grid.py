"""Moves on nav2d's grid: the recorded behaviour (:func:`walk`) and the executor that follows a desired
path with legal one-cell moves (:func:`follow`).

The decoder's paths are smooth (the mean of the walks it was trained on moves diagonally, a fraction of a
cell per axis per step), so they are no sequence of grid moves themselves. Executing one means what the
agent would do given the path as a plan: start in the cell of the path's first state, and at each step
make the one legal move (one cell along x or y, or none) that brings it closest to the cell the plan holds
for the next state; ties go to the axis with the larger remaining error, then x. Moves never leave the
arena. The realized path is a legal walk by construction; its final cell is what verification judges.
"""

from __future__ import annotations

import numpy as np

from nudge.domains.nav2d.spec import CELL, GRID, STEPS


def walk(start: tuple[int, int], target: tuple[int, int], rng: np.random.Generator) -> np.ndarray:
    """One recorded behaviour: cell path from ``start`` to ``target``, x and y moves in random order.

    Returns normalized states, shape (STEPS + 1, 2).
    """
    dx, dy = target[0] - start[0], target[1] - start[1]
    moves = np.array([(int(np.sign(dx)), 0)] * abs(dx) + [(0, int(np.sign(dy)))] * abs(dy), dtype=np.int64)
    moves = moves.reshape(-1, 2)[rng.permutation(abs(dx) + abs(dy))]
    cells = np.zeros((STEPS + 1, 2), np.int64)
    cells[0] = start
    cells[1:len(moves) + 1] = np.asarray(start) + np.cumsum(moves, axis=0)
    cells[len(moves) + 1:] = target
    return (cells * CELL).astype(np.float32)


def cells_of(path: np.ndarray) -> np.ndarray:
    """(T, 2) normalized states -> (T, 2) int64 nearest cells, clipped to the arena."""
    return np.clip(np.rint(np.asarray(path, np.float64) / CELL), 0, GRID - 1).astype(np.int64)


def follow(desired: np.ndarray) -> np.ndarray:
    """(T, 2) desired path (normalized) -> (T, 2) float32 realized legal walk (normalized)."""
    plan = cells_of(desired)  # (T, 2)
    out = np.empty_like(plan)
    out[0] = cur = plan[0]
    for t in range(1, len(plan)):
        err = plan[t] - cur
        if err.any():
            axis = 0 if abs(err[0]) >= abs(err[1]) else 1
            step = np.zeros(2, np.int64)
            step[axis] = np.sign(err[axis])
            cur = cur + step
        out[t] = cur
    return (out * CELL).astype(np.float32)
