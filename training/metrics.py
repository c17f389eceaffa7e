"""Validation metrics, one definition for the code, the manifest and docs/results.md.

- ``val_pred_mse``: mean over all elements (pairs x states x fields) of the squared error of
  D_tau(E_tau(tau_1) + E_l(f)) against tau_2, in the layout's units (nav2d: the normalised arena, [0, 1],
  the units the paper reports; reacher: rad and rad/s).
- ``val_pred_mse_std``: the same in standardised units (each field divided by its training-set std): the
  L_pred the model optimises, i.e. ``val_pred``.
- ``val_desc_ce``: per pair, the sum over word groups of the cross-entropy (nats) of
  D_l(E_tau(tau_2) - E_tau(tau_1)) against f; averaged over pairs: L_desc, i.e. ``val_desc``.
- ``val_desc_accuracy``: share of pairs whose every group's argmax is f's word.
- ``val_loss``: the weighted training objective on the validation pairs (chooses the best checkpoint),
  and ``val_align`` / ``val_pred`` / ``val_tau`` / ``val_desc``: its unweighted terms.
"""

from __future__ import annotations

import torch

from training.losses import LossWeights, forward, joint_loss
from training.model import JointModel
from training.data.tensors import PairTensors


@torch.no_grad()
def evaluate(model: JointModel, data: PairTensors, weights: LossWeights) -> tuple[float, dict[str, float]]:
    """Returns (val_loss, metrics by name)."""
    model.eval()
    tau1, tau2, words, labels = data.batch(slice(None))
    out = forward(model, tau1, tau2, words)
    total, terms = joint_loss(model, tau1, tau2, words, labels, weights, out)
    predicted = model.standardizer.denormalize(out.predicted)  # (n, length, S) physical units
    right = torch.stack([out.logits[:, s].argmax(dim=1) == labels[:, j]
                         for j, s in enumerate(model.vocab.slices)], dim=1).all(dim=1)
    metrics = {
        "val_loss": float(total),
        **{f"val_{k}": float(v) for k, v in terms.items()},
        "val_pred_mse": float(((predicted - tau2) ** 2).mean()),
        # L_pred and L_desc are these metrics' definitions: read them, don't compute them again
        "val_pred_mse_std": float(terms["pred"]),
        "val_desc_ce": float(terms["desc"]),
        "val_desc_accuracy": float(right.float().mean()),
    }
    model.train()
    return float(total), metrics
