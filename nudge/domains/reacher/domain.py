"""The reacher as a served :class:`~nudge.domains.base.Domain`: the spec's facts (:mod:`.spec`) read by the
service, the grammar between labels and text, and execution on the trackers.

Execution imports the machinery inside the calls that need it: MuJoCo loads only where a trajectory is
executed (``import nudge.domains`` stays numpy-only).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from nudge.domains.base import IDENTIFIED_DYNAMICS, MUJOCO, Domain, Execution
from nudge.domains.reacher.spec import EXAMPLES, LAYOUT, LINK0, LINK1, STEP, TEXTS, THRESHOLD, VOCAB, fingertip
from nudge.feedback import AXIS_OF, read_moves
from nudge.layout import TimeRules
from nudge.vocab import Label


class Reacher(Domain):
    name = "reacher"
    description = "the 2-DoF arm of Gymnasium Reacher-v5 (MuJoCo), 50 torque-controlled steps"
    layout = LAYOUT
    # states up to 0.05 s apart are interpolated: the fastest reach of the training families lasts 0.16 s, so
    # it keeps at least 3 samples; a held or cut stretch may move the fingertip 2 mm, under half of the
    # 5 mm that judging a sized ask tolerates
    input_time = TimeRules(continuous=True, max_dt=0.05, rest=0.002)
    vocab = VOCAB
    examples = EXAMPLES
    plane_point = "fingertip"
    plane_unit = "m"
    display_unit = "cm"
    display_scale = 100.0
    # what runs most trajectories; each Execution says what ran it (executed_by)
    executed_as = "tracked with MuJoCo's identified dynamics (MuJoCo steps near the elbow's limit)"
    executors = {IDENTIFIED_DYNAMICS: "tracked with MuJoCo's identified dynamics", MUJOCO: "stepped in MuJoCo"}
    rmse_unit = "rad"
    rmse_scale = 1.0
    # the fingertip error a 0.05 rad joint RMSE causes is about 0.05·(LINK0 + LINK1) ≈ 1.6 cm, below THRESHOLD
    # (1.75 cm), so a passing change is no artefact of poor tracking; the expert tracks to ~2e-4 rad
    tracking_rmse_max = 0.05

    def parse(self, text: str) -> Label:
        return self.label_of_moves(read_moves(text, with_numbers=False, example=self.examples[0]))

    def label_of_moves(self, moves) -> Label:
        words = {"x": "none", "y": "none"}
        for m in moves:
            words[AXIS_OF[m.direction]] = m.direction
        return tuple(g.words.index(words[g.name]) for g in self.vocab.groups)

    def render(self, label: Label) -> str:
        return TEXTS[self.vocab.words_of(label)]

    def label_of_displacement(self, displacement: np.ndarray) -> Label:
        d = np.asarray(displacement, dtype=np.float64)
        return tuple(int(np.digitize(v, [-THRESHOLD, THRESHOLD])) for v in d[:2])

    def labels_of_displacements(self, displacements: np.ndarray) -> np.ndarray:
        """As :meth:`label_of_displacement`, every row at once (the same digitisation)."""
        d = np.asarray(displacements, dtype=np.float64).reshape(-1, 2)
        return np.digitize(d, [-THRESHOLD, THRESHOLD]).astype(np.int64)

    def direction_of(self, label: Label) -> np.ndarray:
        """The displacement the label names: STEP metres along its direction (zero for "stay")."""
        v = np.array([k - 1 for k in self.vocab.check(label)], dtype=np.float64)
        n = np.linalg.norm(v)
        return v / n * STEP if n else v

    def consistency(self, trajectories: np.ndarray) -> np.ndarray:
        """RMS (rad/s) of each angle's change per step against the mean of its recorded velocities at both
        ends (the trapezoid rule): near 0 for a MuJoCo episode, large for columns in the wrong order or
        velocities that do not belong to the angles."""
        t = np.asarray(trajectories, np.float64)
        angles, rates = self._rate_pairs
        x, v = t[..., angles], t[..., rates]  # (..., T, k) each: every angle with its velocity
        err = (x[..., 1:, :] - x[..., :-1, :]) / self.layout.dt - (v[..., 1:, :] + v[..., :-1, :]) / 2
        # one trajectory's steps as one row: each row's mean is then the same whatever the batch around it
        # (an Adjust scores its input and its answer in one call)
        flat = err.reshape(*err.shape[:-2], -1)
        return np.sqrt(np.add.reduce(flat * flat, axis=-1) / flat.shape[-1])  # the mean, without its wrapper

    @functools.cached_property
    def _rate_pairs(self) -> tuple[list[int] | slice, list[int] | slice]:
        """Columns of the angles that have a rate field, and of those rate fields, in the same order; a slice
        where they are adjacent (a view instead of a copy)."""
        pairs = [(self.layout.column(f.rate_of), self.layout.column(f.name)) for f in self.layout.fields if f.rate_of]
        return tuple(_as_slice([c[i] for c in pairs]) for i in (0, 1))

    def plane_path(self, trajectories: np.ndarray) -> np.ndarray:
        t = np.asarray(trajectories)
        theta1, theta2 = self._theta
        return fingertip(t[..., theta1], t[..., theta2])

    def final_position(self, trajectories: np.ndarray) -> np.ndarray:
        """As :meth:`Domain.final_position`; one (T, S) trajectory (each verification asks twice) in plain
        floats: the same float64 operations in the same order as :func:`~nudge.domains.reacher.spec.fingertip`,
        so the same values (a test checks numpy's cos and sin against math's here), in 1 numpy call instead
        of ~15."""
        t = np.asarray(trajectories)
        if t.ndim != 2:
            return super().final_position(t)
        t1, t2 = float(t[-1, self._theta[0]]), float(t[-1, self._theta[1]])
        return np.array([LINK0 * math.cos(t1) + LINK1 * math.cos(t1 + t2),
                         LINK0 * math.sin(t1) + LINK1 * math.sin(t1 + t2)])

    @functools.cached_property
    def _theta(self) -> tuple[int, int]:
        """The columns of theta1 and theta2, looked up by name once."""
        return self.layout.column("theta1"), self.layout.column("theta2")

    def workspace(self) -> np.ndarray:
        """The disk the fingertip can reach: radius LINK0 + LINK1 around the shoulder."""
        a = np.linspace(0.0, 2 * np.pi, 97)
        return (LINK0 + LINK1) * np.stack([np.cos(a), np.sin(a)], axis=1)

    def links(self, trajectories: np.ndarray) -> np.ndarray:
        """(T, 3, 2) shoulder, elbow and fingertip per state."""
        theta1 = np.asarray(trajectories, np.float64)[:, self.layout.column("theta1")]
        elbow = LINK0 * np.stack([np.cos(theta1), np.sin(theta1)], axis=1)  # (T, 2)
        return np.stack([np.zeros_like(elbow), elbow, self.plane_path(trajectories)], axis=1)

    def body_model(self):
        """Reacher-v5's MJCF (:data:`nudge.domains.reacher.sim.MJCF`), compiled once per process."""
        from nudge.domains.reacher.sim import load_model

        return load_model()

    def body_qpos(self, trajectories: np.ndarray, target=None) -> np.ndarray:
        """Reacher-v5's ``qpos = [joint0, joint1, target_x, target_y]``: the layout's angles and the target
        (its slide joints' ``ref`` equals the body's rest position, so qpos is the target's x, y in metres);
        the target sits at the origin when none is given, as :meth:`ReacherSim.reset` puts it."""
        model = self.body_model()
        t = np.asarray(trajectories, np.float64)
        qpos = np.zeros((len(t), model.nq))
        for joint, column in (("joint0", self._theta[0]), ("joint1", self._theta[1])):
            qpos[:, model.joint(joint).qposadr[0]] = t[:, column]
        if target is not None:
            for joint, v in zip(("target_x", "target_y"), np.asarray(target, np.float64)):
                qpos[:, model.joint(joint).qposadr[0]] = v
        return qpos

    def execute(self, desired: np.ndarray) -> Execution:
        """Track ``desired`` with the computed-torque controller of :func:`nudge.domains.reacher.sim.track`
        on a pooled :class:`nudge.domains.reacher.single.SingleTracker`: a C loop over the dynamics
        identified from Reacher-v5's MuJoCo model (``executed_by`` IDENTIFIED_DYNAMICS), MuJoCo stepping
        where the elbow comes near its joint limit or the loop is not built (MUJOCO); the same results as
        ``track`` either way."""
        from nudge.domains.reacher.single import pooled_tracker

        with pooled_tracker() as tracker:
            return _execution(tracker.track(desired))

    def execute_many(self, desired: np.ndarray, checkpoint=None) -> list[Execution]:
        """:meth:`execute` of each of (n, T, S) ``desired`` (:class:`nudge.domains.reacher.batch.BatchTracker`:
        the same controller and dynamics, one by one in C below ``MIN_BATCH_COMPILED``, as numpy over the
        batch above, MuJoCo near the joint limit; the same results as one by one). ``checkpoint``: see
        :meth:`Domain.execute_many`."""
        from nudge.domains.reacher.batch import thread_batch_tracker

        return [_execution(tr) for tr in thread_batch_tracker().track_many(desired, checkpoint)]


def _execution(tr) -> Execution:
    """A tracker's :class:`~nudge.domains.reacher.sim.Tracking` as the domain's :class:`Execution`."""
    return Execution(states=tr.states, actions=tr.actions, final=tr.final_fingertip, rmse=tr.rmse,
                     executed_by=tr.executed_by)


REACHER = Reacher()


def _as_slice(columns: list[int]) -> list[int] | slice:
    """``columns`` as a slice when they are consecutive and ascending, else the list itself."""
    if columns and columns == list(range(columns[0], columns[0] + len(columns))):
        return slice(columns[0], columns[0] + len(columns))
    return columns
