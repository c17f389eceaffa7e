"""2D navigation (paper §4).

The agent lives on a grid of ``GRID`` x ``GRID`` cells and moves one cell per step in one of the four
cardinal directions, interleaving its x and y moves at random as a recorded behaviour would; once at its
target it stays. A trajectory is ``STEPS + 1`` states:

=====  =====  ==========  ===============================================
 col   name   unit        meaning
=====  =====  ==========  ===============================================
 0     x      arena       horizontal position, cell / (GRID - 1), in [0, 1]
 1     y      arena       vertical position, cell / (GRID - 1), in [0, 1]
=====  =====  ==========  ===============================================

Feedback describes the difference of final positions of two trajectories that share a start, in cells,
as two mutually exclusive word groups of ``BINS`` words each: group ``x`` holds ``left_30 .. left_1,
none, right_1 .. right_29`` and group ``y`` the same with ``down`` / ``up``. The 61 possible differences
-30..30 fall into 60 bins: +30 shares the top bin with +29 (it needs tau_1's target on one wall and
tau_2's on the other: 2 / 31² of pairs with uniform targets, about 0.2%). Text reads "move 7 right and 3 down"; "stay" is the empty move.
"""

from __future__ import annotations

import numpy as np

from nudge.domains.base import Domain, Execution
from nudge.errors import InvalidInput
from nudge.feedback import AXIS_OF, SIGN_OF, read_moves
from nudge.layout import StateField, TrajectoryLayout
from nudge.vocab import Label, Vocabulary, WordGroup

GRID = 31
"""Cells per axis."""
STEPS = 60
"""Moves per trajectory: enough to cross the grid along both axes."""
BINS = 60
"""Words per group (paper: 60 bins along x and y)."""
CELL = 1.0 / (GRID - 1)
"""One cell in normalized arena units."""
LOWEST = -(GRID - 1)
"""The cell difference of the first bin."""
AXES = (("x", "left", "right"), ("y", "down", "up"))
"""Each word group: its name, then the direction of negative and of positive cell differences."""


def _group(name: str, neg: str, pos: str) -> WordGroup:
    words = [f"{neg}_{n}" for n in range(GRID - 1, 0, -1)] + ["none"]
    words += [f"{pos}_{n}" for n in range(1, BINS - len(words) + 1)]
    return WordGroup(name, tuple(words))


class Nav2D(Domain):
    name = "nav2d"
    description = "a point agent on a 31x31 grid moving one cell per step to a target"
    layout = TrajectoryLayout(
        fields=(
            StateField("x", "arena", "horizontal position, 0 = left wall, 1 = right wall", 0.0, 1.0),
            StateField("y", "arena", "vertical position, 0 = bottom wall, 1 = top wall", 0.0, 1.0),
        ),
        length=STEPS + 1,
        dt=1.0,
    )
    vocab = Vocabulary(tuple(_group(*axis) for axis in AXES))
    examples = ("move 7 right and 3 down", "move 2 left", "go up 5", "stay")
    plane_point = "agent"
    plane_unit = "arena"
    display_unit = "cells"
    display_scale = 1.0 / CELL
    executed_as = "walked on the grid"
    rmse_unit = "cells"
    rmse_scale = 1.0 / CELL
    tracking_rmse_max = None
    sized_moves = True

    def parse(self, text: str) -> Label:
        return self.label_of_moves(read_moves(text, with_numbers=True, example=self.examples[0],
                                               max_count=GRID - 1))

    def label_of_moves(self, moves) -> Label:
        cells = {"x": 0, "y": 0}
        for m in moves:
            count = 1 if m.count is None else m.count
            if count > GRID - 1:
                raise InvalidInput(f"{count} cells {m.direction} is more than the grid allows (at most {GRID - 1})")
            cells[AXIS_OF[m.direction]] = SIGN_OF[m.direction] * count
        return (self._bin(cells["x"]), self._bin(cells["y"]))

    def render(self, label: Label) -> str:
        label = self.vocab.check(label)
        parts = []
        for k, (_, neg, pos) in zip(label, AXES):
            d = k + LOWEST
            if d:
                parts.append(f"{abs(d)} {pos if d > 0 else neg}")
        return "move " + " and ".join(parts) if parts else "stay"

    def label_of_displacement(self, displacement: np.ndarray) -> Label:
        cells = np.rint(np.asarray(displacement, dtype=np.float64) / CELL).astype(int)
        return (self._bin(int(cells[0])), self._bin(int(cells[1])))

    def direction_of(self, label: Label) -> np.ndarray:
        label = self.vocab.check(label)
        return np.array([(k + LOWEST) * CELL for k in label], dtype=np.float64)

    def consistency(self, trajectories: np.ndarray) -> np.ndarray:
        """RMS (cells) of what no walk does: being more than a tenth of a cell off a cell, and moving more
        than one cell in a step. 0 for every recorded walk."""
        cells = np.asarray(trajectories, np.float64) / CELL  # (..., T, 2)
        off = np.maximum(np.abs(cells - np.rint(cells)).max(-1) - 0.1, 0.0)  # (..., T)
        jump = np.maximum(np.abs(np.diff(np.rint(cells), axis=-2)).sum(-1) - 1.0, 0.0)  # (..., T-1)
        return np.sqrt((off ** 2).mean(-1) + (jump ** 2).mean(-1))

    def plane_path(self, trajectories: np.ndarray) -> np.ndarray:
        t = np.asarray(trajectories, dtype=np.float64)
        return np.stack([t[..., self.layout.column("x")], t[..., self.layout.column("y")]], axis=-1)

    def workspace(self) -> np.ndarray:
        """The arena: the box the x and y fields are bounded by."""
        fx, fy = (self.layout.fields[self.layout.column(n)] for n in ("x", "y"))
        return np.array([[fx.low, fy.low], [fx.high, fy.low], [fx.high, fy.high], [fx.low, fy.high], [fx.low, fy.low]])

    def reference_final(self, trajectory: np.ndarray) -> np.ndarray:
        """The final state's cell (the agent can only end on one)."""
        from nudge.domains.nav2d_grid import cells_of
        return (cells_of(np.asarray(trajectory)[-1:])[0] * CELL).astype(np.float64)

    def execute(self, desired: np.ndarray) -> Execution:
        """An agent follows ``desired`` with legal one-cell moves (:func:`nudge.domains.nav2d_grid.follow`):
        its walk is what is realized; the desired path itself may be smooth."""
        from nudge.domains.nav2d_grid import follow

        desired = np.asarray(desired, np.float32)
        realized = follow(desired)
        moves = int((np.abs(np.diff(realized, axis=0)).sum(axis=1) > CELL / 2).sum())
        return Execution(states=realized, actions=None, final=self.final_position(realized).astype(np.float64),
                         rmse=float(np.sqrt(np.mean((desired - realized) ** 2))),
                         moves=f"followed in {moves} legal moves")

    @staticmethod
    def _bin(cells: int) -> int:
        return int(np.clip(cells - LOWEST, 0, BINS - 1))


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


NAV2D = Nav2D()
