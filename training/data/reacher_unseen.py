"""Reacher behaviour for evaluation only: eleven families unlike the training families.

Callers send behaviour from controllers we never saw, and ask about the corners of the arm's workspace.
These families are such behaviour; they are never among ``training.data.reacher.KNOWN``, so no config can
train on them (``TrainConfig`` rejects their names), and no training run is tuned on them. Each runs in the
Reacher-v5 MuJoCo model (:class:`nudge.domains.reacher.sim.ReacherSim`, Gymnasium's ``reacher.xml``, the
same steps as ``gymnasium.make("Reacher-v5")``) and is grouped as the training data is: one start and one
controller per group, sent to a centre target and its 8 STEP neighbours, labels from the realized final
fingertips (:func:`unseen_pairs`).

===============  ==========================================================================================
family           how it works (parameters drawn per group)
===============  ==========================================================================================
near_base        a quintic reference (duration U{15..45}) to a centre target under 5 cm from the base
                 (uniform in that disk; inside the fold radius 1.8 cm the arm ends at its nearest point)
random_search    a linear policy on (J^T (target - fingertip), joint rates), its gains found by random search on
                 Reacher-v5's reward (-distance - control²), a little perturbed per group: it ends mm to cm
                 off its target (median ~5 mm), often still moving
waypoint         a joint path through the IK of a random waypoint at step U{12..25}, passing it at speed
                 (piecewise quintic, velocity continuous), on to the goal by step U{35..48}
correction       heads for a wrong point 4-8 cm from the target, then at step U{10..22} re-plans from its
                 moving state to the target (quintic, U{18..28} steps)
long_way         the shoulder goes the long way round: the goal's theta1 shifted by 2π against the short way,
                 so the final theta1 lies beyond ±π; quintic over U{38..50} steps
bang_bang        per joint, full-torque (U(0.15, 0.4) of the control range) bang-bang on the switching curve,
                 then PD once within 0.03 rad and 0.5 rad/s
stop_and_go      a quintic to U(0.3, 0.7) of the joint move, a stop of U{4..12} steps, a quintic to the goal
wobbly           a quintic reference plus a sinusoid (0.03-0.12 rad, 2-5 Hz) on both joints, under a
                 half-sine envelope so it ends at the goal
near_extension   a quintic reference to a centre target at 18-20.5 cm (the arm almost straight)
unsettled        a first-order joint reference, time constant U(0.5, 1.5) s: still moving at step 50 and
                 short of its target
resolved_rate    resolved-rate fingertip control (damped least-squares Jacobian inverse, speed capped at
                 U(0.15, 0.35) m/s), a joint-velocity loop; no joint reference, no inverse kinematics
===============  ==========================================================================================
"""

from __future__ import annotations

import functools
import math

import numpy as np

from nudge.domains import REACHER, get_domain
from nudge.domains.reacher.sim import ReacherSim, inverse_kinematics, minimum_jerk, track
from nudge.domains.reacher.spec import DT, EPISODE_STEPS, LINK0, LINK1, fingertip
from training.data.pairs import Pairs, label_pairs
from training.data.reacher_families import ELBOW_LIMIT, Family, Start, _goal, _reset_start

L = REACHER.layout
_Q = [L.column("theta1"), L.column("theta2")]
_V = [L.column("theta1_dot"), L.column("theta2_dot")]
NEAR_BASE = 0.05
"""near_base's centre targets lie within this distance of the base (m)."""
NEAR_EXTENSION = (0.18, 0.205)
"""near_extension's centre targets lie at these distances from the base (m); full extension is 0.21."""
GEAR = 200.0
"""Reacher-v5's motor gear (N·m per unit of action)."""


def _disk(r_low: float, r_high: float):
    def centre(rng: np.random.Generator) -> np.ndarray:
        r = math.sqrt(rng.uniform(r_low ** 2, r_high ** 2))  # uniform over the ring's area
        a = rng.uniform(-math.pi, math.pi)
        return np.array([r * math.cos(a), r * math.sin(a)])
    return centre


def quintic(q0, v0, q1, v1, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """(steps + 1, 2) angles and rates from (q0, v0) to (q1, v1), zero acceleration at both ends."""
    q0, v0, q1, v1 = (np.asarray(a, np.float64) for a in (q0, v0, q1, v1))
    T = steps * DT
    t = (np.arange(steps + 1) * DT)[:, None]
    d = q1 - q0 - v0 * T
    dv = (v1 - v0) * T
    c3 = (10 * d - 4 * dv) / T ** 3
    c4 = (-15 * d + 7 * dv) / T ** 4
    c5 = (6 * d - 3 * dv) / T ** 5
    q = q0 + v0 * t + c3 * t ** 3 + c4 * t ** 4 + c5 * t ** 5
    v = v0 + 3 * c3 * t ** 2 + 4 * c4 * t ** 3 + 5 * c5 * t ** 4
    return q, v


def _reference(pieces: list[tuple[np.ndarray, np.ndarray]]) -> np.ndarray:
    """Joined pieces (each starting where the last ended), held at the last state up to step 50 -> (51, 4)."""
    q = np.concatenate([pieces[0][0]] + [p[0][1:] for p in pieces[1:]])
    v = np.concatenate([pieces[0][1]] + [p[1][1:] for p in pieces[1:]])
    ref = np.empty(L.shape)
    n = min(len(q), L.length)
    ref[:n, _Q], ref[:n, _V] = q[:n], v[:n]
    ref[n:, _Q], ref[n:, _V] = q[n - 1], 0.0
    return ref


def _clip_elbow(ref: np.ndarray) -> np.ndarray:
    ref[:, _Q[1]] = np.clip(ref[:, _Q[1]], -ELBOW_LIMIT, ELBOW_LIMIT)
    return ref


def _closed_loop(sim: ReacherSim, start: Start, policy) -> np.ndarray:
    """Run ``policy(state) -> action`` for an episode from ``start`` -> (51, 4) float32 states."""
    sim.reset(start.theta, start.theta_dot)
    states = [sim.state()]
    for _ in range(EPISODE_STEPS):
        sim.step(policy(states[-1]))
        states.append(sim.state())
    return np.asarray(states, np.float32)


# --- quintic families at the workspace's edges --------------------------------------------------------

def _draw_quintic(rng, sim):
    return _reset_start(rng, duration=int(rng.integers(15, 46)))


def _run_quintic(sim, start, target):
    return track(sim, minimum_jerk(start.theta, start.theta_dot, _goal(start, target),
                                   start.params["duration"])).states


# --- random search on the env reward ------------------------------------------------------------------

def _features(state: np.ndarray, target: np.ndarray) -> np.ndarray:
    """J^T (target - fingertip) (the joint torques a spring on the fingertip would apply, per metre) and the
    joint rates: a linear policy on these can reach, where one on the bare error cannot."""
    t1, t2 = float(state[_Q[0]]), float(state[_Q[1]])
    s1, s12, c1, c12 = math.sin(t1), math.sin(t1 + t2), math.cos(t1), math.cos(t1 + t2)
    ex = target[0] - (LINK0 * c1 + LINK1 * c12)
    ey = target[1] - (LINK0 * s1 + LINK1 * s12)
    # scaled so that each feature is of order 1 in a reach: J^T e ~ 0.02 m², rates ~ 10 rad/s
    return np.array([100 * ((-LINK0 * s1 - LINK1 * s12) * ex + (LINK0 * c1 + LINK1 * c12) * ey),
                     100 * (-LINK1 * s12 * ex + LINK1 * c12 * ey), 0.1 * float(state[_V[0]]),
                     0.1 * float(state[_V[1]])])


POLICY_LIMIT = 0.3
"""The linear policy's actions are clipped to this share of the control range: at full torque it slams the
elbow past what any Reacher-v5 episode reaches."""


def _policy_action(W: np.ndarray, state: np.ndarray, target: np.ndarray) -> np.ndarray:
    return np.clip(W @ _features(state, target), -POLICY_LIMIT, POLICY_LIMIT)


def _reward_return(sim: ReacherSim, W: np.ndarray, starts, targets) -> float:
    """Reacher-v5's return (reward = -|fingertip - target| - |action|²) summed over the episodes."""
    total = 0.0
    for (theta, theta_dot), target in zip(starts, targets):
        sim.reset(theta, theta_dot)
        s = sim.state()
        for _ in range(EPISODE_STEPS):
            a = _policy_action(W, s, target)
            sim.step(a)
            s = sim.state()
            total -= float(np.linalg.norm(fingertip(s[_Q[0]], s[_Q[1]]) - target)) + float(a @ a)
    return total


@functools.lru_cache(maxsize=1)
def random_search_policy(iterations: int = 12, directions: int = 4, noise: float = 0.5, lr: float = 0.1
                         ) -> np.ndarray:
    """(2, 4) gains of a linear policy found by basic random search (Mania et al. 2018, ARS V1) on
    Reacher-v5's reward, 3 fixed episodes per evaluation; deterministic."""
    from nudge.domains.reacher.sim import initial_state, sample_target

    rng = np.random.default_rng(20_260_417)
    sim = ReacherSim()
    starts = [initial_state(rng) for _ in range(3)]
    targets = [sample_target(rng) for _ in range(3)]
    W = np.zeros((2, 4))
    for _ in range(iterations):
        deltas = rng.standard_normal((directions, 2, 4))
        gains = [(_reward_return(sim, W + noise * d, starts, targets),
                  _reward_return(sim, W - noise * d, starts, targets)) for d in deltas]
        diff = np.array([p - m for p, m in gains])
        sigma = np.std(np.asarray(gains)) + 1e-8
        W = W + lr / (directions * sigma) * np.einsum("k,kij->ij", diff, deltas)
    return W


def _draw_random_search(rng, sim):
    W = random_search_policy()
    return _reset_start(rng, W=W * (1 + 0.15 * rng.standard_normal(W.shape)))


def _run_random_search(sim, start, target):
    W = start.params["W"]
    return _closed_loop(sim, start, lambda s: _policy_action(W, s, target))


# --- shaped joint paths -------------------------------------------------------------------------------

def _draw_waypoint(rng, sim):
    from nudge.domains.reacher.sim import sample_target
    return _reset_start(rng, waypoint=sample_target(rng), at=int(rng.integers(12, 26)),
                        end=int(rng.integers(35, 49)))


def _run_waypoint(sim, start, target):
    p = start.params
    goal = _goal(start, target)
    via = inverse_kinematics(p["waypoint"], near=start.theta)
    # passing speed: the average rate of the whole move, so the path does not stop at the waypoint
    through = (goal - start.theta) / (p["end"] * DT)
    a = quintic(start.theta, start.theta_dot, via, through, p["at"])
    b = quintic(via, through, goal, np.zeros(2), p["end"] - p["at"])
    return track(sim, _clip_elbow(_reference([a, b]))).states


def _draw_correction(rng, sim):
    offset = rng.uniform(0.04, 0.08) * np.array([math.cos(a := rng.uniform(-math.pi, math.pi)), math.sin(a)])
    return _reset_start(rng, offset=offset, first=int(rng.integers(25, 36)), switch=int(rng.integers(10, 23)),
                        second=int(rng.integers(18, 29)))


def _run_correction(sim, start, target):
    p = start.params
    wrong = minimum_jerk(start.theta, start.theta_dot, _goal(start, np.asarray(target) + p["offset"]), p["first"])
    k = p["switch"]
    b = quintic(wrong[k, _Q], wrong[k, _V], _goal(start, target), np.zeros(2), p["second"])
    return track(sim, _clip_elbow(_reference([(wrong[:k + 1, _Q], wrong[:k + 1, _V]), b]))).states


def _draw_long_way(rng, sim):
    return _reset_start(rng, duration=int(rng.integers(38, 51)))


def _run_long_way(sim, start, target):
    goal = _goal(start, target)
    short = goal[0] - start.theta[0]
    goal[0] -= 2 * math.pi * (1.0 if short >= 0 else -1.0)  # against the short way: |change| > π
    return track(sim, minimum_jerk(start.theta, start.theta_dot, goal, start.params["duration"])).states


def _draw_stop_and_go(rng, sim):
    return _reset_start(rng, fraction=float(rng.uniform(0.3, 0.7)), first=int(rng.integers(10, 19)),
                        pause=int(rng.integers(4, 13)), second=int(rng.integers(12, 19)))


def _run_stop_and_go(sim, start, target):
    p = start.params
    goal = _goal(start, target)
    mid = start.theta + p["fraction"] * (goal - start.theta)
    zero = np.zeros(2)
    a = quintic(start.theta, start.theta_dot, mid, zero, p["first"])
    hold = (np.repeat(mid[None], p["pause"] + 1, 0), np.zeros((p["pause"] + 1, 2)))
    b = quintic(mid, zero, goal, zero, p["second"])
    return track(sim, _clip_elbow(_reference([a, hold, b]))).states


def _draw_wobbly(rng, sim):
    return _reset_start(rng, duration=int(rng.integers(20, 41)), amplitude=rng.uniform(0.03, 0.12, size=2),
                        hz=rng.uniform(2.0, 5.0, size=2), phase=rng.uniform(0, 2 * math.pi, size=2))


def _run_wobbly(sim, start, target):
    p = start.params
    ref = minimum_jerk(start.theta, start.theta_dot, _goal(start, target), p["duration"])
    t = (np.arange(L.length) * DT)[:, None]
    T = EPISODE_STEPS * DT
    w = 2 * math.pi * p["hz"]
    envelope, d_envelope = np.sin(math.pi * t / T), math.pi / T * np.cos(math.pi * t / T)
    wave, d_wave = np.sin(w * t + p["phase"]) - np.sin(p["phase"]), w * np.cos(w * t + p["phase"])
    ref[:, _Q] += p["amplitude"] * envelope * wave
    ref[:, _V] += p["amplitude"] * (d_envelope * wave + envelope * d_wave)
    return track(sim, _clip_elbow(ref)).states


def _draw_unsettled(rng, sim):
    return _reset_start(rng, tau=float(rng.uniform(0.5, 1.5)))


def _run_unsettled(sim, start, target):
    goal = _goal(start, target)
    t = (np.arange(L.length) * DT)[:, None]
    decay = np.exp(-t / start.params["tau"])
    ref = np.empty(L.shape)
    ref[:, _Q] = goal + (start.theta - goal) * decay
    ref[:, _V] = -(start.theta - goal) * decay / start.params["tau"]
    ref[0, _V] = start.theta_dot
    return track(sim, ref).states


# --- closed-loop controllers without a reference -----------------------------------------------------

def _draw_bang_bang(rng, sim):
    return _reset_start(rng, u=float(rng.uniform(0.15, 0.4)))


def _run_bang_bang(sim, start, target):
    goal = _goal(start, target)
    u = start.params["u"]
    # the arm's inertia about each joint is at least its armature (1 kg·m²): full torque accelerates it by
    # at most GEAR·u; braking planned at half of that stops in time
    brake = 0.5 * GEAR * u

    def policy(s):
        e, v = goal - s[_Q], s[_V]
        if np.all(np.abs(e) < 0.03) and np.all(np.abs(v) < 0.5):
            return np.clip((40.0 * e - 6.0 * v) / GEAR, -u, u)
        switch = e - v * np.abs(v) / (2 * brake)
        return np.where(np.abs(e) < 0.03, np.clip((40.0 * e - 6.0 * v) / GEAR, -u, u), u * np.sign(switch))

    return _closed_loop(sim, start, policy)


def _draw_resolved_rate(rng, sim):
    return _reset_start(rng, vmax=float(rng.uniform(0.15, 0.35)))


def _run_resolved_rate(sim, start, target):
    vmax, kx, kv, mu = start.params["vmax"], 10.0, 50.0, 0.02
    target = np.asarray(target, np.float64)

    def policy(s):
        t1, t2 = s[_Q[0]], s[_Q[1]]
        J = np.array([[-LINK0 * math.sin(t1) - LINK1 * math.sin(t1 + t2), -LINK1 * math.sin(t1 + t2)],
                      [LINK0 * math.cos(t1) + LINK1 * math.cos(t1 + t2), LINK1 * math.cos(t1 + t2)]])
        v = kx * (target - fingertip(t1, t2))
        speed = float(np.linalg.norm(v))
        if speed > vmax:
            v *= vmax / speed
        qdot = J.T @ np.linalg.solve(J @ J.T + mu ** 2 * np.eye(2), v)
        return np.clip(kv * (qdot - s[_V]) / GEAR, -1.0, 1.0)

    return _closed_loop(sim, start, policy)


UNSEEN: dict[str, Family] = {f.name: f for f in (
    Family("near_base", _draw_quintic, _run_quintic, _disk(0.0, NEAR_BASE)),
    Family("random_search", _draw_random_search, _run_random_search),
    Family("waypoint", _draw_waypoint, _run_waypoint),
    Family("correction", _draw_correction, _run_correction),
    Family("long_way", _draw_long_way, _run_long_way),
    Family("bang_bang", _draw_bang_bang, _run_bang_bang),
    Family("stop_and_go", _draw_stop_and_go, _run_stop_and_go),
    Family("wobbly", _draw_wobbly, _run_wobbly),
    Family("near_extension", _draw_quintic, _run_quintic, _disk(*NEAR_EXTENSION)),
    Family("unsettled", _draw_unsettled, _run_unsettled),
    Family("resolved_rate", _draw_resolved_rate, _run_resolved_rate),
)}
"""The evaluation families, in report order; none is a training family."""
UNSEEN_SEED = 2_000_029
"""Seeds of the unseen families' test sets: far from any training or other test seed."""


def unseen_pairs(family: str, groups: int, seed: int = 0) -> Pairs:
    """Labelled grouped pairs (16 moves and one "stay" per group) of ``groups`` fresh groups of ``family``."""
    from training.data import reacher

    if family not in UNSEEN:
        raise ValueError(f"unseen family {family!r}; expected one of {tuple(UNSEEN)}")
    rng = np.random.default_rng([UNSEEN_SEED, seed, sum(map(ord, family))])
    states, first, second, group, kind = reacher.generate(
        "grouped", groups * 9, rng, group_size=9, behaviours=(family,), progress=False, known=UNSEEN)
    domain = get_domain("reacher")
    domain.layout.validate(states, batched=True, what=f"unseen {family} trajectories")
    return Pairs(states, first, second, label_pairs(domain, states, first, second), group, kind, (family,))
