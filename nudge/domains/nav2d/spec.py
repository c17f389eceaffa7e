"""2D navigation (paper §4): what it is.

The agent lives on a grid of ``GRID`` x ``GRID`` cells and moves one cell per step in one of the four
cardinal directions, interleaving its x and y moves at random as a recorded behaviour would; once at its
target it stays. A trajectory is ``STEPS + 1`` states:

=====  =====  ==========  ===============================================
 col   name   unit        meaning
=====  =====  ==========  ===============================================
 0     x      arena       horizontal position, cell / (GRID - 1), in [0, 1]
 1     y      arena       vertical position, cell / (GRID - 1), in [0, 1]
=====  =====  ==========  ===============================================

A request may send positions in cells (0..30) instead, stating its unit (``InputLayout.unit = "cells"``,
:mod:`nudge.inputs`); Info lists the units each field accepts.

Feedback describes the difference of final positions of two trajectories that share a start, in cells,
as two mutually exclusive word groups of ``BINS`` words each: group ``x`` holds ``left_30 .. left_1,
none, right_1 .. right_29`` and group ``y`` the same with ``down`` / ``up``. The 61 possible differences
-30..30 fall into 60 bins: +30 shares the top bin with +29 (it needs tau_1's target on one wall and
tau_2's on the other: 2 / 31² of pairs with uniform targets, about 0.2%). Text reads "move 7 right and 3 down"; "stay" is the empty move.

This module is the spec: the constants, the layout and the vocabulary. The moves on the grid (the recorded
walk, the executor that follows a path) are :mod:`~nudge.domains.nav2d.grid`, which imports it; the
:class:`~nudge.domains.base.Domain` that serves it is :mod:`~nudge.domains.nav2d.domain`.
"""

from __future__ import annotations

from nudge.layout import StateField, TrajectoryLayout
from nudge.vocab import Vocabulary, WordGroup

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


LAYOUT = TrajectoryLayout(
    fields=(
        StateField("x", "arena", "horizontal position, 0 = left wall, 1 = right wall", 0.0, 1.0,
                   input_units=(("cells", GRID - 1.0),)),
        StateField("y", "arena", "vertical position, 0 = bottom wall, 1 = top wall", 0.0, 1.0,
                   input_units=(("cells", GRID - 1.0),)),
    ),
    length=STEPS + 1,
    dt=1.0,
)
"""The trajectory: the table above."""
VOCAB = Vocabulary(tuple(_group(*axis) for axis in AXES))
"""The feedback word groups: the cell difference along x and along y, BINS words each."""
EXAMPLES = ("move 7 right and 3 down", "move 2 left", "go up 5", "stay")
"""Feedback texts a person might send."""
