"""Evaluations beyond the validation metrics: nav2d's irreducible MSE and the reacher's extrapolation."""

from __future__ import annotations

import numpy as np
import torch

from nudge.domains import get_domain
from training.data.pairs import Pairs
from training.model import JointModel

EXTRAPOLATION_FEEDBACK = "move right"
EXTRAPOLATION_START = np.array([-0.1, 0.1])
"""Paper §4.2 starts from a behaviour reaching the left half of the plane; this picks the validation
behaviour ending closest to this point (m), whose rightward path stays clear of the unreachable base."""
LAMBDAS = np.arange(0, 5)
"""lambda = 0..4: the multiples of the feedback vector checked for monotonic x."""
LAMBDAS_FINE = np.linspace(-1, 5, 25)
"""The denser sweep the figure draws."""


def nav2d_mean_path_mse(pairs: Pairs) -> float:
    """MSE (arena units) of predicting each tau_2 by the expected walk from its start to its end.

    The best any model can do knowing only where tau_2 starts and ends: the rest is the random order of
    the x and y moves (see :func:`training.data.nav2d.mean_path`).
    """
    from training.data.nav2d import mean_path
    domain = get_domain("nav2d")
    tau2 = pairs.trajectories[pairs.second]  # (n, length, 2)
    plane = domain.plane_path(tau2)  # (n, length, 2)
    return float(((mean_path(plane[:, 0], plane[:, -1]) - tau2) ** 2).mean())


@torch.no_grad()
def extrapolate(model: JointModel, trajectory: np.ndarray, text: str, lambdas: np.ndarray) -> np.ndarray:
    """z = E_tau(tau_0) + lambda E_l(f) for each lambda, decoded -> (len(lambdas), length, S) physical."""
    domain = get_domain("reacher")
    z0 = model.trajectory_encoder(torch.from_numpy(np.asarray(trajectory, np.float32)[None]))  # (1, dim)
    v = model.feedback_encoder(torch.from_numpy(domain.vocab.bag_of_words([domain.parse(text)])))  # (1, dim)
    z = z0 + torch.as_tensor(np.asarray(lambdas, np.float32))[:, None] * v  # (k, dim)
    return model.trajectory_decoder(z).numpy()


def reacher_extrapolation(model: JointModel, val_pairs: Pairs) -> dict:
    """Paper Fig. 6: final fingertip x of the decoded behaviour as "move right" is added lambda times."""
    domain = get_domain("reacher")
    candidates = val_pairs.trajectories[val_pairs.used_trajectories()]
    finals = domain.final_position(candidates)
    start = candidates[int(np.argmin(np.linalg.norm(finals - EXTRAPOLATION_START, axis=1)))]
    x = domain.final_position(extrapolate(model, start, EXTRAPOLATION_FEEDBACK, LAMBDAS))[:, 0]
    fine = domain.final_position(extrapolate(model, start, EXTRAPOLATION_FEEDBACK, LAMBDAS_FINE))
    return {
        "start": start,
        "start_final": domain.final_position(start),
        "lambdas": LAMBDAS.tolist(),
        "final_x": x.tolist(),
        "monotonic": bool(np.all(np.diff(x) > 0)),
        "lambdas_fine": LAMBDAS_FINE.tolist(),
        "final_fine": fine.tolist(),
    }
