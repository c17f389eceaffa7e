"""Desired reacher trajectories that the trackers must all follow alike (the tests of
nudge.domains.reacher.batch / .single and tools/bench_verify.py track them).

Expert episodes are what a caller records (the validation data is made the same way); perturbed ones are
not dynamically consistent, as a decoded trajectory may be; two more leave the identified dynamics' reach
(the elbow's joint limit), one by its desired path and one only by the path the arm takes.
"""

from __future__ import annotations

import numpy as np

from nudge.domains import REACHER
from nudge.domains.reacher import sim as rs
from nudge.domains.reacher.dynamics import ELBOW_CLEAR
from nudge.domains.reacher.spec import JOINT1_RANGE

SATURATING = 1
"""Index in :func:`desired_set` of the item whose jump no torque within the motors' range can follow."""
PAST_THE_LIMIT = 3
"""Index in :func:`desired_set` of the item whose desired elbow angle goes past the joint limit."""


def desired_set(n: int, seed: int = 0) -> np.ndarray:
    """(n, 51, 4) float32: expert episodes, every second one perturbed by N(0, 0.05) noise; for n > 3 the
    items SATURATING and PAST_THE_LIMIT."""
    sim, rng = rs.ReacherSim(), np.random.default_rng(seed)
    out = []
    for i in range(n):
        theta, rate = rs.initial_state(rng)
        x = rs.expert(sim, theta, rate, rs.sample_target(rng)).states.astype(np.float64)
        if i % 2:
            x = x + rng.normal(0, 0.05, x.shape)
        out.append(x)
    if n > 3:
        out[SATURATING][20:, REACHER.layout.column("theta1")] += 2.0
        out[PAST_THE_LIMIT][:, REACHER.layout.column("theta2")] = np.linspace(0, JOINT1_RANGE + 0.2,
                                                                              REACHER.layout.length)
    return np.array(out, np.float32)


def overshooting() -> np.ndarray:
    """(51, 4) float32: the elbow asked to hold just inside ELBOW_CLEAR while starting towards the limit at
    8 rad/s: the desired path stays clear of the limit, the arm's path does not."""
    x = np.zeros(REACHER.layout.shape)
    x[:, REACHER.layout.column("theta2")] = ELBOW_CLEAR - 0.05
    x[0, REACHER.layout.column("theta2_dot")] = 8.0
    return x.astype(np.float32)
