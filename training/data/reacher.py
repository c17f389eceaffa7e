"""reacher data (paper §4): the MuJoCo expert of :mod:`nudge.domains.reacher_sim` reaching targets.

- "paper": each pair draws a start and a target; tau_1 reaches the target, tau_2 the target moved STEP
  along one of the 8 directions (drawn uniformly): 2 episodes per pair, both from the same start.
- "grouped": each group draws a start and a centre target; 9 episodes reach the centre and its 8
  STEP-moved neighbours, and the 16 fixed-step pairs (centre -> neighbour, neighbour -> centre) are labelled.
"""

from __future__ import annotations

import numpy as np
from tqdm import tqdm

from nudge.domains.reacher import DIRECTIONS, STEP, direction_vector
from nudge.domains.reacher_sim import ReacherSim, expert, initial_state, sample_target


def generate(protocol: str, trajectories: int, rng: np.random.Generator, *, progress: bool):
    """Returns states (N, 51, 4), first (n,), second (n,), group (n,)."""
    sim = ReacherSim()
    per_group = 2 if protocol == "paper" else DIRECTIONS + 1
    n_groups = trajectories // per_group
    states, first, second, group = [], [], [], []
    bar = tqdm(range(n_groups), desc=f"reacher {protocol} data", unit="group", leave=False,
               disable=None if progress else True)  # None: shown on terminals only
    for g in bar:
        theta0, theta_dot0 = initial_state(rng)
        centre = sample_target(rng)
        if protocol == "paper":
            moved = [centre + STEP * direction_vector(int(rng.integers(DIRECTIONS)))]
        else:
            moved = [centre + STEP * direction_vector(k) for k in range(DIRECTIONS)]
        base = len(states)
        for target in [centre] + moved:
            states.append(expert(sim, theta0, theta_dot0, target).states)
        for k in range(1, len(moved) + 1):
            first += [base, base + k] if protocol == "grouped" else [base]
            second += [base + k, base] if protocol == "grouped" else [base + k]
            group += [g, g] if protocol == "grouped" else [g]
    return (np.stack(states).astype(np.float32), np.asarray(first, np.int64), np.asarray(second, np.int64),
            np.asarray(group, np.int64))
