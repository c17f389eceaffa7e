"""nav2d data (paper §4): random starts, random targets, the recorded walk of :func:`nudge.domains.nav2d.walk`.

- "paper": each pair draws one start and two independent targets: 2 trajectories per pair.
- "grouped": each group draws one start and ``group_size`` targets, and every ordered pair of distinct
  trajectories in the group is a labelled pair: ``group_size * (group_size - 1)`` pairs per group.
"""

from __future__ import annotations

import numpy as np
from tqdm import tqdm

from nudge.domains.nav2d import CELL, GRID, STEPS, walk


def _cell(rng: np.random.Generator) -> tuple[int, int]:
    return int(rng.integers(0, GRID)), int(rng.integers(0, GRID))


def generate(protocol: str, trajectories: int, rng: np.random.Generator, *, group_size: int, progress: bool):
    """Returns states (N, STEPS+1, 2), first (n,), second (n,), group (n,)."""
    per_group = 2 if protocol == "paper" else group_size
    n_groups = trajectories // per_group
    states, first, second, group = [], [], [], []
    bar = tqdm(range(n_groups), desc=f"nav2d {protocol} data", unit="group", leave=False,
               disable=None if progress else True)  # None: shown on terminals only
    for g in bar:
        start = _cell(rng)
        base = len(states)
        states.extend(walk(start, _cell(rng), rng) for _ in range(per_group))
        for i in range(per_group):
            for j in range(per_group):
                if i != j and (protocol == "grouped" or i == 0):
                    first.append(base + i)
                    second.append(base + j)
                    group.append(g)
    return (np.stack(states), np.asarray(first, np.int64), np.asarray(second, np.int64),
            np.asarray(group, np.int64))


def mean_path(start: np.ndarray, final: np.ndarray) -> np.ndarray:
    """The expected walk from ``start`` to ``final`` (both (n, 2), arena units) -> (n, STEPS+1, 2).

    The walk takes its |dx| x-moves and |dy| y-moves in a uniformly random order, so after t moves the
    expected number of x-moves is t·|dx|/(|dx|+|dy|). No predictor that sees only the start and the final
    position can beat this path's MSE: that MSE is the irreducible part of ``val_pred_mse`` on nav2d.
    """
    cells0 = np.rint(np.asarray(start, np.float64) / CELL)
    cells1 = np.rint(np.asarray(final, np.float64) / CELL)
    d = cells1 - cells0  # (n, 2)
    n = np.abs(d).sum(axis=1, keepdims=True)  # (n, 1) moves to make
    t = np.minimum(np.arange(STEPS + 1)[None, :], n)  # (n, L) moves made by step t
    frac = np.divide(t, n, out=np.zeros_like(t, dtype=np.float64), where=n > 0)  # (n, L)
    cells = cells0[:, None, :] + frac[:, :, None] * d[:, None, :]  # (n, L, 2)
    return (cells * CELL).astype(np.float32)
