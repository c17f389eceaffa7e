"""Reacher-v5 episodes recorded through Gymnasium itself, by a controller the data never used.

Callers record their behaviour in their own environment; this is such a caller. The environment is
``gymnasium.make("Reacher-v5")``; the controller is resolved-rate control of the fingertip: a desired
fingertip velocity KX (target - x), capped at VMAX, mapped to joint velocities by the damped least-squares
inverse of the Jacobian (J^T (J J^T + MU² I)^-1, well-behaved at the stretched-out start), and a joint
velocity loop, torque = KV (q'_d - q'), action = torque / gear, clipped to ±1 by the environment. No joint
reference, no inverse kinematics: none of the data's seven families.

A pair shares the start of one ``env.reset(seed=...)`` (Reacher-v5's own reset distribution) and sends the
controller to a target, then to that target moved STEP along one of the 8 directions (the target is set in
``qpos`` as Reacher-v5 stores it). Pairs are kept when both episodes end within ``REACH_TOLERANCE`` of their
targets, so their labels (from the realized fingertips) are clean.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nudge.domains import REACHER
from nudge.domains.reacher.spec import DIRECTIONS, EPISODE_STEPS, STEP, direction_vector

KX = 10.0
"""Fingertip position gain (1/s): desired fingertip velocity per metre of error."""
VMAX = 1.0
"""Largest desired fingertip speed (m/s)."""
MU = 0.02
"""Damping of the least-squares inverse (m)."""
KV = 50.0
"""Joint velocity gain (N·m·s/rad)."""
REACH_TOLERANCE = 0.005
"""Largest final fingertip distance to the target (m) of a kept episode."""


@dataclass(frozen=True)
class GymPairs:
    # (n, 51, 4) tau_1 in the layout's order
    first: np.ndarray
    # (n, 51, 4) tau_2
    second: np.ndarray
    # (n, 50, 2) the actions tau_1 was recorded with
    first_actions: np.ndarray
    # (n,) the direction index k (angle k·45°) tau_2's target was moved along
    direction: np.ndarray
    # how many pairs were recorded before the reach filter
    attempted: int


def _state(data) -> np.ndarray:
    s = np.empty(REACHER.layout.state_dim)
    s[[REACHER.layout.column("theta1"), REACHER.layout.column("theta2")]] = data.qpos[:2]
    s[[REACHER.layout.column("theta1_dot"), REACHER.layout.column("theta2_dot")]] = data.qvel[:2]
    return s


def _episode(env, seed: int, target: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """One episode from the reset of ``seed`` to ``target`` -> states (51, 4), actions (50, 2), reach error."""
    import mujoco

    env.reset(seed=seed)
    u = env.unwrapped
    m, d = u.model, u.data
    qpos, qvel = d.qpos.copy(), d.qvel.copy()
    qpos[2:4] = target  # Reacher-v5 keeps the target in qpos[2:4], its velocity in qvel[2:4]
    qvel[2:4] = 0.0
    u.set_state(qpos, qvel)
    tip = m.body("fingertip").id
    gear = m.actuator_gear[:, 0]
    jacp = np.zeros((3, m.nv))
    states, actions = [_state(d)], []
    for _ in range(EPISODE_STEPS):
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_jacBody(m, d, jacp, None, tip)
        J = jacp[:2, :2]  # (2, 2) fingertip x, y by joint0, joint1
        v = KX * (target - d.xpos[tip, :2])
        speed = float(np.linalg.norm(v))
        if speed > VMAX:
            v *= VMAX / speed
        qdot = J.T @ np.linalg.solve(J @ J.T + MU ** 2 * np.eye(2), v)
        action = np.clip(KV * (qdot - d.qvel[:2]) / gear, -1.0, 1.0)
        env.step(action.astype(np.float32))
        states.append(_state(d))
        actions.append(action)
    mujoco.mj_kinematics(m, d)
    error = float(np.linalg.norm(d.xpos[tip, :2] - target))
    return np.asarray(states, np.float32), np.asarray(actions, np.float32), error


def record(n_pairs: int, seed: int = 0) -> GymPairs:
    """Record up to ``n_pairs`` labelled pairs (seeds ``seed``, ``seed + 1``, ...), keeping clean ones."""
    import gymnasium as gym

    env = gym.make("Reacher-v5")
    rng = np.random.default_rng([seed, 11])
    first, second, acts, dirs = [], [], [], []
    for i in range(n_pairs):
        env.reset(seed=seed + i)
        centre = env.unwrapped.data.qpos[2:4].copy()  # Reacher-v5's own target draw
        k = int(rng.integers(DIRECTIONS))
        a, a_act, err_a = _episode(env, seed + i, centre)
        b, _, err_b = _episode(env, seed + i, centre + STEP * direction_vector(k))
        if max(err_a, err_b) <= REACH_TOLERANCE:
            first.append(a)
            second.append(b)
            acts.append(a_act)
            dirs.append(k)
    env.close()
    shape = (-1, *REACHER.layout.shape)
    return GymPairs(np.asarray(first, np.float32).reshape(shape), np.asarray(second, np.float32).reshape(shape),
                    np.asarray(acts, np.float32).reshape(-1, EPISODE_STEPS, 2), np.asarray(dirs, np.int64),
                    n_pairs)
