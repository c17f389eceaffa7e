"""Many reacher trackings at once: the controller and RK4 integration of
:func:`~nudge.domains.reacher.sim.track`, as numpy over a batch, with MuJoCo's own dynamics identified from
the model (:func:`nudge.domains.reacher.dynamics.identify`).

Why: verifying an Extrapolate of 64 λ tracks 64 trajectories; one :func:`~nudge.domains.reacher.sim.track` costs ~0.8 ms,
almost all of it MuJoCo's C (8 model evaluations per control step), so neither fewer Python calls nor
MuJoCo's ``rollout`` module (open-loop controls only; this controller closes the loop every step) can make
the batch much cheaper. Batches smaller than ``MIN_BATCH_COMPILED`` (``MIN_BATCH`` where the C kernel is not
built) go to :class:`nudge.domains.reacher.single.SingleTracker` one by one: the same dynamics in a C loop
beat numpy's per-call overhead up to hundreds of trajectories.

A trajectory that comes within ``LIMIT_MARGIN`` of the elbow's joint limit, desired or realized, is
tracked again by :func:`~nudge.domains.reacher.sim.track` (the constraint is the one force the identified model leaves
out). Everything else matches ``track`` to rounding (a test bounds the difference by 1e-6 on states,
actions, RMSE and the final fingertip).
"""

from __future__ import annotations

import threading

import mujoco
import numpy as np

from nudge.domains.base import IDENTIFIED_DYNAMICS
from nudge.domains.reacher.dynamics import ELBOW_CLEAR
from nudge.domains.reacher.sim import FRAME_SKIP, KD, KP, TIMESTEP, Tracking, feed_forward, track
from nudge.domains.reacher.single import SingleTracker
from nudge.domains.reacher.spec import LAYOUT

CHECKPOINT_STEPS = 10
"""Control steps between two calls of track_many's ``checkpoint`` (a few ms of a batch of 64)."""
MIN_BATCH = 8
"""Below this many trajectories, MuJoCo one by one is faster than the numpy batch (its cost barely grows
with the batch; MuJoCo's grows linearly), where the C kernel of :mod:`~nudge.domains.reacher.single` is
not built."""
MIN_BATCH_COMPILED = 512
"""Below this many trajectories, SingleTracker's C loop one by one is faster than the numpy batch: ~40 µs a
trajectory against ~25 ms for a batch of 256 or 512 (tools/bench_verify.py)."""


class BatchTracker:
    """Tracks (B, T, S) desired trajectories at once; not thread-safe (one per thread, like ReacherSim)."""

    def __init__(self, model: mujoco.MjModel | None = None):
        self.single = SingleTracker(model)
        self.sim, self.dynamics = self.single.sim, self.single.dynamics
        self.exact = self.dynamics.exact
        dyn = self.dynamics
        self._damp0, self._damp1 = (float(x) for x in dyn.damping)
        self.gear, self.low, self.high = dyn.gear, dyn.low, dyn.high

    # ---- dynamics over a batch ---------------------------------------------------------------------------

    def _terms(self, q1, v0, v1):
        """M's three entries and the bias of both joints, all (B,): ArmDynamics.mass and .bias on
        one-dimensional arrays with Python-float coefficients (no (B, 2, 2) temporaries in the loop)."""
        (a00, a01, a11), (b00, b01, b11), (c00, c01, c11) = self.dynamics.coefficients
        cos, sin = np.cos(q1), np.sin(q1)
        m00, m01, m11 = a00 + b00 * cos + c00 * sin, a01 + b01 * cos + c01 * sin, a11 + b11 * cos + c11 * sin
        d00, d01, d11 = c00 * cos - b00 * sin, c01 * cos - b01 * sin, c11 * cos - b11 * sin
        c0 = v1 * (d00 * v0 + d01 * v1)
        c1 = v1 * (d01 * v0 + d11 * v1) - 0.5 * (d00 * v0 * v0 + 2.0 * d01 * v0 * v1 + d11 * v1 * v1)
        return m00, m01, m11, c0, c1

    def _accel(self, q1, v0, v1, t0, t1):
        """qacc of both joints under joint torques (t0, t1), all (B,)."""
        m00, m01, m11, c0, c1 = self._terms(q1, v0, v1)
        r0 = t0 - self._damp0 * v0 - c0
        r1 = t1 - self._damp1 * v1 - c1
        det = m00 * m11 - m01 * m01
        return (m11 * r0 - m01 * r1) / det, (m00 * r1 - m01 * r0) / det

    # ---- tracking ----------------------------------------------------------------------------------------

    def track_many(self, desired: np.ndarray, checkpoint=None) -> list[Tracking]:
        """(B, T, S) desired trajectories -> one :class:`Tracking` each, as :func:`track` gives it.
        ``checkpoint()``, when given, is called every CHECKPOINT_STEPS control steps (or before each item
        tracked one by one); it raises to stop the work."""
        checkpoint = checkpoint or (lambda: None)
        desired = np.asarray(desired, np.float64)
        if desired.ndim != 3 or desired.shape[1:] != LAYOUT.shape:
            raise ValueError(f"desired has shape {desired.shape}; expected (B, {', '.join(map(str, LAYOUT.shape))})")
        if not self.exact or len(desired) < (MIN_BATCH_COMPILED if self.single.compiled else MIN_BATCH):
            return [checkpoint() or self.single.track(x) for x in desired]
        sq, sv = self.sim._sq, self.sim._sv
        q_d, v_d = desired[:, :, sq], desired[:, :, sv]  # (B, T, 2)
        base = feed_forward(q_d, v_d)  # (B, T-1, 2)
        steps = base.shape[1]
        q0, q1 = q_d[:, 0, 0].copy(), q_d[:, 0, 1].copy()
        v0, v1 = v_d[:, 0, 0].copy(), v_d[:, 0, 1].copy()
        n = len(desired)
        angles = np.empty((n, steps + 1, 2))
        rates = np.empty((n, steps + 1, 2))
        raw = np.empty((n, steps, 2))
        h = TIMESTEP
        for t in range(steps):
            if t % CHECKPOINT_STEPS == 0:
                checkpoint()
            angles[:, t, 0], angles[:, t, 1], rates[:, t, 0], rates[:, t, 1] = q0, q1, v0, v1
            a0 = base[:, t, 0] - KP * q0 - KD * v0
            a1 = base[:, t, 1] - KP * q1 - KD * v1
            m00, m01, m11, c0, c1 = self._terms(q1, v0, v1)
            f0 = m00 * a0 + m01 * a1 + c0 + self._damp0 * v0
            f1 = m01 * a0 + m11 * a1 + c1 + self._damp1 * v1
            u0, u1 = f0 * (1.0 / self.gear[0]), f1 * (1.0 / self.gear[1])
            raw[:, t, 0], raw[:, t, 1] = u0, u1
            t0 = self.gear[0] * np.clip(u0, self.low[0], self.high[0])
            t1 = self.gear[1] * np.clip(u1, self.low[1], self.high[1])
            for _ in range(FRAME_SKIP):  # MuJoCo's RK4: classic tableau, qpos integrated with each stage's qvel
                k1a0, k1a1 = self._accel(q1, v0, v1, t0, t1)
                k2v0, k2v1 = v0 + 0.5 * h * k1a0, v1 + 0.5 * h * k1a1
                k2a0, k2a1 = self._accel(q1 + 0.5 * h * v1, k2v0, k2v1, t0, t1)
                k3v0, k3v1 = v0 + 0.5 * h * k2a0, v1 + 0.5 * h * k2a1
                k3a0, k3a1 = self._accel(q1 + 0.5 * h * k2v1, k3v0, k3v1, t0, t1)
                k4v0, k4v1 = v0 + h * k3a0, v1 + h * k3a1
                k4a0, k4a1 = self._accel(q1 + h * k3v1, k4v0, k4v1, t0, t1)
                q0 = q0 + h / 6 * (v0 + 2 * k2v0 + 2 * k3v0 + k4v0)
                q1 = q1 + h / 6 * (v1 + 2 * k2v1 + 2 * k3v1 + k4v1)
                v0 = v0 + h / 6 * (k1a0 + 2 * k2a0 + 2 * k3a0 + k4a0)
                v1 = v1 + h / 6 * (k1a1 + 2 * k2a1 + 2 * k3a1 + k4a1)
        angles[:, steps, 0], angles[:, steps, 1], rates[:, steps, 0], rates[:, steps, 1] = q0, q1, v0, v1
        near_limit = (np.abs(angles[:, :, 1]).max(1) > ELBOW_CLEAR) | (np.abs(q_d[:, :, 1]).max(1) > ELBOW_CLEAR)
        err = angles - q_d
        rmse = np.sqrt((err ** 2).mean(axis=(1, 2)))
        actions = np.clip(raw, self.low, self.high).astype(np.float32)
        out = []
        for i in range(n):
            if near_limit[i]:
                checkpoint()
                out.append(track(self.sim, desired[i]))
                continue
            states = np.empty(LAYOUT.shape, np.float32)
            states[:, sq], states[:, sv] = angles[i], rates[i]
            out.append(Tracking(states, actions[i], float(rmse[i]), self.sim.fingertip_at(angles[i, -1]),
                                IDENTIFIED_DYNAMICS))
        return out


_local = threading.local()


def thread_batch_tracker() -> BatchTracker:
    """This thread's :class:`BatchTracker` (built once per thread; the arm's dynamics are identified from
    MuJoCo once per process)."""
    tracker = getattr(_local, "batch", None)
    if tracker is None:
        tracker = _local.batch = BatchTracker()
    return tracker
