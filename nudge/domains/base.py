"""What every domain provides: its trajectory layout, its feedback vocabulary, the grammar between
labels and text, the units of its plane, and how one of its trajectories is executed.

A service or client that needs a fact about a domain reads it here, never from the domain's name: a new
domain is one new subclass.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from nudge.layout import TimeRules, TrajectoryLayout
from nudge.vocab import Label, Vocabulary

MUJOCO = "mujoco"
"""What executed a trajectory: MuJoCo itself stepped the model (the reacher near its elbow's joint limit,
whose constraint the identified dynamics leave out, or everywhere where the C loop is not built)."""
IDENTIFIED_DYNAMICS = "identified-dynamics"
"""What executed a trajectory: the same controller and RK4 integration over the dynamics identified from
the MuJoCo model (a C loop one by one, numpy over a large batch), with no MuJoCo step in the loop; within
1e-6 of MuJoCo's stepping (the reacher away from its joint limit)."""
GRID_WALK = "grid-walk"
"""What executed a trajectory: an agent walked it on the grid with legal one-cell moves (nav2d)."""
EXECUTORS = (MUJOCO, IDENTIFIED_DYNAMICS, GRID_WALK)
"""Every value of :attr:`Execution.executed_by`."""


@dataclass
class Execution:
    """What came of running a desired trajectory in the domain (simulated, or walked on its grid)."""

    # (T, S) float32 states actually reached
    states: np.ndarray
    # (T-1, A) float32 actions applied, replayable in the domain's simulator; None where there are none
    actions: np.ndarray | None
    # (2,) final position reached on the plane, in plane units
    final: np.ndarray
    # RMSE between desired and realized (reacher: joint angles, rad; nav2d: arena units); shown to people as
    # rmse * Domain.rmse_scale in Domain.rmse_unit
    rmse: float
    # what ran it, one of EXECUTORS (reacher: IDENTIFIED_DYNAMICS or MUJOCO; nav2d: GRID_WALK)
    executed_by: str
    # one clause about the moves for people, e.g. "followed in 17 legal moves"; "" where there is none
    moves: str = ""


class Domain(ABC):
    # the name requests use, e.g. "reacher"
    name: str
    # one line for people
    description: str
    # what a trajectory is
    layout: TrajectoryLayout
    # how a caller's trajectory of another length or rate is brought onto the layout's (nudge.resampling)
    input_time: TimeRules
    # the feedback word groups
    vocab: Vocabulary
    # feedback texts a person might send
    examples: tuple[str, ...]
    # what the plane point is, for people: "fingertip", "agent"
    plane_point: str
    # the plane's own unit, e.g. "m"
    plane_unit: str
    # the unit distances on the plane are shown in, e.g. "cm"
    display_unit: str
    # display units per plane unit, e.g. 100 (m -> cm)
    display_scale: float
    # how execute() runs a trajectory, for people, whatever ran a given one: "walked on the grid"
    executed_as: str
    # for people, what each executor this domain uses does (Execution.executed_by -> words):
    # {"grid-walk": "walked on the grid"}
    executors: dict[str, str]
    # the unit of Execution.rmse, as shown, e.g. "rad"
    rmse_unit: str
    # shown units per unit of Execution.rmse
    rmse_scale: float
    # largest Execution.rmse that still verifies; None where following cannot fail (a walk on the grid)
    tracking_rmse_max: float | None = None
    # moves carry a size in the text ("move 7 right": nav2d) rather than being one fixed step scaled by λ
    sized_moves: bool = False
    # the side of one grid cell in plane units, centred on the positions the plane point can hold (nav2d:
    # 1/30); None for a continuous plane. Recordings draw the cell lines and snap goals to a cell.
    cell_size: float | None = None

    @abstractmethod
    def consistency(self, trajectories: np.ndarray) -> np.ndarray:
        """(n, T, S) -> (n,): how far each trajectory is from obeying the domain's own dynamics (0 = it
        could have been recorded here). Familiarity reads it: a trajectory in the wrong layout, or one no
        controller of this robot could produce, scores high whatever the networks make of it."""

    def tracked(self, execution: Execution) -> bool:
        """Did the execution follow the desired trajectory closely enough to judge it (within
        ``tracking_rmse_max``, where the domain has one)?"""
        return self.tracking_rmse_max is None or execution.rmse <= self.tracking_rmse_max

    @abstractmethod
    def parse(self, text: str) -> Label:
        """Feedback text -> label; raises InvalidInput / UnknownWord."""

    @abstractmethod
    def label_of_moves(self, moves) -> Label:
        """The moves a text names (``nudge.feedback.Move``, at most one per axis) -> their label; what
        :meth:`parse` does after reading the words, shared with the free-text reader."""

    @abstractmethod
    def render(self, label: Label) -> str:
        """Label -> canonical text; ``parse(render(l)) == l`` for every label."""

    @abstractmethod
    def label_of_displacement(self, displacement: np.ndarray) -> Label:
        """How a change of the final position (x, y), in the domain's plane units, is described."""

    def labels_of_displacements(self, displacements: np.ndarray) -> np.ndarray:
        """(n, 2) changes -> (n, groups) int64: :meth:`label_of_displacement` of each row (a domain whose
        rule works on whole arrays overrides this with the same values)."""
        d = np.asarray(displacements, dtype=np.float64)
        labels = [self.label_of_displacement(x) for x in d]
        return np.array(labels, dtype=np.int64).reshape(len(d), len(self.vocab.groups))

    @abstractmethod
    def direction_of(self, label: Label) -> np.ndarray:
        """The (x, y) displacement a label asks for, in the domain's plane units."""

    @abstractmethod
    def plane_path(self, trajectories: np.ndarray) -> np.ndarray:
        """(..., length, S) trajectories -> (..., length, 2): the point that feedback speaks of (nav2d: the
        agent, reacher: the fingertip) on the plane, in plane units."""

    @abstractmethod
    def workspace(self) -> np.ndarray:
        """(k, 2) closed outline, in plane units, of where the plane point can be: drawn by recordings."""

    @abstractmethod
    def execute(self, desired: np.ndarray) -> Execution:
        """Run the (T, S) float32 ``desired`` trajectory in the domain and report what it realized."""

    def execute_many(self, desired: np.ndarray, checkpoint: Callable[[], None] | None = None) -> list[Execution]:
        """:meth:`execute` of each of (n, T, S) ``desired``; a domain that can run them together overrides it.
        ``checkpoint`` is called now and then (here: before each); it raises to stop the work (a call that
        ended)."""
        out = []
        for x in desired:
            if checkpoint is not None:
                checkpoint()
            out.append(self.execute(x))
        return out

    def reference_final(self, trajectory: np.ndarray) -> np.ndarray:
        """(2,) where a reference trajectory (the one feedback was given on) ends, as execution would
        count it (a grid domain snaps it to its cell); by default its final position. (n, T, S) trajectories
        give (n, 2), each row the value of its trajectory alone."""
        return self.final_position(trajectory)

    def links(self, trajectories: np.ndarray) -> np.ndarray | None:
        """(T, k, 2) points of the body per state, joined by lines in recordings (an arm's links); None
        for a domain whose body is just the plane point."""
        return None

    def body_model(self):
        """The MuJoCo model (``mujoco.MjModel``) the body is simulated with, drawn in 3-D by recordings; None
        for a domain with no such model. Imports MuJoCo: call it only where a 3-D body is wanted."""
        return None

    def body_qpos(self, trajectories: np.ndarray, target=None) -> np.ndarray:
        """(T, S) trajectory -> (T, nq) ``qpos`` of :meth:`body_model` per state, with the model's target (if
        it has one) at ``target`` (2,) plane units; only for a domain with a body model."""
        raise NotImplementedError(f"the {self.name} domain has no body model")

    def display(self, distance: float) -> str:
        """A plane distance for people, e.g. "4.8 cm"."""
        return f"{distance * self.display_scale:.1f} {self.display_unit}"

    def final_position(self, trajectories: np.ndarray) -> np.ndarray:
        """(..., length, S) trajectories -> (..., 2) final position on the plane."""
        return self.plane_path(np.asarray(trajectories)[..., -1:, :])[..., 0, :]

    def all_labels(self) -> list[Label]:
        import itertools
        return [tuple(c) for c in itertools.product(*(range(len(g.words)) for g in self.vocab.groups))]
