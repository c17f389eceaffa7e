"""Named settings: the configs each program runs, per preset, domain and protocol.

- ``full``: the pipeline's settings. "paper" follows the paper (1000 pairs, 750/250, Adam 1e-4, lambdas
  1); "grouped" is the better protocol on the same 2000-trajectory budget, tuned.
- ``long``: ``full`` with ten times the steps for the paper protocol (36000 steps at lr 1e-4), which the
  pipeline's 3-minute budget cannot hold; run it alone: ``python -m training ablation --preset long``.
- ``tiny``: seconds-long smoke runs for tests; its numbers mean nothing.
"""

from __future__ import annotations

from training.config import EXTRA_TERMS, LOSS_TERMS, TrainConfig

PRESETS = ("tiny", "full", "long")
LONG_PAPER_EPOCHS = 1500
"""Epochs of the paper protocol in the ``long`` preset: 36000 steps of batch 32."""

ABLATIONS: dict[str, tuple[str, ...]] = {
    "Full model": LOSS_TERMS,
    "Without L_tau": ("align", "pred", "desc"),
    "Without L_pred": ("align", "tau", "desc"),
    "Without L_align": ("pred", "tau", "desc"),
    "Without L_desc": ("align", "pred", "tau"),
    "Only L_desc": ("desc",),
}
"""Table 1's rows: the loss terms each keeps."""

_FULL = {
    # the paper's settings (it does not give a step count); 150 epochs = 3600 steps fit the time budget
    ("nav2d", "paper"): dict(trajectories=2000, epochs=150, batch_size=32, lr=1e-4, evals=60),
    ("reacher", "paper"): dict(trajectories=2000, epochs=150, batch_size=32, lr=1e-4, evals=60),
    # tuned: L_desc needs large, sharp logits over 60 ordered bins, which only many steps at a high rate
    # reach; lambda2 = 3 weighs it against L_align, cosine decay settles the rate at the end
    ("nav2d", "grouped"): dict(trajectories=2000, group_size=10, epochs=120, batch_size=64, lr=1e-2,
                               lambda2=3.0, lr_schedule="cosine", evals=80),
    # the reacher's exported model: seven controller families (training.data.reacher_families) need more
    # data, wider trajectory networks and the fingertip path as input; L_anchored trains the anchored
    # decoding the service returns and L_final the final fingertip feedback speaks of
    # (chosen by exploratory single runs: lambda2 = 3 as for nav2d, Describe over seven families needs
    # L_desc's weight; more data seen fewer times beat less data seen more often at the same step count;
    # lambda3 = 10 on L_final raised verified Adjust most, 30 began to cost Describe)
    # eleven families (the seven controllers and four shaped paths of training.data.reacher_coverage) on
    # the same trajectory budget; L_feasible (lambda4) keeps the returned behaviour one the tracker follows.
    # derived_rates stays off: in a half-size run it tripled L_tau and L_final (rates as differences of
    # decoded angles amplify their errors) and cost verified Adjust; the anchored decoding the service
    # returns derives the change's rates from its angles anyway (nudge.anchoring)
    # augment: half of each batch again in new behaviour styles for the encoder (training.augment), chosen
    # by scratch single runs with a family left out; the leave-one-family-out matrix (python -m training
    # generalization, docs/results.md) measures it. Half rather than all of the batch to keep the
    # pipeline's time. final_point: E_tau's point also moves linearly with where the fingertip ends
    # (training.model), chosen the same way and measured by the same matrix. 20 evaluations: one over the
    # 8500 validation pairs takes ~0.4 s, and the cosine decay's best checkpoint is at or near the last
    ("reacher", "grouped"): dict(trajectories=18000, epochs=40, batch_size=128, lr=3e-3, lr_schedule="cosine",
                                 lambda2=3.0, lambda3=10.0, lambda4=1.0, evals=20, hidden=256,
                                 plane_features=True, final_point=True, losses=LOSS_TERMS + EXTRA_TERMS,
                                 augment=0.5),
}

_TINY = {
    "paper": dict(trajectories=120, epochs=4, batch_size=32, lr=1e-3, evals=4),
    "grouped": dict(trajectories=120, group_size=6, epochs=3, batch_size=64, lr=1e-3, evals=3,
                    losses=LOSS_TERMS + EXTRA_TERMS),
}
_TINY_DOMAIN = {"reacher": dict(hidden=64, plane_features=True, final_point=True), "nav2d": {}}
"""What the tiny runs share with their domain's full grouped model, so tests exercise the same graphs."""


def config(preset: str, domain: str, protocol: str, *, seed: int = 0, progress: bool = True,
           **overrides) -> TrainConfig:
    """The preset's config of (domain, protocol); ``overrides`` (e.g. ``losses=``) replace its fields."""
    if preset not in PRESETS:
        raise ValueError(f"preset is {preset!r}; expected one of {PRESETS}")
    if preset == "tiny":
        base = {**_TINY[protocol], **(_TINY_DOMAIN[domain] if protocol == "grouped" else {})}
    else:
        base = _FULL[(domain, protocol)]
    if preset == "long" and protocol == "paper":
        base = {**base, "epochs": LONG_PAPER_EPOCHS}
    return TrainConfig(domain=domain, protocol=protocol, seed=seed, progress=progress, **{**base, **overrides})
