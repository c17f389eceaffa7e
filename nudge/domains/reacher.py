"""2-DoF reacher (paper §4), the arm of Gymnasium's Reacher-v5.

Two hinge joints on a plane: ``joint0`` at the origin (unlimited) and ``joint1`` at the end of a 0.1 m
link (range ±3.0 rad); the fingertip sits 0.11 m beyond ``joint1``. Both are torque-driven by motors of
gear 200 and control range ±1. The simulation (MuJoCo, RK4, timestep 0.01 s, frame_skip 2) lives in
:mod:`nudge.domains.reacher_sim`; this module holds what needs no simulator. A trajectory is the 51
states s_0..s_50 of one 50-step episode (dt = 0.02 s):

=====  ==========  =======  ==========================================================
 col   name        unit     meaning
=====  ==========  =======  ==========================================================
 0     theta1      rad      angle of joint0 (qpos[0] in Reacher-v5), 0 = link along +x
 1     theta2      rad      angle of joint1 relative to link 0 (qpos[1]), range ±3 (soft)
 2     theta1_dot  rad/s    angular velocity of joint0 (qvel[0])
 3     theta2_dot  rad/s    angular velocity of joint1 (qvel[1])
=====  ==========  =======  ==========================================================

Feedback describes the difference of final fingertip positions of two episodes that share their start,
discretized to 3 bins per axis: group ``x`` = (left, none, right), group ``y`` = (down, none, up). In the
data, the second episode reaches the first one's target moved ``STEP`` metres along one of 8 directions
spread uniformly on the plane; a component counts when it exceeds ``THRESHOLD``.
"""

from __future__ import annotations

import contextlib
import functools
import math
import threading

import numpy as np

from nudge.domains.base import Domain, Execution
from nudge.feedback import AXIS_OF, read_moves
from nudge.layout import StateField, TrajectoryLayout
from nudge.vocab import Label, Vocabulary, WordGroup

LINK0 = 0.1
"""Metres from joint0 to joint1."""
LINK1 = 0.11
"""Metres from joint1 to the fingertip."""
EPISODE_STEPS = 50
"""Control steps per episode."""
DT = 0.02
"""Seconds per control step (timestep 0.01 x frame_skip 2)."""
TARGET_RADIUS = 0.2
"""Targets are drawn uniformly in the disk of this radius (metres), as in Reacher-v5; the data's expert
skips the inner disk of ``reacher_sim.MIN_TARGET_RADIUS`` (see :func:`reacher_sim.sample_target`)."""
STEP = 0.05
"""Metres a feedback moves the target."""
THRESHOLD = 0.35 * STEP
"""A final-fingertip change counts along an axis past this many metres (between 0 and STEP·sin 45°)."""
JOINT1_RANGE = 3.0
"""joint1's range (rad), as in Reacher-v5."""
JOINT1_ACCEPT = 3.3
"""Largest |theta2| (rad) a trajectory may hold: the range plus the overshoot of MuJoCo's soft limit. Full
torque into the limit for a whole episode reaches 3.24 rad, random actions 3.22 rad: any Reacher-v5
episode fits."""
DIRECTIONS = 8
"""Directions of feedback, spread uniformly: angle k·45°, k = 0..7, 0 = +x."""

_RENDER = {
    ("none", "none"): "stay",
    ("right", "none"): "move right",
    ("left", "none"): "move left",
    ("none", "up"): "reach higher",
    ("none", "down"): "reach lower",
    ("right", "up"): "move up and to the right",
    ("left", "up"): "move up and to the left",
    ("right", "down"): "move down and to the right",
    ("left", "down"): "move down and to the left",
}


def fingertip(theta1, theta2) -> np.ndarray:
    """Analytic forward kinematics: joint angles (...) -> fingertip (..., 2) in metres."""
    theta1, theta2 = np.asarray(theta1, np.float64), np.asarray(theta2, np.float64)
    return np.stack([LINK0 * np.cos(theta1) + LINK1 * np.cos(theta1 + theta2),
                     LINK0 * np.sin(theta1) + LINK1 * np.sin(theta1 + theta2)], axis=-1)


class Reacher(Domain):
    name = "reacher"
    description = "the 2-DoF arm of Gymnasium Reacher-v5 (MuJoCo), 50 torque-controlled steps"
    layout = TrajectoryLayout(
        fields=(
            StateField("theta1", "rad", "angle of joint0 (shoulder), unlimited"),
            # the joint range is ±3.0 rad, but MuJoCo's limits are soft: recorded states overshoot it (the
            # expert by ~2 mrad, a policy slamming the limit by up to 0.24 rad), and must be accepted
            StateField("theta2", "rad", "angle of joint1 (elbow) relative to link 0; joint range ±3.0, "
                       "soft", -JOINT1_ACCEPT, JOINT1_ACCEPT),
            StateField("theta1_dot", "rad/s", "angular velocity of joint0", rate_of="theta1"),
            StateField("theta2_dot", "rad/s", "angular velocity of joint1", rate_of="theta2"),
        ),
        length=EPISODE_STEPS + 1,
        dt=DT,
    )
    vocab = Vocabulary((WordGroup("x", ("left", "none", "right")), WordGroup("y", ("down", "none", "up"))))
    examples = ("reach higher", "move right", "move down and to the left", "move a bit to the left")
    plane_point = "fingertip"
    plane_unit = "m"
    display_unit = "cm"
    display_scale = 100.0
    executed_as = "tracked in MuJoCo"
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
        return _RENDER[self.vocab.words_of(label)]

    def label_of_displacement(self, displacement: np.ndarray) -> Label:
        d = np.asarray(displacement, dtype=np.float64)
        return tuple(int(np.digitize(v, [-THRESHOLD, THRESHOLD])) for v in d[:2])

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
        return np.sqrt((err ** 2).mean(axis=(-2, -1)))

    @functools.cached_property
    def _rate_pairs(self) -> tuple[list[int], list[int]]:
        """Columns of the angles that have a rate field, and of those rate fields, in the same order."""
        pairs = [(self.layout.column(f.rate_of), self.layout.column(f.name)) for f in self.layout.fields if f.rate_of]
        return [a for a, _ in pairs], [r for _, r in pairs]

    def plane_path(self, trajectories: np.ndarray) -> np.ndarray:
        t = np.asarray(trajectories)
        theta1, theta2 = self._theta
        return fingertip(t[..., theta1], t[..., theta2])

    def final_position(self, trajectories: np.ndarray) -> np.ndarray:
        """As :meth:`Domain.final_position`; one (T, S) trajectory (each verification asks twice) in plain
        floats: the same float64 operations in the same order as :func:`fingertip`, so the same values
        (a test checks numpy's cos and sin against math's here), in 1 numpy call instead of ~15."""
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

    def execute(self, desired: np.ndarray) -> Execution:
        """Track ``desired`` as MuJoCo (Reacher-v5's model) does with the computed-torque controller of
        :func:`nudge.domains.reacher_sim.track`, on a pooled
        :class:`nudge.domains.reacher_single.SingleTracker` (MuJoCo's dynamics in a C loop, MuJoCo itself
        near the joint limit; the same results as ``track``)."""
        with pooled_tracker() as tracker:
            tr = tracker.track(desired)
        return Execution(states=tr.states, actions=tr.actions, final=tr.final_fingertip, rmse=tr.rmse)

    def execute_many(self, desired: np.ndarray, checkpoint=None) -> list[Execution]:
        """:meth:`execute` of each of (n, T, S) ``desired`` (:class:`nudge.domains.reacher_batch.BatchTracker`:
        the same controller and dynamics, one by one in C below ``MIN_BATCH_COMPILED``, as numpy over the
        batch above; the same results as one by one). ``checkpoint``: see :meth:`Domain.execute_many`."""
        return [Execution(states=tr.states, actions=tr.actions, final=tr.final_fingertip, rmse=tr.rmse)
                for tr in thread_batch_tracker().track_many(desired, checkpoint)]


def direction_vector(k: int) -> np.ndarray:
    """Unit vector of feedback direction k (angle k·45°)."""
    a = 2 * np.pi * k / DIRECTIONS
    return np.array([np.cos(a), np.sin(a)])


_local = threading.local()
_pool: list = []
_pool_lock = threading.Lock()


@contextlib.contextmanager
def pooled_tracker():
    """A :class:`nudge.domains.reacher_single.SingleTracker` (and its simulator) for one execution, handed
    back to a shared pool after it. The pool holds as many as were ever in use at once (the server computes
    --threads calls at a time), not one per thread that ever ran a call: the server's pool has many more
    threads than that, and one MjData each grew its memory for the whole life of the process."""
    with _pool_lock:
        tracker = _pool.pop() if _pool else None
    if tracker is None:
        from nudge.domains.reacher_single import SingleTracker

        tracker = SingleTracker()
    try:
        yield tracker
    finally:
        with _pool_lock:
            _pool.append(tracker)


def thread_sim():
    """This thread's :class:`nudge.domains.reacher_sim.ReacherSim` (one MjData per thread over the shared
    model; the server runs a pool). Imported here, not at the top: MuJoCo loads only where a trajectory is
    executed, and reacher_sim itself imports this module."""
    sim = getattr(_local, "sim", None)
    if sim is None:
        from nudge.domains.reacher_sim import ReacherSim

        sim = _local.sim = ReacherSim()
    return sim


def thread_batch_tracker():
    """This thread's :class:`nudge.domains.reacher_batch.BatchTracker` (built once per thread; the arm's
    dynamics are identified from MuJoCo once per process)."""
    tracker = getattr(_local, "batch", None)
    if tracker is None:
        from nudge.domains.reacher_batch import BatchTracker

        tracker = _local.batch = BatchTracker()
    return tracker


REACHER = Reacher()
