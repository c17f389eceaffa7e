"""The losses of paper §3.2 on one batch of pairs (tau_1, tau_2, f).

    L_align = || E_l(f) - (E_tau(tau_2) - E_tau(tau_1)) ||^2        summed over the embedding, mean over pairs
    L_pred  = mean over elements of (D_tau(E_tau(tau_1) + E_l(f)) - tau_2)^2   in standardised units
    L_tau   = mean over elements of (D_tau(E_tau(tau)) - tau)^2 for tau in {tau_1, tau_2}, standardised
    L_desc  = sum over word groups of CE(f_group, D_l(E_tau(tau_2) - E_tau(tau_1))_group), mean over pairs
    L_anchored = mean over elements of (tau_1 + A(D_tau(E_tau(tau_1) + E_l(f)) - D_tau(E_tau(tau_1))) - tau_2)^2,
              standardised, s_0 left out: the anchored decoding the service returns (nudge.anchoring, A its
              linear smoothing operator), trained directly
    L_final = mean of || P(final state of tau-hat) - P(final state of tau_2) ||^2 over the predicted and the
              anchored tau-hat, P the plane path (training.plane) in standardised plane units: what
              feedback speaks of, two numbers a trajectory that the element-wise losses weigh as 2 of T*S
    L_feasible = the anchored tau-hat's demand on the motors beyond what they can follow (actions above
              the headroom and above tau_1's own, an elbow past its limit; training.feasibility), reacher only
    total   = w_align L_align + w_pred L_pred + w_tau L_tau + w_desc L_desc + w_anchored L_anchored
              + w_final L_final + w_feasible L_feasible

with the paper's weights (1, lambda1, lambda1, lambda2), lambda1 for L_anchored, lambda3 for L_final and
lambda4 for L_feasible (not paper terms; off unless a config names them); a term switched off weighs 0 and
is still computed and logged, except L_final, which needs the model's plane path (``plane_features``) and
is 0 without it, and L_feasible, computed only when on (it costs time) and 0 for a domain without
arm dynamics.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
import torch.nn.functional as F

from nudge import anchoring
from training.config import TrainConfig
from training.model import JointModel


@dataclass(frozen=True)
class LossWeights:
    # weight of L_align (paper: 1)
    align: float
    # weight of L_pred (paper: lambda1)
    pred: float
    # weight of L_tau (paper: lambda1)
    tau: float
    # weight of L_desc (paper: lambda2)
    desc: float
    # weight of L_anchored (lambda1 when on; not in the paper)
    anchored: float = 0.0
    # weight of L_final (lambda3 when on; not in the paper)
    final: float = 0.0
    # weight of L_feasible (lambda4 when on; not in the paper)
    feasible: float = 0.0

    @classmethod
    def of(cls, cfg: TrainConfig) -> "LossWeights":
        on = set(cfg.losses)
        return cls(1.0 * ("align" in on), cfg.lambda1 * ("pred" in on), cfg.lambda1 * ("tau" in on),
                   cfg.lambda2 * ("desc" in on), cfg.lambda1 * ("anchored" in on),
                   cfg.lambda3 * ("final" in on), cfg.lambda4 * ("feasible" in on))


@dataclass
class Outputs:
    """What one forward pass over a batch computes; losses and metrics both read it."""
    # (b, dim) E_tau(tau_1)
    point1: torch.Tensor
    # (b, dim) E_tau(tau_2)
    point2: torch.Tensor
    # (b, dim) E_l(f)
    vector: torch.Tensor
    # (b, length, S) D_tau(E_tau(tau_1) + E_l(f)), standardised
    predicted: torch.Tensor
    # (2b, length, S) D_tau(E_tau(tau)) for tau_1 then tau_2, standardised
    reconstructed: torch.Tensor
    # (2b, length, S) tau_1 then tau_2, standardised
    target: torch.Tensor
    # (b, V) D_l(E_tau(tau_2) - E_tau(tau_1)) before the per-group softmax
    logits: torch.Tensor


def forward(model: JointModel, tau1: torch.Tensor, tau2: torch.Tensor, words: torch.Tensor) -> Outputs:
    b = len(tau1)
    # one pass of each network over the whole batch: the step's cost is mostly per-call overhead
    both = torch.cat([tau1, tau2])  # (2b, length, S)
    points = model.trajectory_encoder(both)  # (2b, dim)
    point1, point2 = points[:b], points[b:]
    vector = model.feedback_encoder(words)
    decoded = model.trajectory_decoder.standardized(torch.cat([point1 + vector, points]))  # (3b, length, S)
    logits = model.feedback_decoder.logits(point2 - point1)
    return Outputs(point1, point2, vector, decoded[:b], decoded[b:], model.standardizer.normalize(both), logits)


def description_ce(model: JointModel, logits: torch.Tensor, labels: torch.Tensor) -> torch.Tensor:
    """(b, V) logits, (b, groups) labels -> (b,) sum over groups of the cross-entropy, nats."""
    return sum(F.cross_entropy(logits[:, s], labels[:, j], reduction="none")
               for j, s in enumerate(model.vocab.slices))


def anchored_standardised(model: JointModel, start: torch.Tensor, change: torch.Tensor) -> torch.Tensor:
    """tau_1 + A(change) in standardised units, A applied in physical units as the service applies it."""
    op = anchoring.operator(model.layout)
    position, rate = (torch.from_numpy(m) for m in (op.position, op.rate))  # (T, T) each
    std = model.standardizer.std  # (S,)
    src = (change * std)[..., list(op.source)]  # (b, T, S) physical change of each column's source
    moved = torch.where(torch.tensor(op.is_rate), torch.einsum("ts,bsc->btc", rate, src),
                        torch.einsum("ts,bsc->btc", position, src))
    return start + moved / std


def final_position_loss(model: JointModel, standardized: torch.Tensor, physical: torch.Tensor) -> torch.Tensor:
    """Squared distance of final plane positions, standardised-units prediction vs physical target."""
    enc = model.trajectory_encoder
    if enc.plane is None:
        return standardized.new_zeros(())
    final = model.standardizer.denormalize(standardized[:, -1:])  # (b, 1, S) physical
    p_hat = enc.plane_standardizer.normalize(enc.plane(final))  # (b, 1, 2)
    p = enc.plane_standardizer.normalize(enc.plane(physical[:, -1:]))
    return ((p_hat - p) ** 2).sum(dim=-1).mean()


_DEMAND: list = []


def feasibility_loss(model: JointModel, anchored: torch.Tensor, tau1: torch.Tensor) -> torch.Tensor:
    """L_feasible of the anchored decoding (standardised) against tau_1 (physical); 0 off the reacher."""
    from nudge.domains import REACHER

    if model.layout != REACHER.layout:
        return anchored.new_zeros(())
    from training.feasibility import ActionDemand, excess

    if not _DEMAND:
        _DEMAND.append(ActionDemand())  # identified from MuJoCo once per process
    return excess(_DEMAND[0], model.standardizer.denormalize(anchored), tau1)


def joint_loss(model: JointModel, tau1: torch.Tensor, tau2: torch.Tensor, words: torch.Tensor,
               labels: torch.Tensor, weights: LossWeights, out: Outputs | None = None
               ) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
    """Returns (total, terms): the weighted total and each unweighted term by name."""
    out = forward(model, tau1, tau2, words) if out is None else out
    b = len(tau1)
    anchored = anchored_standardised(model, out.target[:b], out.predicted - out.reconstructed[:b])
    terms = {
        "align": ((out.vector - (out.point2 - out.point1)) ** 2).sum(dim=1).mean(),
        "pred": F.mse_loss(out.predicted, out.target[len(tau1):]),
        "tau": F.mse_loss(out.reconstructed, out.target),
        "desc": description_ce(model, out.logits, labels).mean(),
        "anchored": F.mse_loss(anchored[:, 1:], out.target[b:, 1:]),  # s_0 is the caller's: never changed
        "final": final_position_loss(model, torch.cat([out.predicted, anchored]), torch.cat([tau2, tau2])),
        "feasible": (feasibility_loss(model, anchored, tau1) if weights.feasible else anchored.new_zeros(())),
    }
    total = (weights.align * terms["align"] + weights.pred * terms["pred"] + weights.tau * terms["tau"]
             + weights.desc * terms["desc"] + weights.anchored * terms["anchored"]
             + weights.final * terms["final"] + weights.feasible * terms["feasible"])
    return total, terms


def style_loss(model: JointModel, tau1: torch.Tensor, tau2: torch.Tensor, words: torch.Tensor,
               labels: torch.Tensor, weights: LossWeights) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
    """L_desc and L_align again on pairs given a new behaviour style (training.augment): the encoder and
    the feedback decoder only, so that a change of ending reads the same whatever the path and its timing
    while the decoders keep fitting the data as generated. Returns (total, terms)."""
    b = len(tau1)
    points = model.trajectory_encoder(torch.cat([tau1, tau2]))
    delta = points[b:] - points[:b]
    terms = {"style_desc": description_ce(model, model.feedback_decoder.logits(delta), labels).mean(),
             "style_align": ((model.feedback_encoder(words) - delta) ** 2).sum(dim=1).mean()}
    return weights.desc * terms["style_desc"] + weights.align * terms["style_align"], terms
