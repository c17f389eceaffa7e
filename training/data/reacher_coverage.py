"""Four more training families of the reacher: the shapes of behaviour the first seven leave out.

Callers send paths that go through a waypoint, reaches corrected on the way, a shoulder that turns the long
way round (past ±π), and arms still moving at the last step, short of where they were sent. Each family
here is one such shape, drawn as :mod:`training.data.reacher_families` draws its own (same
:class:`~training.data.reacher_families.Family` contract, centre targets over the whole workspace), and each
joins the leave-one-family-out matrix like the others. The evaluation-only families of
:mod:`training.data.reacher_unseen` share some of these shapes but not the controllers: those are joint
quintics with continuous velocity, a first-order lag, closed-loop policies; these are fingertip lines, a
cubic turn, a slew.

==========  ===============================================================================================
family      how it works (parameters drawn per group)
==========  ===============================================================================================
via         joint legs to the IK of a random waypoint (Reacher-v5's target draw) and on to the goal, each
            with quintic time scaling, stopping at the waypoint: legs of U{10..22} and U{12..25} steps
retarget    the fingertip on a straight line towards a wrong point 3-8 cm from the target (U{25..40}
            steps); at step U{8..22} it re-plans a straight line from where it is to the target
            (U{15..28} steps)
wide_turn   the shoulder turns the long way round to the goal (theta1 shifted by 2π against the short
            way, so |change| > π and the final theta1 often beyond ±π): a cubic (smoothstep) joint
            reference over U{32..50} steps
slew        each joint slews to its goal at a constant rate of U(1, 4) rad/s (ramping up and down over 3
            steps): far goals are not reached by step 50, the arm still moving
==========  ===============================================================================================
"""

from __future__ import annotations

import math

import numpy as np

from nudge.domains import REACHER
from nudge.domains.reacher.sim import inverse_kinematics
from nudge.domains.reacher.single import track
from nudge.domains.reacher.spec import DT, EPISODE_STEPS, fingertip
from training.data.reacher_families import (ELBOW_LIMIT, Family, _cartesian_reference, _goal, _reset_start,
                                            workspace_target)

L = REACHER.layout
_Q = [L.column("theta1"), L.column("theta2")]
_V = [L.column("theta1_dot"), L.column("theta2_dot")]


def _scaling(steps: int, length: int) -> np.ndarray:
    """(length,) quintic time scaling 0 -> 1 over ``steps`` steps, then held at 1."""
    s = np.minimum(np.arange(length) / steps, 1.0)
    return 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5


def _draw_via(rng, sim):
    from nudge.domains.reacher.sim import sample_target

    return _reset_start(rng, waypoint=sample_target(rng), first=int(rng.integers(10, 23)),
                        second=int(rng.integers(12, 26)))


def _run_via(sim, start, target):
    p = start.params
    via = inverse_kinematics(p["waypoint"], near=start.theta)
    goal = _goal(start, target)
    n = L.length
    a = _scaling(p["first"], n)[:, None]
    b = _scaling(p["second"], n - p["first"])[:, None]
    ref = np.empty(L.shape)
    ref[:, _Q] = start.theta + a * (via - start.theta)
    ref[p["first"]:, _Q] = via + b * (goal - via)
    ref[:, 1] = np.clip(ref[:, 1], -ELBOW_LIMIT, ELBOW_LIMIT)
    ref[:, _V] = np.gradient(ref[:, _Q], DT, axis=0)
    ref[0, _V] = start.theta_dot
    return track(sim, ref).states


def _draw_retarget(rng, sim):
    a = rng.uniform(-math.pi, math.pi)
    offset = rng.uniform(0.03, 0.08) * np.array([math.cos(a), math.sin(a)])
    return _reset_start(rng, offset=offset, first=int(rng.integers(25, 41)), switch=int(rng.integers(8, 23)),
                        second=int(rng.integers(15, 29)))


def _run_retarget(sim, start, target):
    p = start.params
    tip0 = fingertip(*start.theta)
    n, k = L.length, p["switch"]
    wrong = np.asarray(target) + p["offset"]
    points = tip0 + _scaling(p["first"], n)[:, None] * (wrong - tip0)
    here = points[k].copy()
    points[k:] = here + _scaling(p["second"], n - k)[:, None] * (np.asarray(target) - here)
    return track(sim, _cartesian_reference(start, points)).states


def _draw_wide_turn(rng, sim):
    return _reset_start(rng, duration=int(rng.integers(32, 51)))


def _run_wide_turn(sim, start, target):
    goal = _goal(start, target)
    short = goal[0] - start.theta[0]
    goal[0] -= 2 * math.pi * (1.0 if short >= 0 else -1.0)
    T = start.params["duration"]
    s = np.minimum(np.arange(L.length) / T, 1.0)[:, None]
    ref = np.empty(L.shape)
    ref[:, _Q] = start.theta + (3 * s ** 2 - 2 * s ** 3) * (goal - start.theta)
    ref[:, _V] = (6 * s - 6 * s ** 2) / (T * DT) * (goal - start.theta)
    ref[0, _V] = start.theta_dot
    return track(sim, ref).states


def _draw_slew(rng, sim):
    return _reset_start(rng, rate=float(rng.uniform(1.0, 4.0)))


def _run_slew(sim, start, target):
    goal = _goal(start, target)
    rate, ramp = start.params["rate"], 3
    ref = np.empty(L.shape)
    q, v = np.asarray(start.theta, np.float64).copy(), np.zeros(2)
    ref[0, _Q], ref[0, _V] = q, start.theta_dot
    for t in range(1, EPISODE_STEPS + 1):
        e = goal - q
        # the rate that stops at the goal when braking over `ramp` steps, capped at the slew rate
        wanted = np.sign(e) * np.minimum(rate, np.abs(e) / (ramp * DT))
        v = v + np.clip(wanted - v, -rate / ramp, rate / ramp)
        q = q + v * DT
        ref[t, _Q], ref[t, _V] = q, v
    return track(sim, ref).states


COVERAGE: dict[str, Family] = {f.name: f for f in (
    Family("via", _draw_via, _run_via, workspace_target),
    Family("retarget", _draw_retarget, _run_retarget, workspace_target),
    Family("wide_turn", _draw_wide_turn, _run_wide_turn, workspace_target),
    Family("slew", _draw_slew, _run_slew, workspace_target),
)}
"""The shaped-path families, in report order."""
