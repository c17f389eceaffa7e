"""2-DoF reacher (paper §4), the arm of Gymnasium's Reacher-v5: what it is, with no simulator.

Two hinge joints on a plane: ``joint0`` at the origin (unlimited) and ``joint1`` at the end of a 0.1 m
link (range ±3.0 rad); the fingertip sits 0.11 m beyond ``joint1``. Both are torque-driven by motors of
gear 200 and control range ±1. A trajectory is the 51 states s_0..s_50 of one 50-step episode
(dt = 0.02 s):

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

This module is the spec: the constants, the layout, the vocabulary and the arm's geometry. It imports none
of the machinery, which imports it: the simulation (MuJoCo, RK4, timestep 0.01 s, frame_skip 2) in
:mod:`~nudge.domains.reacher.sim`, the dynamics identified from it in :mod:`~nudge.domains.reacher.dynamics`,
the trackers over those in :mod:`~nudge.domains.reacher.single` (one trajectory, a C loop) and
:mod:`~nudge.domains.reacher.batch` (many, numpy). The :class:`~nudge.domains.base.Domain` that serves it is
:mod:`~nudge.domains.reacher.domain`.
"""

from __future__ import annotations

import numpy as np

from nudge.layout import StateField, TrajectoryLayout
from nudge.vocab import Vocabulary, WordGroup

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
skips the inner disk of ``sim.MIN_TARGET_RADIUS`` (see :func:`nudge.domains.reacher.sim.sample_target`)."""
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
SHOULDER_LIMIT = 3.4
"""Largest |theta1| (rad) a caller's own trajectory may reach once shifted by whole turns to start within
±π (:mod:`nudge.inputs`): π plus the overshoot of a reach to a target behind the base. Beyond it the
shoulder goes the long way round, which the training families hold only by accident (0.8% of their
trajectories pass it) and where verified Adjust passed 24% of the time: such a trajectory is refused,
naming this range, rather than answered badly. A constant shift of whole turns is no change of meaning (the
arm is planar: neither its dynamics nor its fingertip depend on theta1's turn count), so it is done."""
DIRECTIONS = 8
"""Directions of feedback, spread uniformly: angle k·45°, k = 0..7, 0 = +x."""

LAYOUT = TrajectoryLayout(
    fields=(
        StateField("theta1", "rad", "angle of joint0 (shoulder), unlimited", period=2 * np.pi,
                   wrap_limit=SHOULDER_LIMIT),
        # the joint range is ±3.0 rad, but MuJoCo's limits are soft: recorded states overshoot it (the
        # expert by ~2 mrad, a policy slamming the limit by up to 0.24 rad), and must be accepted
        StateField("theta2", "rad", "angle of joint1 (elbow) relative to link 0; joint range ±3.0, "
                   "soft", -JOINT1_ACCEPT, JOINT1_ACCEPT, period=2 * np.pi),
        StateField("theta1_dot", "rad/s", "angular velocity of joint0", rate_of="theta1"),
        StateField("theta2_dot", "rad/s", "angular velocity of joint1", rate_of="theta2"),
    ),
    length=EPISODE_STEPS + 1,
    dt=DT,
)
"""The trajectory: the table above."""
VOCAB = Vocabulary((WordGroup("x", ("left", "none", "right")), WordGroup("y", ("down", "none", "up"))))
"""The feedback word groups: the fingertip's change along x and along y, 3 bins each."""
EXAMPLES = ("reach higher", "move right", "move down and to the left", "move a bit to the left")
"""Feedback texts a person might send."""
TEXTS = {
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
"""The canonical text of each label, by its words (x, y)."""


def fingertip(theta1, theta2) -> np.ndarray:
    """Analytic forward kinematics: joint angles (...) -> fingertip (..., 2) in metres."""
    theta1, theta2 = np.asarray(theta1, np.float64), np.asarray(theta2, np.float64)
    return np.stack([LINK0 * np.cos(theta1) + LINK1 * np.cos(theta1 + theta2),
                     LINK0 * np.sin(theta1) + LINK1 * np.sin(theta1 + theta2)], axis=-1)


def direction_vector(k: int) -> np.ndarray:
    """Unit vector of feedback direction k (angle k·45°)."""
    a = 2 * np.pi * k / DIRECTIONS
    return np.array([np.cos(a), np.sin(a)])
