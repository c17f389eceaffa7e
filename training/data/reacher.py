"""reacher data (paper §4): MuJoCo episodes of the behaviour families of :mod:`training.data.reacher_families`
and :mod:`training.data.reacher_coverage`.

- "paper": each pair draws a start and a target; tau_1 reaches the target, tau_2 the target moved STEP
  along one of the 8 directions (drawn uniformly): 2 episodes per pair, both from the same start and
  controller.
- "grouped": each group draws a start, a controller and a centre target; 9 episodes reach the centre and
  its 8 STEP-moved neighbours, and the 16 fixed-step pairs (centre -> neighbour, neighbour -> centre) are
  labelled, plus the centre paired with itself ("stay": a behaviour compared with itself has not changed,
  which the data otherwise shows only where two neighbours end in the same place).

Groups take the requested families in turn, so every family gets the same share of the data.
"""

from __future__ import annotations

import numpy as np
from tqdm import tqdm

from nudge.domains.reacher.sim import ReacherSim
from nudge.domains.reacher.spec import DIRECTIONS, STEP, direction_vector
from training.data.reacher_coverage import COVERAGE
from training.data.reacher_families import EXPERT, FAMILIES

TRAINING = {**FAMILIES, **COVERAGE}
"""Every training family: the seven controllers and the four shaped paths."""
DEFAULT = tuple(TRAINING)
"""The families the exported model is trained on: all of them."""
KNOWN = {**TRAINING, EXPERT.name: EXPERT}
"""Every behaviour a config may name."""
PAPER = (EXPERT.name,)
"""The paper protocol's single behaviour: the fixed expert."""


def generate(protocol: str, trajectories: int, rng: np.random.Generator, *, group_size: int,
             behaviours: tuple[str, ...], progress: bool, known: dict | None = None):
    """Returns states (N, 51, 4), first (n,), second (n,), group (n,), kind (n,) index into ``behaviours``.
    ``group_size`` does not apply: a reacher group is always a centre target and its 8 neighbours.
    ``known``: the families ``behaviours`` names (default KNOWN; the evaluation's unseen families pass
    their own, which training never names)."""
    known = KNOWN if known is None else known
    sim = ReacherSim()
    per_group = 2 if protocol == "paper" else DIRECTIONS + 1
    n_groups = trajectories // per_group
    states, first, second, group, kind = [], [], [], [], []
    bar = tqdm(range(n_groups), desc=f"reacher {protocol} data", unit="group", leave=False,
               disable=None if progress else True)  # None: shown on terminals only
    for g in bar:
        k = g % len(behaviours)
        family = known[behaviours[k]]
        start = family.draw(rng, sim)
        centre = family.centre(rng)
        if protocol == "paper":
            moved = [centre + STEP * direction_vector(int(rng.integers(DIRECTIONS)))]
        else:
            moved = [centre + STEP * direction_vector(d) for d in range(DIRECTIONS)]
        base = len(states)
        for target in [centre] + moved:
            states.append(family.run(sim, start, target))
        for j in range(1, len(moved) + 1):
            pairs = [(base, base + j), (base + j, base)] if protocol == "grouped" else [(base, base + j)]
            if protocol == "grouped" and j == 1:
                pairs.append((base, base))
            for a, b in pairs:
                first.append(a)
                second.append(b)
                group.append(g)
                kind.append(k)
    return (np.stack(states).astype(np.float32), np.asarray(first, np.int64), np.asarray(second, np.int64),
            np.asarray(group, np.int64), np.asarray(kind, np.int64))
