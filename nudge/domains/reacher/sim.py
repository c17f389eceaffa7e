"""The reacher in MuJoCo: the Gymnasium Reacher-v5 arm, a torque-controlled expert and a tracker.

Shared by training (the expert records the data set) and serving (verification tracks decoded
trajectories). The model is Gymnasium's ``reacher.xml`` (Reacher-v5), so ``qpos = [joint0, joint1,
target_x, target_y]`` and ``qvel`` alike, and an action is the ``ctrl`` of Reacher-v5: two motor commands in
[-1, 1], gear 200 (N·m per unit). One control step is ``frame_skip = 2`` RK4 substeps of 0.01 s.

A state is one row of the trajectory layout of :mod:`nudge.domains.reacher.spec`::

    [theta1, theta2, theta1_dot, theta2_dot]  =  [qpos[joint0], qpos[joint1], qvel[joint0], qvel[joint1]]

Controller (used by :func:`track` and, through it, by :func:`expert`): torque-limited computed-torque
control. Before each control step t the desired acceleration is

    a = (v_d[t+1] - v_d[t]) / DT  +  KP (q_d[t] - q)  +  KD (v_d[t] - v)

(feed-forward from the desired velocities, PD on the error), MuJoCo's inverse dynamics (``mj_inverse``:
mass matrix with armature, Coriolis terms, joint damping) turns it into joint torques, and the torques
divided by the gear and clipped to the control range are the action held for the step. With exact
dynamics and no clipping the error obeys e'' + KD e' + KP e = 0, critically damped at ``OMEGA``.

Expert: from the start (theta0, theta_dot0) a quintic (minimum-jerk) joint-space reference reaches
``inverse_kinematics(target, near=theta0)`` with zero velocity and acceleration after ``REACH_STEPS``
steps and holds it; :func:`track` follows it. Trajectories are smooth and a deterministic function of
(start, target). Reach error (final fingertip to target) over 200 random Reacher-v5 starts and targets
(``tests/nudge/domains/test_reacher_sim.py::test_expert_reaches_its_targets``, which bounds it by 1 mm): median
0.06 mm, p95 0.17 mm, max 0.21 mm; peak |action| about 0.25, so the torque limit never binds. A target
outside the reachable annulus [_R_MIN ≈ 0.018 m, LINK0 + LINK1 = 0.21 m] is reached at its nearest
reachable point, so its reach error is its distance to the annulus.

Cost: one control step is 2 RK4 substeps, i.e. 8 evaluations of the model, plus one ``mj_inverse``;
a 50-step :func:`track` takes about 1.4x the time of 50 bare ``mj_step`` calls (the loop avoids numpy
calls per step because each costs more than the arithmetic).
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass

import mujoco
import numpy as np

from nudge.domains.base import MUJOCO
from nudge.domains.reacher.spec import DT, EPISODE_STEPS, JOINT1_RANGE, LAYOUT, LINK0, LINK1, TARGET_RADIUS

TIMESTEP = 0.01
"""MuJoCo timestep (s), RK4."""
FRAME_SKIP = 2
"""Substeps per control step; TIMESTEP x FRAME_SKIP = DT."""
GEAR = 200.0
"""Motor gear: N·m of joint torque per unit of action."""
MIN_TARGET_RADIUS = 0.05
"""sample_target rejects targets closer than this to the base (m): there the elbow nears its ±3 rad limit
(the fingertip cannot come closer than about 0.018 m) and tiny fingertip moves need large joint moves."""
REACH_STEPS = 30
"""Control steps the expert's minimum-jerk reference takes to reach the IK solution (0.6 s of 1 s)."""
OMEGA = 25.0
"""Natural frequency (rad/s) of the tracker's critically damped error dynamics."""
KP = OMEGA ** 2
"""Tracker position gain (1/s²)."""
KD = 2.0 * OMEGA
"""Tracker velocity gain (1/s)."""

_JOINTS = ("joint0", "joint1")
_MOTORS = ("motor0", "motor1")

assert abs(TIMESTEP * FRAME_SKIP - DT) < 1e-12, "timestep x frame_skip must equal the layout's dt"

# Gymnasium Reacher-v5 reacher.xml. Two changes, neither changes the physics: the motors are named so they
# can be looked up, and collision detection is off (every geom has contype 0, so no contact can ever form;
# skipping the collision pass saves ~20% of a step; a test checks the result is bit-identical).
MJCF = f"""
<mujoco model="reacher">
  <compiler angle="radian" inertiafromgeom="true"/>
  <default>
    <joint armature="1" damping="1" limited="true"/>
    <geom contype="0" friction="1 0.1 0.1" rgba="0.7 0.7 0 1"/>
  </default>
  <option gravity="0 0 -9.81" integrator="RK4" timestep="{TIMESTEP}">
    <flag contact="disable"/>
  </option>
  <worldbody>
    <geom conaffinity="0" contype="0" name="ground" pos="0 0 0" rgba="0.9 0.9 0.9 1" size="1 1 10" type="plane"/>
    <geom conaffinity="0" fromto="-.3 -.3 .01 .3 -.3 .01" name="sideS" rgba="0.9 0.4 0.6 1" size=".02" type="capsule"/>
    <geom conaffinity="0" fromto=" .3 -.3 .01 .3  .3 .01" name="sideE" rgba="0.9 0.4 0.6 1" size=".02" type="capsule"/>
    <geom conaffinity="0" fromto="-.3  .3 .01 .3  .3 .01" name="sideN" rgba="0.9 0.4 0.6 1" size=".02" type="capsule"/>
    <geom conaffinity="0" fromto="-.3 -.3 .01 -.3 .3 .01" name="sideW" rgba="0.9 0.4 0.6 1" size=".02" type="capsule"/>
    <geom conaffinity="0" contype="0" fromto="0 0 0 0 0 0.02" name="root" rgba="0.9 0.4 0.6 1" size=".011" type="cylinder"/>
    <body name="body0" pos="0 0 .01">
      <geom fromto="0 0 0 {LINK0} 0 0" name="link0" rgba="0.0 0.4 0.6 1" size=".01" type="capsule"/>
      <joint axis="0 0 1" limited="false" name="joint0" pos="0 0 0" type="hinge"/>
      <body name="body1" pos="{LINK0} 0 0">
        <joint axis="0 0 1" limited="true" name="joint1" pos="0 0 0" range="-{JOINT1_RANGE} {JOINT1_RANGE}" type="hinge"/>
        <geom fromto="0 0 0 0.1 0 0" name="link1" rgba="0.0 0.4 0.6 1" size=".01" type="capsule"/>
        <body name="fingertip" pos="{LINK1} 0 0">
          <geom contype="0" name="fingertip" pos="0 0 0" rgba="0.0 0.8 0.6 1" size=".01" type="sphere"/>
        </body>
      </body>
    </body>
    <body name="target" pos=".1 -.1 .01">
      <joint armature="0" axis="1 0 0" damping="0" limited="true" name="target_x" pos="0 0 0" range="-.27 .27" ref=".1" stiffness="0" type="slide"/>
      <joint armature="0" axis="0 1 0" damping="0" limited="true" name="target_y" pos="0 0 0" range="-.27 .27" ref="-.1" stiffness="0" type="slide"/>
      <geom conaffinity="0" contype="0" name="target" pos="0 0 0" rgba="0.9 0.2 0.2 1" size=".009" type="sphere"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="motor0" ctrllimited="true" ctrlrange="-1.0 1.0" gear="{GEAR}" joint="joint0"/>
    <motor name="motor1" ctrllimited="true" ctrlrange="-1.0 1.0" gear="{GEAR}" joint="joint1"/>
  </actuator>
</mujoco>
"""

_MODEL: mujoco.MjModel | None = None
_MODEL_LOCK = threading.Lock()


def load_model() -> mujoco.MjModel:
    """The compiled Reacher-v5 model, compiled once per process (MjModel is read-only when simulating, so
    threads may share it; each needs its own :class:`ReacherSim`)."""
    global _MODEL
    with _MODEL_LOCK:
        if _MODEL is None:
            _MODEL = mujoco.MjModel.from_xml_string(MJCF)
    return _MODEL


def _contiguous(addresses: list[int], what: str) -> slice:
    """The arm's two joints sit next to each other in qpos/qvel/ctrl; a slice reads them without a copy."""
    if addresses != list(range(addresses[0], addresses[0] + len(addresses))):
        raise AssertionError(f"{what} addresses {addresses} are not contiguous")
    return slice(addresses[0], addresses[0] + len(addresses))


@dataclass
class Episode:
    states: np.ndarray
    # (51, 4) float32 in layout order, s_0..s_50
    actions: np.ndarray
    # (50, 2) float32 Reacher-v5 actions in [-1, 1]
    final_fingertip: np.ndarray
    # (2,) metres, from MuJoCo after the last step
    reach_error: float
    # metres from the final fingertip to the target


@dataclass
class Tracking:
    states: np.ndarray
    # (51, 4) float32 states actually reached, layout order
    actions: np.ndarray
    # (50, 2) float32 Reacher-v5 actions applied
    rmse: float
    # RMSE between desired and reached joint angles over all 51 states (rad)
    final_fingertip: np.ndarray
    # (2,) metres, MuJoCo's kinematics at the last state
    executed_by: str
    # MUJOCO where MuJoCo stepped it (track), IDENTIFIED_DYNAMICS where a loop over the dynamics identified
    # from the model did (nudge.domains.base's names)


class ReacherSim:
    """One MjData over a shared compiled MjModel. Not thread-safe: use one per thread."""

    def __init__(self, model: mujoco.MjModel | None = None):
        self.model = load_model() if model is None else model
        self.data = mujoco.MjData(self.model)
        m = self.model
        joints = [m.joint(n) for n in _JOINTS]
        self._q = _contiguous([int(j.qposadr[0]) for j in joints], "arm qpos")
        self._v = _contiguous([int(j.dofadr[0]) for j in joints], "arm qvel")
        self._ctrl = _contiguous([m.actuator(n).id for n in _MOTORS], "motor ctrl")
        self._target_q = _contiguous([int(m.joint(n).qposadr[0]) for n in ("target_x", "target_y")], "target qpos")
        self._fingertip = m.body("fingertip").id
        self._gear = np.array([m.actuator(n).gear[0] for n in _MOTORS])
        self._ctrl_low = np.array([m.actuator(n).ctrlrange[0] for n in _MOTORS])
        self._ctrl_high = np.array([m.actuator(n).ctrlrange[1] for n in _MOTORS])
        self._theta = [LAYOUT.column("theta1"), LAYOUT.column("theta2")]
        self._theta_dot = [LAYOUT.column("theta1_dot"), LAYOUT.column("theta2_dot")]
        # state columns as slices into one row: [theta1, theta2 | theta1_dot, theta2_dot]
        self._sq = _contiguous(self._theta, "layout angle columns")
        self._sv = _contiguous(self._theta_dot, "layout velocity columns")

    def reset(self, theta, theta_dot, target=None) -> None:
        """Set joint angles (2,), velocities (2,) and the target (2,) metres (default: the origin)."""
        d = self.data
        mujoco.mj_resetData(self.model, d)
        d.qpos[self._q] = theta
        d.qvel[self._v] = theta_dot
        d.qpos[self._target_q] = (0.0, 0.0) if target is None else target
        mujoco.mj_kinematics(self.model, d)

    def state(self) -> np.ndarray:
        """(4,) float64 in layout order."""
        s = np.empty(LAYOUT.state_dim)
        s[self._sq] = self.data.qpos[self._q]
        s[self._sv] = self.data.qvel[self._v]
        return s

    def fingertip(self) -> np.ndarray:
        """(2,) fingertip x, y in metres, MuJoCo's body position at the current qpos."""
        # after an RK4 step the kinematics held in data belong to the last intermediate stage
        mujoco.mj_kinematics(self.model, self.data)
        return self.data.xpos[self._fingertip, :2].copy()

    def fingertip_at(self, theta) -> np.ndarray:
        """(2,) MuJoCo's fingertip x, y (m) at joint angles ``theta`` (2,), as :meth:`fingertip` reads it
        after a tracking that ended there (trackers that integrate without MuJoCo ask it this way)."""
        self.data.qpos[self._q] = theta
        return self.fingertip()

    def step(self, action) -> None:
        """Hold ``action`` (2,), clipped to the control range, for FRAME_SKIP substeps (as Reacher-v5)."""
        np.clip(action, self._ctrl_low, self._ctrl_high, out=self.data.ctrl[self._ctrl])
        mujoco.mj_step(self.model, self.data, FRAME_SKIP)


_local = threading.local()


def thread_sim() -> ReacherSim:
    """This thread's :class:`ReacherSim` (one MjData per thread over the shared model)."""
    sim = getattr(_local, "sim", None)
    if sim is None:
        sim = _local.sim = ReacherSim()
    return sim


def initial_state(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Reacher-v5's reset: joint angles U(-0.1, 0.1) rad, velocities U(-0.005, 0.005) rad/s."""
    return rng.uniform(-0.1, 0.1, size=2), rng.uniform(-0.005, 0.005, size=2)


def sample_target(rng: np.random.Generator) -> np.ndarray:
    """A target uniform in the disk of TARGET_RADIUS, rejecting the inner disk of MIN_TARGET_RADIUS."""
    while True:
        p = rng.uniform(-TARGET_RADIUS, TARGET_RADIUS, size=2)
        if MIN_TARGET_RADIUS ** 2 <= p @ p <= TARGET_RADIUS ** 2:
            return p


_R_MIN = float(np.sqrt(LINK0 ** 2 + LINK1 ** 2 + 2 * LINK0 * LINK1 * np.cos(JOINT1_RANGE)))
"""Closest the fingertip comes to the base with |theta2| <= JOINT1_RANGE (m)."""
_R_MAX = LINK0 + LINK1


def inverse_kinematics(target, near) -> np.ndarray:
    """(theta1, theta2) putting the fingertip at ``target`` (2,) m, the solution closest to ``near`` (2,).

    Of the two elbow solutions, and of theta1's 2π-periodic copies (joint0 is unlimited), the closest to
    ``near`` wins. Targets outside the reachable annulus [_R_MIN, LINK0 + LINK1] are pulled radially onto
    it, so the fingertip goes as close as the arm allows.
    """
    # Python floats and math: called per point of a path by the data generators, where numpy's per-call
    # overhead on scalars was most of its time
    x, y = float(target[0]), float(target[1])
    n0, n1 = float(near[0]), float(near[1])
    r = min(max(math.hypot(x, y), _R_MIN), _R_MAX)
    c2 = min(max((r * r - LINK0 ** 2 - LINK1 ** 2) / (2 * LINK0 * LINK1), -1.0), 1.0)
    bearing = math.atan2(y, x)
    best, best_d = None, math.inf
    for t2 in (math.acos(c2), -math.acos(c2)):
        t1 = bearing - math.atan2(LINK1 * math.sin(t2), LINK0 + LINK1 * math.cos(t2))
        t1 = n0 + (t1 - n0 + math.pi) % (2 * math.pi) - math.pi
        d = (t1 - n0) ** 2 + (t2 - n1) ** 2
        if d < best_d:
            best, best_d = (t1, t2), d
    return np.array(best)


def minimum_jerk(q0, v0, q1, steps: int = REACH_STEPS) -> np.ndarray:
    """(51, 4) reference: quintic from (q0, v0, 0 acceleration) to (q1, 0, 0) over ``steps`` control steps,
    then holding q1. Columns in layout order. ``steps`` beyond the episode cut the quintic at step 50, the
    arm still moving."""
    q0, v0, q1 = (np.asarray(a, np.float64) for a in (q0, v0, q1))
    T = steps * DT
    t = np.minimum(np.arange(EPISODE_STEPS + 1) * DT, T)[:, None]  # (51, 1)
    # q(t) = q0 + v0 t + c3 t³ + c4 t⁴ + c5 t⁵ with q(T) = q1, q'(T) = q''(T) = 0
    d = q1 - q0 - v0 * T
    c3 = (10 * d - 4 * v0 * T) / T ** 3
    c4 = (-15 * d + 7 * v0 * T) / T ** 4
    c5 = (6 * d - 3 * v0 * T) / T ** 5
    out = np.empty(LAYOUT.shape)
    out[:, [LAYOUT.column("theta1"), LAYOUT.column("theta2")]] = \
        q0 + v0 * t + c3 * t ** 3 + c4 * t ** 4 + c5 * t ** 5
    out[:, [LAYOUT.column("theta1_dot"), LAYOUT.column("theta2_dot")]] = \
        v0 + 3 * c3 * t ** 2 + 4 * c4 * t ** 3 + 5 * c5 * t ** 4
    return out


def desired_array(desired) -> np.ndarray:
    """``desired`` as the (51, 4) float64 array every tracker starts from; ValueError for another shape."""
    desired = np.asarray(desired, np.float64)
    if desired.shape != LAYOUT.shape:
        raise ValueError(f"desired has shape {desired.shape}; expected {LAYOUT.shape}")
    return desired


def feed_forward(q_d: np.ndarray, v_d: np.ndarray) -> np.ndarray:
    """(..., T-1, 2) ``base``: step t's commanded acceleration is a = base[t] - KP q - KD v (feed-forward plus
    PD), and base holds the part that depends only on the desired angles and velocities q_d, v_d (..., T, 2)."""
    # v_d[1:] - v_d[:-1] is np.diff(v_d, axis=-2) without its Python-level wrapper (one call per tracking)
    return (v_d[..., 1:, :] - v_d[..., :-1, :]) / DT + KP * q_d[..., :-1, :] + KD * v_d[..., :-1, :]


def track(sim: ReacherSim, desired, action_noise=None) -> Tracking:
    """Start at desired[0] and follow ``desired`` (51, 4) with the torque-limited computed-torque
    controller described in the module docstring. ``action_noise`` (50, 2), when given, is added to each
    step's action before the control range clips it: a noisy or perturbed executor of the same plan."""
    desired = desired_array(desired)
    steps = LAYOUT.length - 1
    noise = ([(0.0, 0.0)] * steps if action_noise is None
             else np.asarray(action_noise, np.float64).reshape(steps, 2).tolist())
    m, d = sim.model, sim.data
    qs, vs = sim._sq, sim._sv
    q_d, v_d = desired[:, qs], desired[:, vs]  # (51, 2) each
    # The loop runs on Python floats and writes into MjData views: a numpy call per step costs more than
    # the arithmetic.
    base = feed_forward(q_d, v_d).tolist()  # (50, 2)
    sim.reset(desired[0, qs], desired[0, vs], None)
    qpos, qvel, qacc, ctrl = d.qpos[sim._q], d.qvel[sim._v], d.qacc[sim._v], d.ctrl[sim._ctrl]
    frc = d.qfrc_inverse[sim._v]
    g0, g1 = (1.0 / sim._gear).tolist()
    d.qacc[:] = 0.0  # the target's slide joints: no force wanted
    angles, rates, raw = [], [], []
    for (b0, b1), (n0, n1) in zip(base, noise):
        q0, q1 = qpos.tolist()
        v0, v1 = qvel.tolist()
        angles.append((q0, q1))
        rates.append((v0, v1))
        qacc[0] = b0 - KP * q0 - KD * v0
        qacc[1] = b1 - KP * q1 - KD * v1
        mujoco.mj_inverse(m, d)  # joint torques that produce qacc at this state
        f0, f1 = frc.tolist()
        u = (f0 * g0 + n0, f1 * g1 + n1)
        ctrl[:] = u  # MuJoCo clamps ctrl to ctrlrange (ctrllimited), exactly as Reacher-v5 does
        raw.append(u)
        mujoco.mj_step(m, d, FRAME_SKIP)
    angles.append(tuple(qpos.tolist()))
    rates.append(tuple(qvel.tolist()))
    states = np.empty(LAYOUT.shape, np.float32)
    states[:, qs], states[:, vs] = angles, rates
    actions = np.clip(np.array(raw), sim._ctrl_low, sim._ctrl_high).astype(np.float32)  # what was applied
    err = np.asarray(angles) - q_d
    return Tracking(states, actions, float(np.sqrt(np.mean(err ** 2))), sim.fingertip(), MUJOCO)


def expert(sim: ReacherSim, theta0, theta_dot0, target) -> Episode:
    """Reach ``target`` (2,) m from (theta0, theta_dot0): a minimum-jerk joint reference to its IK
    solution, tracked in MuJoCo. Deterministic given its inputs."""
    theta0 = np.asarray(theta0, np.float64)
    goal = inverse_kinematics(target, near=theta0)
    tr = track(sim, minimum_jerk(theta0, theta_dot0, goal))
    sim.data.qpos[sim._target_q] = target  # the target does not move the arm; record it like Reacher-v5
    return Episode(tr.states, tr.actions, tr.final_fingertip,
                   float(np.linalg.norm(tr.final_fingertip - np.asarray(target, np.float64))))
