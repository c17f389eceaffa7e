"""One training run: Adam on the joint loss, the best checkpoint by validation loss kept.

Deterministic for a given config: the seed fixes initialisation and batch order, and the run uses
``cfg.threads`` intra-op threads (CPU kernels give the same result for the same thread count).
"""

from __future__ import annotations

import copy
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import torch
from tqdm import tqdm

from nudge.domains import get_domain
from training.augment import styled_pairs
from training.config import TrainConfig
from training.data.pairs import Pairs
from training.export import context_points
from training.losses import LossWeights, joint_loss, style_loss
from training.metrics import evaluate
from training.model import JointModel, Standardizer
from training.plane import plane_path
from training.recording import Recorder
from training.data.tensors import PairTensors


@dataclass
class RunResult:
    # the config as run
    config: TrainConfig
    # the best checkpoint (lowest validation loss), in eval mode
    model: JointModel
    # optimisation step of the best checkpoint
    best_step: int
    # validation metrics of the best checkpoint
    metrics: dict[str, float]
    # one row per evaluation: step, lr, train_* (mean since the last evaluation) and val_* metrics
    history: list[dict] = field(default_factory=list)
    # wall time of the run
    seconds: float = 0.0
    # how many train / validation pairs and trajectories the run saw
    pairs: dict[str, int] = field(default_factory=dict)


def build_model(cfg: TrainConfig, train: Pairs) -> JointModel:
    domain = get_domain(cfg.domain)
    torch.manual_seed(cfg.seed)
    used = train.trajectories[train.used_trajectories()]
    std = Standardizer.fit(used)
    plane = plane_std = None
    if cfg.plane_features:
        plane, plane_std = plane_path(cfg.domain), Standardizer.fit(domain.plane_path(used))
    return JointModel(domain.layout, domain.vocab, cfg.embedding_dim, std, cfg.hidden, plane, plane_std,
                      cfg.derived_rates, cfg.final_point)


def train(cfg: TrainConfig, train_pairs: Pairs, val_pairs: Pairs, recording: Path | None = None,
          run_name: str = "run") -> RunResult:
    started = time.perf_counter()
    torch.set_num_threads(cfg.threads)
    domain = get_domain(cfg.domain)
    model = build_model(cfg, train_pairs)
    weights = LossWeights.of(cfg)
    tr, va = PairTensors.of(train_pairs, domain.vocab), PairTensors.of(val_pairs, domain.vocab)
    # fused: one kernel updates all parameters; these tiny steps are overhead-bound (~15% faster than foreach)
    opt = torch.optim.Adam(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay, fused=True)
    steps_per_epoch = math.ceil(len(tr) / cfg.batch_size)
    total_steps = cfg.epochs * steps_per_epoch
    eval_every = max(1, total_steps // cfg.evals)
    floor = cfg.lr / 20

    def lr_at(step: int) -> float:
        if cfg.lr_schedule == "constant":
            return cfg.lr
        return floor + 0.5 * (cfg.lr - floor) * (1 + math.cos(math.pi * step / total_steps))

    recorder = Recorder(recording, run_name) if recording is not None else None
    gen = torch.Generator().manual_seed(cfg.seed)
    best_loss, best_state, best_step, best_metrics = math.inf, None, 0, {}
    history: list[dict] = []
    running: dict[str, float] = {}
    seen = 0
    step = 0
    bar = tqdm(total=total_steps, desc=f"train {run_name}", unit="step", leave=False,
               disable=None if cfg.progress else True)  # None: shown on terminals only
    for _ in range(cfg.epochs):
        order = torch.randperm(len(tr), generator=gen)
        for b in range(steps_per_epoch):
            idx = order[b * cfg.batch_size:(b + 1) * cfg.batch_size]
            for g in opt.param_groups:
                g["lr"] = lr_at(step)
            tau1, tau2, words, labels = tr.batch(idx)
            total, terms = joint_loss(model, tau1, tau2, words, labels, weights)
            if cfg.augment:  # a share of the pairs in new behaviour styles, for the encoder and the feedback decoder
                k = max(1, round(cfg.augment * len(idx)))  # the batch's order is random: its first k pairs
                styled, style_terms = style_loss(model, *styled_pairs(tau1[:k], tau2[:k], domain, gen), weights)
                total, terms = total + styled, {**terms, **style_terms}
            opt.zero_grad(set_to_none=True)
            total.backward()
            opt.step()
            step += 1
            seen += 1
            for k, v in {"loss": total, **terms}.items():
                running[k] = running.get(k, 0.0) + float(v.detach())
            if step % eval_every == 0 or step == total_steps:
                val_loss, metrics = evaluate(model, va, weights)
                row = {"step": step, "lr": lr_at(step), **{f"train_{k}": v / seen for k, v in running.items()},
                       **metrics}
                history.append(row)
                running, seen = {}, 0
                if recorder is not None:
                    recorder.scalars(step, "train", {k[6:]: v for k, v in row.items() if k.startswith("train_")})
                    recorder.scalars(step, "val", metrics)
                if val_loss < best_loss:
                    best_loss, best_step, best_metrics = val_loss, step, metrics
                    best_state = copy.deepcopy(model.state_dict())
                bar.set_postfix(val_loss=f"{val_loss:.4g}", mse=f"{metrics['val_pred_mse']:.3g}",
                                ce=f"{metrics['val_desc_ce']:.3g}")
            bar.update(1)
    bar.close()
    model.load_state_dict(best_state)
    model.eval()
    if recorder is not None:
        # the same view the export fixes in the manifest
        used = val_pairs.trajectories[val_pairs.used_trajectories()]
        _, _, points3 = context_points(model, used)
        recorder.points(best_step, points3, domain.final_position(used), domain.display_scale)
        recorder.close()
    return RunResult(cfg, model, best_step, best_metrics, history, time.perf_counter() - started,
                     {"train_pairs": len(train_pairs), "val_pairs": len(val_pairs),
                      "train_trajectories": int(len(train_pairs.used_trajectories())),
                      "val_trajectories": int(len(val_pairs.used_trajectories()))})
