"""What every domain provides: its trajectory layout, its feedback vocabulary and the grammar between
labels and text."""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from nudge.layout import TrajectoryLayout
from nudge.vocab import Label, Vocabulary


class Domain(ABC):
    name: str
    # the name requests use, e.g. "reacher"
    description: str
    # one line for people
    layout: TrajectoryLayout
    # what a trajectory is
    vocab: Vocabulary
    # the feedback word groups
    examples: tuple[str, ...]
    # feedback texts a person might send

    @abstractmethod
    def parse(self, text: str) -> Label:
        """Feedback text -> label; raises InvalidInput / UnknownWord."""

    @abstractmethod
    def render(self, label: Label) -> str:
        """Label -> canonical text; ``parse(render(l)) == l`` for every label."""

    @abstractmethod
    def label_of_displacement(self, displacement: np.ndarray) -> Label:
        """How a change of the final position (x, y), in the domain's plane units, is described."""

    @abstractmethod
    def direction_of(self, label: Label) -> np.ndarray:
        """The (x, y) displacement a label asks for, in the domain's plane units."""

    @abstractmethod
    def plane_path(self, trajectories: np.ndarray) -> np.ndarray:
        """(..., length, S) trajectories -> (..., length, 2): the point that feedback speaks of (nav2d: the
        agent, reacher: the fingertip) on the plane, in plane units."""

    def final_position(self, trajectories: np.ndarray) -> np.ndarray:
        """(..., length, S) trajectories -> (..., 2) final position on the plane."""
        return self.plane_path(np.asarray(trajectories)[..., -1:, :])[..., 0, :]

    def all_labels(self) -> list[Label]:
        import itertools
        return [tuple(c) for c in itertools.product(*(range(len(g.words)) for g in self.vocab.groups))]
