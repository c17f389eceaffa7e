"""nav2d data (paper §4): random starts, random targets, walks of several styles.

- "paper": each pair draws one start and two independent targets: 2 trajectories per pair.
- "grouped": each group draws one start and ``group_size`` targets, and every ordered pair of distinct
  trajectories in the group is a labelled pair, plus the first paired with itself ("stay"):
  ``group_size * (group_size - 1) + 1`` pairs per group.

Walk styles (a group walks all its trajectories in one style; the models are trained on ``random``, the
paper's, and evaluated on the others as behaviour they never saw):

==========  =================================================================================
style       how the agent walks from start to target (one legal one-cell move per step)
==========  =================================================================================
random      x and y moves in a uniformly random order (:func:`nudge.domains.nav2d.grid.walk`)
x_first     every x move, then every y move (an L)
y_first     every y move, then every x move (the other L)
alternate   x and y moves alternate while both remain (a staircase), then the rest
pauses      random order, with the spare steps spent standing still at random times on the way
==========  =================================================================================
"""

from __future__ import annotations

import numpy as np
from tqdm import tqdm

from nudge.domains.nav2d.grid import walk
from nudge.domains.nav2d.spec import CELL, GRID, STEPS

DEFAULT = ("random",)
"""The style the exported model is trained on (the paper's)."""


def _moves(start, target) -> tuple[np.ndarray, np.ndarray]:
    dx, dy = target[0] - start[0], target[1] - start[1]
    return (np.array([(int(np.sign(dx)), 0)] * abs(dx), np.int64).reshape(-1, 2),
            np.array([(0, int(np.sign(dy)))] * abs(dy), np.int64).reshape(-1, 2))


def _path(start, moves: np.ndarray, target) -> np.ndarray:
    """Moves (k, 2) with k <= STEPS, zero rows meaning a pause -> normalized states (STEPS + 1, 2)."""
    cells = np.zeros((STEPS + 1, 2), np.int64)
    cells[0] = start
    cells[1:len(moves) + 1] = np.asarray(start) + np.cumsum(moves, axis=0)
    cells[len(moves) + 1:] = target
    return (cells * CELL).astype(np.float32)


def _ordered(x_first: bool):
    def style(start, target, rng):
        xs, ys = _moves(start, target)
        return _path(start, np.concatenate([xs, ys] if x_first else [ys, xs]), target)
    return style


def _alternate(start, target, rng):
    xs, ys = _moves(start, target)
    n = min(len(xs), len(ys))
    both = np.empty((2 * n, 2), np.int64)
    both[0::2], both[1::2] = xs[:n], ys[:n]
    return _path(start, np.concatenate([both, xs[n:], ys[n:]]), target)


def _pauses(start, target, rng):
    xs, ys = _moves(start, target)
    moves = np.concatenate([xs, ys])[rng.permutation(len(xs) + len(ys))]
    spare = STEPS - len(moves)
    waits = int(rng.integers(0, spare + 1))
    at = np.sort(rng.integers(0, len(moves) + 1, size=waits))
    return _path(start, np.insert(moves, at, 0, axis=0), target)


WALKS = {
    "random": walk,
    "x_first": _ordered(True),
    "y_first": _ordered(False),
    "alternate": _alternate,
    "pauses": _pauses,
}
"""Every walk style by name: (start cell, target cell, rng) -> normalized states (STEPS + 1, 2)."""
KNOWN = WALKS
"""Every behaviour a config may name."""


def _cell(rng: np.random.Generator) -> tuple[int, int]:
    return int(rng.integers(0, GRID)), int(rng.integers(0, GRID))


def generate(protocol: str, trajectories: int, rng: np.random.Generator, *, group_size: int,
             behaviours: tuple[str, ...], progress: bool):
    """Returns states (N, STEPS+1, 2), first (n,), second (n,), group (n,), kind (n,) index into
    ``behaviours``; groups take the styles in turn."""
    per_group = 2 if protocol == "paper" else group_size
    n_groups = trajectories // per_group
    states, first, second, group, kind = [], [], [], [], []
    bar = tqdm(range(n_groups), desc=f"nav2d {protocol} data", unit="group", leave=False,
               disable=None if progress else True)  # None: shown on terminals only
    for g in bar:
        k = g % len(behaviours)
        style = WALKS[behaviours[k]]
        start = _cell(rng)
        base = len(states)
        states.extend(style(start, _cell(rng), rng) for _ in range(per_group))
        for i in range(per_group):
            for j in range(per_group):
                if (i != j or (i == j == 0 and protocol == "grouped")) and (protocol == "grouped" or i == 0):
                    first.append(base + i)
                    second.append(base + j)
                    group.append(g)
                    kind.append(k)
    return (np.stack(states), np.asarray(first, np.int64), np.asarray(second, np.int64),
            np.asarray(group, np.int64), np.asarray(kind, np.int64))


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
