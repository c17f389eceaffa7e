"""Calibrating the familiarity flag (:mod:`nudge.familiarity`) of a trained model, at export.

The validation trajectories are split in two at random: the *reference* half defines the percentiles the
service reports, the *held-out* half measures how often familiar behaviour is flagged. Behaviour that is
clearly foreign measures how often the flag fires when it should:

- ``random_actions``: the domain driven by uniformly random actions from its usual start (reacher: every
  step a uniform action in ±1 from Reacher-v5's reset; nav2d: a uniformly random legal move or none each
  step, from a random cell);
- ``wrong_layout``: a validation trajectory written in the wrong order, its (S, T) transpose read as
  (T, S): the right shape, the wrong meaning. Those the layout check would reject anyway are left out.
"""

from __future__ import annotations

import numpy as np
import torch

from nudge.domains import get_domain
from nudge.errors import InvalidInput
from nudge.familiarity import Calibration, nearest_distances, reconstruction_errors, score

REFERENCE_POINTS = 4000
"""Most training points kept for the nearest-distance measure (the served file carries them)."""
FOREIGN = 300
"""Foreign trajectories of each kind."""


def random_actions(domain_name: str, n: int, rng: np.random.Generator) -> np.ndarray:
    """(n, T, S) trajectories of the domain under uniformly random actions."""
    domain = get_domain(domain_name)
    T = domain.layout.length
    if domain_name == "reacher":
        from nudge.domains.reacher.sim import ReacherSim, initial_state
        sim = ReacherSim()
        out = []
        for _ in range(n):
            sim.reset(*initial_state(rng))
            states = [sim.state()]
            for _ in range(T - 1):
                sim.step(rng.uniform(-1.0, 1.0, size=2))
                states.append(sim.state())
            out.append(states)
        return np.asarray(out, np.float32)
    from nudge.domains.nav2d.spec import CELL, GRID
    moves = np.array([(0, 0), (1, 0), (-1, 0), (0, 1), (0, -1)])
    cells = np.zeros((n, T, 2), np.int64)
    cells[:, 0] = rng.integers(0, GRID, size=(n, 2))
    for t in range(1, T):
        cells[:, t] = np.clip(cells[:, t - 1] + moves[rng.integers(0, len(moves), size=n)], 0, GRID - 1)
    return (cells * CELL).astype(np.float32)


def wrong_layout(domain_name: str, trajectories: np.ndarray) -> np.ndarray:
    """The (S, T) transpose of each trajectory read as (T, S); only those the layout check accepts."""
    layout = get_domain(domain_name).layout
    out = []
    for t in trajectories:
        w = np.ascontiguousarray(t.T).reshape(layout.shape)
        try:
            layout.validate(w)
        except InvalidInput:
            continue
        out.append(w)
    return np.asarray(out, np.float32).reshape(-1, *layout.shape)


@torch.no_grad()
def _measure(model, trajectories: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """-> D_tau(E_tau(tau)) (n, T, S), E_tau(tau) (n, D)."""
    z = model.trajectory_encoder(torch.from_numpy(np.ascontiguousarray(trajectories, np.float32)))
    return model.trajectory_decoder(z).numpy(), z.numpy()


def calibrate(model, domain_name: str, train_trajectories: np.ndarray, val_trajectories: np.ndarray,
              seed: int = 0) -> tuple[Calibration, dict]:
    """-> the calibration the service loads, and the manifest's ``familiarity`` entry (flag rates)."""
    rng = np.random.default_rng([seed, 7])
    val = np.asarray(val_trajectories, np.float32)
    order = rng.permutation(len(val))
    reference, held = val[order[: len(val) // 2]], val[order[len(val) // 2:]]
    train = np.asarray(train_trajectories, np.float32)
    keep = rng.choice(len(train), size=min(REFERENCE_POINTS, len(train)), replace=False)
    _, train_points = _measure(model, train[np.sort(keep)])
    scale = np.maximum(val.reshape(-1, val.shape[-1]).std(axis=0), 1e-6).astype(np.float32)
    domain = get_domain(domain_name)
    recon, points = _measure(model, reference)
    c = Calibration(scale, np.sort(reconstruction_errors(reference, recon, scale)),
                    np.sort(nearest_distances(points, train_points)), train_points,
                    np.sort(domain.consistency(reference)))
    sets = {"validation_held_out": held,
            "random_actions": random_actions(domain_name, FOREIGN, rng),
            "wrong_layout": wrong_layout(domain_name, val[rng.choice(len(val), size=min(FOREIGN, len(val)),
                                                                     replace=False)])}
    rates = {}
    for name, trajectories in sets.items():
        if len(trajectories) == 0:
            rates[name] = {"n": 0, "flagged": None}
            continue
        flags = [not f.familiar for f in score(c, trajectories, *_measure(model, trajectories),
                                               domain.consistency(trajectories))]
        rates[name] = {"n": len(trajectories), "flagged": float(np.mean(flags))}
    entry = {"threshold_percentile": c.threshold_percentile,
             "reconstruction_threshold": c.threshold("reconstruction"),
             "nearest_threshold": c.threshold("nearest"),
             "consistency_threshold": c.threshold("consistency"),
             "reference_size": len(reference), "training_points": len(train_points), "flag_rates": rates}
    return c, entry
