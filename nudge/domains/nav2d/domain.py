"""nav2d as a served :class:`~nudge.domains.base.Domain`: the spec's facts (:mod:`.spec`) read by the
service, the grammar between labels and text, and execution as a walk on the grid (:mod:`.grid`)."""

from __future__ import annotations

import numpy as np

from nudge.domains.base import GRID_WALK, Domain, Execution
from nudge.domains.nav2d.grid import cells_of, follow
from nudge.domains.nav2d.spec import AXES, BINS, CELL, EXAMPLES, GRID, LAYOUT, LOWEST, VOCAB
from nudge.errors import InvalidInput
from nudge.feedback import AXIS_OF, SIGN_OF, read_moves
from nudge.layout import TimeRules
from nudge.vocab import Label


class Nav2D(Domain):
    name = "nav2d"
    description = "a point agent on a 31x31 grid moving one cell per step to a target"
    layout = LAYOUT
    # states are moves: a shorter walk is held where its agent stopped, a longer one cut only after its last
    # move (within half a cell: the same cell), and no other dt is read
    input_time = TimeRules(continuous=False, rest=CELL / 2)
    vocab = VOCAB
    examples = EXAMPLES
    plane_point = "agent"
    plane_unit = "arena"
    display_unit = "cells"
    display_scale = 1.0 / CELL
    executed_as = "walked on the grid"
    executors = {GRID_WALK: "walked on the grid"}
    rmse_unit = "cells"
    rmse_scale = 1.0 / CELL
    tracking_rmse_max = None
    sized_moves = True
    cell_size = CELL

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
        """The final state's cell (the agent can only end on one); of each trajectory of a batch."""
        return (cells_of(np.asarray(trajectory)[..., -1, :]) * CELL).astype(np.float64)

    def execute(self, desired: np.ndarray) -> Execution:
        """An agent follows ``desired`` with legal one-cell moves (:func:`nudge.domains.nav2d.grid.follow`):
        its walk is what is realized; the desired path itself may be smooth."""
        desired = np.asarray(desired, np.float32)
        realized = follow(desired)
        moves = int((np.abs(np.diff(realized, axis=0)).sum(axis=1) > CELL / 2).sum())
        return Execution(states=realized, actions=None, final=self.final_position(realized).astype(np.float64),
                         rmse=float(np.sqrt(np.mean((desired - realized) ** 2))), executed_by=GRID_WALK,
                         moves=f"followed in {moves} legal moves")

    @staticmethod
    def _bin(cells: int) -> int:
        # plain ints: np.clip on one scalar costs ~40 us (3 us this way), a large share of reading a nav2d text
        return min(max(int(cells) - LOWEST, 0), BINS - 1)


NAV2D = Nav2D()
