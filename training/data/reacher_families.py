"""The reacher's behaviour families: seven kinds of controller, each with parameters drawn per group.

A recorded behaviour is what some controller did from some start towards some target. Callers send
behaviour from their own controllers, so the data holds many: each start group draws one family and its
parameters (and, for ``moving_start``, its prelude), then runs that same controller from the same start to
the centre target and to its 8 STEP-moved neighbours. Pairs inside a group therefore differ only in where
the controller was sent; their labels come from the realized final fingertips (see
:mod:`training.data.pairs`), so a controller that falls short still gets the label of what it did.

Centre targets cover the whole disk the fingertip can reach, down to the base (:func:`workspace_target`),
where Reacher-v5's own draw (``sample_target``, the paper expert's) skips the inner 5 cm. Four more
families, shaped paths (through a waypoint, corrected mid-reach, the long way round, slewing without
settling), are in :mod:`training.data.reacher_coverage`.

Every family starts from Reacher-v5's reset distribution (:func:`nudge.domains.reacher.sim.initial_state`);
``moving_start`` then runs a random prelude first, so its s_0 is that reset state after a few steps of
random torque, arm in motion. Joint references are tracked by the computed-torque tracker of
:func:`nudge.domains.reacher.sim.track` unless a family says otherwise, through its C loop over the dynamics
identified from MuJoCo (:func:`nudge.domains.reacher.single.track`: the same states to rounding, MuJoCo
stepping near the elbow's limit and under action noise), which takes a small fraction of MuJoCo's time.

============  =============================================================================================
family        how it works (parameters drawn per group)
============  =============================================================================================
minjerk       the original expert: a quintic joint reference to the IK goal, held after ``duration`` steps,
              duration ~ U{8..50}; the elbow branch nearest the start or, half of the time, the other one
late          the same reference, but slower than the episode: duration ~ U{55..100}, so the arm is still
              moving at step 50 and stops short of the target; either elbow branch
pd            no reference: joint-space PD on the IK goal, u = clip(kp (q* - q) - kd q', ±1), kp ~ U(1, 6)
              per rad, kd ~ U(0.03, 0.4) per rad/s; saturates the controls on the way and, lightly damped,
              overshoots
cartesian     the fingertip moves on the straight line to the target (quintic time scaling, duration
              ~ U{15..45}); the joint reference is the IK of each point, continued from the last
noisy         a quintic reference (duration ~ U{15..45}) executed with per-step action noise (OU process,
              sigma ~ U(0.03, 0.2)) plus one 2-step kick of U(0.4, 1) at a random step: the same noise for
              the whole group
overshoot     an underdamped second-order joint reference: damping ratio ~ U(0.1, 0.45), natural frequency
              ~ U(5, 14) rad/s; it overshoots and often still rings at step 50
moving_start  s_0 is the reset state after a prelude of U{2..5} steps of a constant random action in
              ±0.2 (velocities up to a few rad/s); then a quintic reference from that moving state,
              duration ~ U{20..45}
============  =============================================================================================

Reach error (final fingertip to target, metres) per family over 90 random groups of 9 episodes is printed
by ``python -m training families``; the figures at the time of writing are in ``docs/results.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from nudge.domains import REACHER
from nudge.domains.reacher.sim import ReacherSim, initial_state, inverse_kinematics, minimum_jerk, sample_target
from nudge.domains.reacher.single import track
from nudge.domains.reacher.spec import DT, EPISODE_STEPS, LINK0, LINK1

L = REACHER.layout
_Q = [L.column("theta1"), L.column("theta2")]
_V = [L.column("theta1_dot"), L.column("theta2_dot")]
ELBOW_LIMIT = 2.95
"""Largest |theta2| a reference may ask for (rad): inside joint1's ±3 range, so a tracked overshoot stays
within the layout's accepted ±3.1."""


@dataclass(frozen=True)
class Start:
    """Where a group's episodes begin, and the controller they all run."""
    # joint angles of s_0 (2,)
    theta: np.ndarray
    # joint velocities of s_0 (2,)
    theta_dot: np.ndarray
    # the drawn parameters of the group's controller
    params: dict


@dataclass(frozen=True)
class Family:
    # the family's name, as TrainConfig.behaviours and the reports spell it
    name: str
    # rng, sim -> the group's Start (draws the start state and the controller's parameters)
    draw: Callable[[np.random.Generator, ReacherSim], Start]
    # sim, start, target -> (51, 4) float32 states of one episode
    run: Callable[[ReacherSim, Start, np.ndarray], np.ndarray]
    # rng -> the group's centre target (2,) m; its 8 neighbours are STEP away from it
    centre: Callable[[np.random.Generator], np.ndarray] = sample_target


# --- shared pieces ------------------------------------------------------------------------------------

NEAR_BASE = 0.05
"""Radius (m) of the inner disk that Reacher-v5's own targets rarely fall in (6% of its disk) and
``sample_target`` skips; the workspace draw puts a fixed share of centres there."""
NEAR_BASE_SHARE = 0.15
"""Share of centre targets drawn in the inner disk (beside the 6% the whole disk holds)."""


def workspace_target(rng: np.random.Generator) -> np.ndarray:
    """A centre target anywhere the fingertip can be: uniform over the disk of LINK0 + LINK1, and with
    probability NEAR_BASE_SHARE uniform over the inner disk of NEAR_BASE (down to the base: inside the fold
    radius, 1.8 cm, the arm ends at its nearest point)."""
    radius = NEAR_BASE if rng.random() < NEAR_BASE_SHARE else LINK0 + LINK1
    r = radius * math.sqrt(rng.random())  # uniform over the disk's area
    a = rng.uniform(-math.pi, math.pi)
    return np.array([r * math.cos(a), r * math.sin(a)])


def _reset_start(rng: np.random.Generator, **params) -> Start:
    theta, theta_dot = initial_state(rng)
    return Start(theta, theta_dot, params)


def other_elbow(q: np.ndarray, near: np.ndarray) -> np.ndarray:
    """The other IK solution of the fingertip position of ``q`` (mirror elbow), theta1 wrapped near ``near``."""
    t1 = q[0] + 2 * math.atan2(LINK1 * math.sin(q[1]), LINK0 + LINK1 * math.cos(q[1]))
    t1 = near[0] + (t1 - near[0] + math.pi) % (2 * math.pi) - math.pi
    return np.array([t1, -q[1]])


def _goal(start: Start, target: np.ndarray) -> np.ndarray:
    goal = inverse_kinematics(target, near=start.theta)
    if start.params.get("far_elbow"):
        goal = other_elbow(goal, start.theta)
    goal[1] = float(np.clip(goal[1], -ELBOW_LIMIT, ELBOW_LIMIT))
    return goal


def _cartesian_reference(start, points: np.ndarray) -> np.ndarray:
    """(51, 2) fingertip points -> (51, 4) joint reference: the IK of each, continued from the last (no elbow
    flips on the way), rates by differences, s_0 the start's."""
    ref = np.empty(L.shape)
    q = np.asarray(start.theta, np.float64)
    for t, p in enumerate(points):
        q = inverse_kinematics(p, near=q)
        q[1] = min(max(float(q[1]), -ELBOW_LIMIT), ELBOW_LIMIT)
        ref[t, _Q] = q
    ref[:, _V] = np.gradient(ref[:, _Q], DT, axis=0)
    ref[0, _V] = start.theta_dot
    return ref


def _track(sim: ReacherSim, reference: np.ndarray, noise: np.ndarray | None = None) -> np.ndarray:
    return track(sim, reference, action_noise=noise).states


# --- the families -------------------------------------------------------------------------------------

def _draw_minjerk(rng, sim):
    return _reset_start(rng, duration=int(rng.integers(8, 51)), far_elbow=bool(rng.random() < 0.5))


def _draw_late(rng, sim):
    return _reset_start(rng, duration=int(rng.integers(55, 101)), far_elbow=bool(rng.random() < 0.5))


def _run_quintic(sim, start, target):
    return _track(sim, minimum_jerk(start.theta, start.theta_dot, _goal(start, target), start.params["duration"]))


def _draw_pd(rng, sim):
    return _reset_start(rng, kp=float(rng.uniform(1.0, 6.0)), kd=float(rng.uniform(0.03, 0.4)))


def _run_pd(sim, start, target):
    goal = _goal(start, target)
    kp, kd = start.params["kp"], start.params["kd"]
    sim.reset(start.theta, start.theta_dot)
    states = [sim.state()]
    for _ in range(EPISODE_STEPS):
        s = states[-1]
        sim.step(np.clip(kp * (goal - s[_Q]) - kd * s[_V], -1.0, 1.0))
        states.append(sim.state())
    return np.asarray(states, np.float32)


def _draw_cartesian(rng, sim):
    return _reset_start(rng, duration=int(rng.integers(15, 46)))


def _run_cartesian(sim, start, target):
    from nudge.domains.reacher.spec import fingertip

    duration = start.params["duration"]
    tip0 = fingertip(*start.theta)
    s = np.minimum(np.arange(EPISODE_STEPS + 1) / duration, 1.0)
    s = 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5  # quintic time scaling, 0 -> 1
    return _track(sim, _cartesian_reference(start, tip0 + s[:, None] * (np.asarray(target) - tip0)))


def _draw_noisy(rng, sim):
    sigma = float(rng.uniform(0.03, 0.2))
    noise = np.zeros((EPISODE_STEPS, 2))
    x = np.zeros(2)
    for t in range(EPISODE_STEPS):  # OU process, correlation time ~ 5 steps
        x = 0.8 * x + sigma * math.sqrt(1 - 0.8 ** 2) * rng.standard_normal(2)
        noise[t] = x
    kick = int(rng.integers(5, 41))
    noise[kick:kick + 2] += rng.uniform(0.4, 1.0) * rng.choice([-1.0, 1.0], size=2)
    return _reset_start(rng, duration=int(rng.integers(15, 46)), sigma=sigma, kick=kick, noise=noise)


def _run_noisy(sim, start, target):
    ref = minimum_jerk(start.theta, start.theta_dot, _goal(start, target), start.params["duration"])
    return _track(sim, ref, start.params["noise"])


def _draw_overshoot(rng, sim):
    return _reset_start(rng, zeta=float(rng.uniform(0.1, 0.45)), omega=float(rng.uniform(5.0, 14.0)))


def _run_overshoot(sim, start, target):
    goal = _goal(start, target)
    zeta, omega = start.params["zeta"], start.params["omega"]
    a, wd = zeta * omega, omega * math.sqrt(1 - zeta ** 2)
    t = (np.arange(EPISODE_STEPS + 1) * DT)[:, None]  # (51, 1)
    # the damped response from the start's angles AND velocities: q = goal + e^{-at} (A cos wd t + B sin wd t)
    A = np.asarray(start.theta) - goal  # (2,)
    B = (np.asarray(start.theta_dot) + a * A) / wd
    decay, c, s = np.exp(-a * t), np.cos(wd * t), np.sin(wd * t)
    ref = np.empty(L.shape)
    ref[:, _Q] = goal + decay * (A * c + B * s)
    ref[:, 1] = np.clip(ref[:, 1], -ELBOW_LIMIT, ELBOW_LIMIT)
    ref[:, _V] = decay * ((wd * B - a * A) * c - (a * B + wd * A) * s)
    return _track(sim, ref)


def _draw_moving(rng, sim):
    theta, theta_dot = initial_state(rng)
    sim.reset(theta, theta_dot)
    action = rng.uniform(-0.2, 0.2, size=2)
    for _ in range(int(rng.integers(2, 6))):
        sim.step(action)
    s = sim.state()
    return Start(s[_Q], s[_V], {"duration": int(rng.integers(20, 46))})


def _draw_expert(rng, sim):
    return _reset_start(rng, duration=30, far_elbow=False)


FAMILIES: dict[str, Family] = {f.name: f for f in (
    Family("minjerk", _draw_minjerk, _run_quintic, workspace_target),
    Family("late", _draw_late, _run_quintic, workspace_target),
    Family("pd", _draw_pd, _run_pd, workspace_target),
    Family("cartesian", _draw_cartesian, _run_cartesian, workspace_target),
    Family("noisy", _draw_noisy, _run_noisy, workspace_target),
    Family("overshoot", _draw_overshoot, _run_overshoot, workspace_target),
    Family("moving_start", _draw_moving, _run_quintic, workspace_target),
)}
"""Every family of the diverse data, in report order."""
EXPERT = Family("expert", _draw_expert, _run_quintic)
"""The original fixed expert (``nudge.domains.reacher.sim.expert``: a 30-step quintic to the nearest IK solution): the
paper protocol's only behaviour, and a member of ``minjerk``."""
