"""A family's group of reaches, for the tests of the reacher's behaviour families (training and unseen):
one start reached towards a centre and each of the eight feedback steps around it."""

from __future__ import annotations

import numpy as np

from nudge.domains import REACHER
from nudge.domains.reacher.spec import DIRECTIONS, STEP, direction_vector, fingertip

L = REACHER.layout
Q = [L.column("theta1"), L.column("theta2")]
"""The joint angles' columns."""
V = [L.column("theta1_dot"), L.column("theta2_dot")]
"""The joint rates' columns."""


def group(family, seed: int, sim):
    """(start, the nine targets, the nine runs) of ``family`` drawn with ``seed``."""
    rng = np.random.default_rng(seed)
    start = family.draw(rng, sim)
    centre = family.centre(rng)
    targets = [centre] + [centre + STEP * direction_vector(d) for d in range(DIRECTIONS)]
    return start, targets, [family.run(sim, start, t) for t in targets]


def tip(states, t=-1):
    """The fingertip at state ``t``."""
    return fingertip(states[t, Q[0]], states[t, Q[1]])
