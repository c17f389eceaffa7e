"""One reacher tracking without MuJoCo in the loop: :func:`~nudge.domains.reacher.sim.track`'s controller and
RK4 integration in C (``_kernel.c``) over the dynamics identified from the model
(:func:`nudge.domains.reacher.dynamics.identify`).

Why: a verified Adjust tracks one trajectory, and ``track`` spends ~0.8 ms on it, almost all in MuJoCo's
C (8 model evaluations per control step, the pipeline of a general simulator for a two-joint arm). The
arithmetic itself is ~400 evaluations of a 2x2 mass matrix and its Christoffel terms: too much for Python
floats (~0.5 ms, measured, all inlined) or numpy on one trajectory (BatchTracker: ~11 ms, a call per
operation), ~10 µs in C. The kernel gives up where the identified model stops being MuJoCo's (the
elbow within ``LIMIT_MARGIN`` of its joint limit, desired or at any point RK4 evaluates; a state MuJoCo's
own checks would reset), and so does this tracker where the dynamics did not fit or the extension was not
built (it is optional, see pyproject.toml): those trajectories are tracked by ``track``. Everything else matches ``track`` to rounding (a test bounds the
difference by 1e-6 on states, actions, RMSE and the final fingertip).
"""

from __future__ import annotations

import contextlib
import math
import threading

import mujoco
import numpy as np

from nudge.domains.base import IDENTIFIED_DYNAMICS
from nudge.domains.reacher.dynamics import ELBOW_CLEAR, identify
from nudge.domains.reacher.sim import (FRAME_SKIP, KD, KP, TIMESTEP, ReacherSim, Tracking, desired_array,
                                       feed_forward, load_model)
from nudge.domains.reacher.sim import track as mujoco_track
from nudge.domains.reacher.spec import LAYOUT

try:
    from nudge.domains.reacher import _kernel
except ImportError:  # installed without a C compiler: every trajectory goes to MuJoCo
    _kernel = None


class SingleTracker:
    """Tracks one (T, S) desired trajectory as :func:`nudge.domains.reacher.sim.track` does; not thread-safe
    (one per thread or borrowed from a pool, like the ReacherSim it holds for MuJoCo's share of the work)."""

    def __init__(self, model: mujoco.MjModel | None = None):
        self.sim = ReacherSim(load_model() if model is None else model)
        self.dynamics = identify(self.sim.model)
        # False: every trajectory goes to MuJoCo (dynamics that do not fit, or no compiled kernel)
        self.compiled = _compiles(self.dynamics)

    def track(self, desired) -> Tracking:
        """``desired`` (T, S) -> its :class:`Tracking`, from the C loop where it can, else from MuJoCo."""
        return self.track_compiled(desired) or mujoco_track(self.sim, desired)

    def track_compiled(self, desired) -> Tracking | None:
        """The C loop's :class:`Tracking` of ``desired``, or None where only MuJoCo tracks it as
        :func:`nudge.domains.reacher.sim.track` does (see the module docstring)."""
        return _compiled(self.sim, self.dynamics, desired) if self.compiled else None


def track(sim: ReacherSim, desired, action_noise=None) -> Tracking:
    """:func:`nudge.domains.reacher.sim.track` on ``sim``, by the C loop where it can (the same states to
    rounding, see the module docstring): for callers that own their simulator, as the data generators do.
    With ``action_noise`` MuJoCo always tracks it (the C loop has no noisy executor)."""
    dynamics = identify(sim.model)
    if action_noise is None and _compiles(dynamics):
        out = _compiled(sim, dynamics, desired)
        if out is not None:
            return out
    return mujoco_track(sim, desired, action_noise)


def _compiles(dynamics) -> bool:
    """The C loop can track over ``dynamics``: the extension is built and the dynamics fit MuJoCo's."""
    return _kernel is not None and dynamics.exact


def _compiled(sim: ReacherSim, dynamics, desired) -> Tracking | None:
    desired = desired_array(desired)
    q_d, v_d = desired[:, sim._sq], desired[:, sim._sv]
    if not np.abs(q_d[:, 1]).max() <= ELBOW_CLEAR:
        return None
    length = LAYOUT.length
    angles, rates, raw = np.empty((length, 2)), np.empty((length, 2)), np.empty((length - 1, 2))
    (q0, q1), (v0, v1) = q_d[0].tolist(), v_d[0].tolist()
    if not _kernel.track(feed_forward(q_d, v_d), dynamics.packed, angles, rates, raw,
                         q0, q1, v0, v1, KP, KD, TIMESTEP, ELBOW_CLEAR, FRAME_SKIP):
        return None
    states = np.empty(LAYOUT.shape, np.float32)
    states[:, sim._sq], states[:, sim._sv] = angles, rates
    actions = np.clip(raw, dynamics.low, dynamics.high).astype(np.float32)
    err = angles - q_d
    rmse = math.sqrt(float((err * err).sum()) / err.size)  # np.mean's sum and division, without its wrapper
    return Tracking(states, actions, rmse, sim.fingertip_at(angles[-1]), IDENTIFIED_DYNAMICS)


_pool: list[SingleTracker] = []
_pool_lock = threading.Lock()


@contextlib.contextmanager
def pooled_tracker():
    """A :class:`SingleTracker` (and its simulator) for one execution, handed back to a shared pool after
    it. The pool holds as many as were ever in use at once (the server computes --threads calls at a time),
    not one per thread that ever ran a call: the server's pool has many more threads than that, and one
    MjData each grew its memory for the whole life of the process."""
    with _pool_lock:
        tracker = _pool.pop() if _pool else None
    if tracker is None:
        tracker = SingleTracker()
    try:
        yield tracker
    finally:
        with _pool_lock:
            _pool.append(tracker)
