"""Table 1 of the paper: the loss ablation on nav2d, paper protocol.

Each row trains with some loss terms off and reads its validation history: the best val_pred_mse over
the run with the val_desc_ce at that evaluation, and the best val_desc_ce with the val_pred_mse there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from nudge.domains import get_domain
from training import presets
from training.config import TrainConfig

PAPER_TABLE1 = {
    "Full model": (0.00376, 1.15, 0.00391, 1.15),
    "Without L_tau": (0.00450, 1.28, 0.00485, 1.23),
    "Without L_pred": (0.00475, 1.28, 0.00494, 1.27),
    "Without L_align": (0.00796, 3.84, 0.00976, 3.11),
    "Without L_desc": (0.0102, 4.09, 0.779, 4.09),
    "Only L_desc": (1.62, 4.09, 1.63, 3.22),
}
"""(best MSE, CE there, MSE there, best CE) as the paper reports them."""

GROUPS = get_domain("nav2d").vocab.groups
"""The word groups of the ablation's domain: val_desc_ce sums its CE over them."""
UNIFORM_CE = sum(math.log(len(g.words)) for g in GROUPS)
"""val_desc_ce of a uniform guess (nats, summed over the groups); per group ln 60 = 4.09, the paper's
"Without L_desc" CE."""


@dataclass(frozen=True)
class AblationRow:
    # Table 1's row name
    name: str
    # lowest val_pred_mse over the run's evaluations
    best_mse: float
    # val_desc_ce at that evaluation
    ce_at_best_mse: float
    # val_pred_mse at the evaluation of lowest val_desc_ce
    mse_at_best_ce: float
    # lowest val_desc_ce over the run
    best_ce: float
    # step of best_mse
    best_mse_step: int
    # step of best_ce
    best_ce_step: int


def configs(preset: str, seed: int, progress: bool) -> dict[str, TrainConfig]:
    """Table 1's six runs: nav2d, paper protocol, the same data and seed, different loss terms."""
    return {name: presets.config(preset, "nav2d", "paper", seed=seed, progress=progress, losses=terms)
            for name, terms in presets.ABLATIONS.items()}


def row(name: str, history: list[dict]) -> AblationRow:
    at_mse = min(history, key=lambda h: h["val_pred_mse"])
    at_ce = min(history, key=lambda h: h["val_desc_ce"])
    return AblationRow(name, at_mse["val_pred_mse"], at_mse["val_desc_ce"], at_ce["val_pred_mse"],
                       at_ce["val_desc_ce"], at_mse["step"], at_ce["step"])


def markdown(rows: list[AblationRow]) -> str:
    """The table, ours beside the paper's. CE is our val_desc_ce (sum over the word groups); the paper's
    "Without L_desc" CE of 4.09 = ln 60 suggests it reports the mean over groups, so CE / group is shown too."""
    groups = len(GROUPS)
    head = ("| Ablation | Best MSE | CE at best MSE (sum / per group) | MSE at best CE | Best CE (sum / per group) "
            "| paper: Best MSE | CE | MSE | Best CE |\n|---|---|---|---|---|---|---|---|---|\n")
    lines = []
    for r in rows:
        p = PAPER_TABLE1.get(r.name, (float("nan"),) * 4)
        lines.append(f"| {r.name} | {r.best_mse:.5f} | {r.ce_at_best_mse:.3f} / {r.ce_at_best_mse / groups:.3f} "
                     f"| {r.mse_at_best_ce:.5f} | {r.best_ce:.3f} / {r.best_ce / groups:.3f} "
                     f"| {p[0]:g} | {p[1]:g} | {p[2]:g} | {p[3]:g} |")
    return head + "\n".join(lines) + "\n"
