"""Many reacher trackings at once: the controller and RK4 integration of :func:`reacher_sim.track`, as
numpy over a batch, with MuJoCo's own dynamics identified from the model.

Why: verifying an Extrapolate of 64 λ tracks 64 trajectories; one :func:`~reacher_sim.track` costs ~0.8 ms,
almost all of it MuJoCo's C (8 model evaluations per control step), so neither fewer Python calls nor
MuJoCo's ``rollout`` module (open-loop controls only; this controller closes the loop every step) can make
the batch much cheaper. The arm is two hinge joints about z: its mass matrix depends on the elbow angle
only, M(q2) = A + B cos q2 + C sin q2, and with no gravity torque about z, no springs and no contact,
the equations of motion are M(q2) qacc = tau - damping qvel - c(q, qvel) with c the Coriolis and centrifugal
terms, which follow from dM/dq2 (Christoffel symbols). A, B, C are read from MuJoCo (``mj_fullM`` at three
elbow angles) and every term is checked against MuJoCo (``qfrc_bias``, ``qfrc_passive``, ``mj_inverse``)
at random states when the tracker is built; a model that does not fit is tracked by MuJoCo instead.

The joint limit (|theta2| <= JOINT1_RANGE, a soft constraint) is the one force this model leaves out: a
trajectory that comes within ``LIMIT_MARGIN`` of it, desired or realized, is tracked again by
:func:`~reacher_sim.track`. Everything else matches ``track`` to rounding (a test bounds the difference by
1e-6 on states, actions, RMSE and the final fingertip).
"""

from __future__ import annotations

import functools
import math

import mujoco
import numpy as np

from nudge.domains.reacher import DT, JOINT1_RANGE, REACHER
from nudge.domains.reacher_sim import FRAME_SKIP, KD, KP, TIMESTEP, ReacherSim, Tracking, load_model, track

LIMIT_MARGIN = 0.05
"""rad: items whose elbow comes this close to the joint limit are tracked by MuJoCo (the constraint)."""
FIT_TOLERANCE = 1e-9
"""Largest relative misfit of the identified dynamics against MuJoCo's before the tracker refuses them."""
CHECKPOINT_STEPS = 10
"""Control steps between two calls of track_many's ``checkpoint`` (a few ms of a batch of 64)."""
MIN_BATCH = 8
"""Below this many trajectories, MuJoCo one by one is faster than the numpy batch (its cost barely grows
with the batch; MuJoCo's grows linearly)."""


class BatchTracker:
    """Tracks (B, T, S) desired trajectories at once; not thread-safe (one per thread, like ReacherSim)."""

    def __init__(self, model: mujoco.MjModel | None = None):
        self.sim = ReacherSim(load_model() if model is None else model)
        m, sim = self.sim.model, self.sim
        self._v = sim._v
        vi = np.arange(sim._v.start, sim._v.stop)
        self.damping = m.dof_damping[vi].copy()
        self._damp0, self._damp1 = (float(x) for x in self.damping)
        self.gear = sim._gear.copy()
        self.low, self.high = sim._ctrl_low.copy(), sim._ctrl_high.copy()
        m0, mpi, mhalf = (self._full_m(q2) for q2 in (0.0, math.pi, math.pi / 2))
        self.A = (m0 + mpi) / 2
        self.B = (m0 - mpi) / 2
        self.C = mhalf - self.A
        self.exact = self._fits(np.random.default_rng(0))

    # ---- identification ----------------------------------------------------------------------------------

    def _full_m(self, q2: float) -> np.ndarray:
        sim = self.sim
        sim.reset((0.0, q2), (0.0, 0.0))
        mujoco.mj_forward(sim.model, sim.data)
        full = np.zeros((sim.model.nv, sim.model.nv))
        mujoco.mj_fullM(sim.model, sim.data, full)
        return full[self._v, self._v]

    def _fits(self, rng: np.random.Generator) -> bool:
        """Mass matrix, bias, passive force and inverse dynamics against MuJoCo at random states."""
        sim, m, d = self.sim, self.sim.model, self.sim.data
        worst = 0.0
        for _ in range(8):
            q = rng.uniform([-math.pi, -2.5], [math.pi, 2.5])
            v = rng.uniform(-20, 20, size=2)
            acc = rng.uniform(-500, 500, size=2)
            sim.reset(q, v)
            mujoco.mj_forward(m, d)
            full = np.zeros((m.nv, m.nv))
            mujoco.mj_fullM(m, d, full)
            mq, dm = self._mass(np.array([q[1]]))
            c = self._bias(dm, v[None, 0:1].T[0], v[None, 1:2].T[0])
            d.qacc[:] = 0.0
            d.qacc[self._v] = acc
            mujoco.mj_inverse(m, d)
            ours_inverse = mq[0] @ acc + np.array([c[0][0], c[1][0]]) + self.damping * v
            for ours, theirs in ((mq[0], full[self._v, self._v]), (np.array([c[0][0], c[1][0]]), d.qfrc_bias[self._v]),
                                 (-self.damping * v, d.qfrc_passive[self._v]),
                                 (ours_inverse, d.qfrc_inverse[self._v])):
                worst = max(worst, float(np.abs(ours - theirs).max() / (np.abs(theirs).max() + 1.0)))
        return worst <= FIT_TOLERANCE

    # ---- dynamics over a batch ---------------------------------------------------------------------------

    def _mass(self, q2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(B,) elbow angles -> M (B, 2, 2) and dM/dq2 (B, 2, 2) (for the fit check; the loop uses
        :meth:`_terms`)."""
        cos, sin = np.cos(q2)[:, None, None], np.sin(q2)[:, None, None]
        return self.A + self.B * cos + self.C * sin, self.C * cos - self.B * sin

    @staticmethod
    def _bias(dm: np.ndarray, v0: np.ndarray, v1: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Coriolis and centrifugal forces from dM/dq2 (M depends on q2 only): c_i = sum_jk G_ijk v_j v_k."""
        d00, d01, d11 = dm[:, 0, 0], dm[:, 0, 1], dm[:, 1, 1]
        c0 = v1 * (d00 * v0 + d01 * v1)
        c1 = v1 * (d01 * v0 + d11 * v1) - 0.5 * (d00 * v0 * v0 + 2.0 * d01 * v0 * v1 + d11 * v1 * v1)
        return c0, c1

    def _terms(self, q1, v0, v1):
        """M's three entries and the bias of both joints, all (B,): :meth:`_mass` and :meth:`_bias` on
        one-dimensional arrays with Python-float coefficients (no (B, 2, 2) temporaries in the loop)."""
        (a00, a01, a11), (b00, b01, b11), (c00, c01, c11) = self._coefficients
        cos, sin = np.cos(q1), np.sin(q1)
        m00, m01, m11 = a00 + b00 * cos + c00 * sin, a01 + b01 * cos + c01 * sin, a11 + b11 * cos + c11 * sin
        d00, d01, d11 = c00 * cos - b00 * sin, c01 * cos - b01 * sin, c11 * cos - b11 * sin
        c0 = v1 * (d00 * v0 + d01 * v1)
        c1 = v1 * (d01 * v0 + d11 * v1) - 0.5 * (d00 * v0 * v0 + 2.0 * d01 * v0 * v1 + d11 * v1 * v1)
        return m00, m01, m11, c0, c1

    @functools.cached_property
    def _coefficients(self):
        return tuple((float(x[0, 0]), float(x[0, 1]), float(x[1, 1])) for x in (self.A, self.B, self.C))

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
        if desired.ndim != 3 or desired.shape[1:] != REACHER.layout.shape:
            raise ValueError(f"desired has shape {desired.shape}; expected (B, {', '.join(map(str, REACHER.layout.shape))})")
        if not self.exact or len(desired) < MIN_BATCH:
            return [checkpoint() or track(self.sim, x) for x in desired]
        sq, sv = self.sim._sq, self.sim._sv
        q_d, v_d = desired[:, :, sq], desired[:, :, sv]  # (B, T, 2)
        base = np.diff(v_d, axis=1) / DT + KP * q_d[:, :-1] + KD * v_d[:, :-1]  # (B, T-1, 2)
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
        near_limit = (np.abs(angles[:, :, 1]).max(1) > JOINT1_RANGE - LIMIT_MARGIN) | \
                     (np.abs(q_d[:, :, 1]).max(1) > JOINT1_RANGE - LIMIT_MARGIN)
        err = angles - q_d
        rmse = np.sqrt((err ** 2).mean(axis=(1, 2)))
        actions = np.clip(raw, self.low, self.high).astype(np.float32)
        out = []
        for i in range(n):
            if near_limit[i]:
                checkpoint()
                out.append(track(self.sim, desired[i]))
                continue
            states = np.empty(REACHER.layout.shape, np.float32)
            states[:, sq], states[:, sv] = angles[i], rates[i]
            out.append(Tracking(states, actions[i], float(rmse[i]), self._fingertip(angles[i, -1])))
        return out

    def _fingertip(self, q: np.ndarray) -> np.ndarray:
        """MuJoCo's fingertip position at joint angles ``q`` (2,), as track() reads it after its last step."""
        sim = self.sim
        sim.data.qpos[sim._q] = q
        mujoco.mj_kinematics(sim.model, sim.data)
        return sim.data.xpos[sim._fingertip, :2].copy()
