"""The programs: train-and-export one domain, and the whole pipeline (``python -m training all``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from training import presets
from training.config import TrainConfig
from training.data import Pairs, make_pairs, split
from training.export import export
from training.train import RunResult, train

RECORDING = "training.rrd"
"""The run's Rerun recording, written beside its exported artifacts."""


def data_for(cfg: TrainConfig) -> tuple[Pairs, Pairs]:
    """Generate a config's pairs and split them; seeded by ``cfg.seed`` and nothing else."""
    rng = np.random.default_rng([cfg.seed, 0])
    pairs = make_pairs(cfg.domain, cfg.protocol, cfg.trajectories, rng, group_size=cfg.group_size,
                       progress=cfg.progress)
    return split(pairs, cfg.val_fraction, np.random.default_rng([cfg.seed, 1]))


def train_and_export(cfg: TrainConfig, directory: Path, data: tuple[Pairs, Pairs] | None = None,
                     extra_metrics: dict | None = None) -> RunResult:
    """Train ``cfg``, record the run to ``directory/training.rrd`` and export the best checkpoint there."""
    directory = Path(directory)
    train_pairs, val_pairs = data if data is not None else data_for(cfg)
    result = train(cfg, train_pairs, val_pairs, recording=directory / RECORDING,
                   run_name=f"{cfg.domain}-{cfg.protocol}")
    export(result.model, directory, domain_name=cfg.domain,
           training={"config": cfg.to_json(), "best_step": result.best_step, **result.pairs,
                     "seconds": round(result.seconds, 2)},
           metrics={**result.metrics, **(extra_metrics or {})},
           validation_trajectories=val_pairs.trajectories[val_pairs.used_trajectories()])
    return result


def build_artifacts(out_dir: Path, domains=("reacher", "nav2d"), preset: str = "tiny", seed: int = 0) -> dict[str, Path]:
    """Generate data, train (better protocol) and export each domain into ``out_dir/<domain>/``."""
    out_dir = Path(out_dir)
    paths = {}
    for domain in domains:
        cfg = presets.config(preset, domain, "grouped", seed=seed, progress=False)
        train_and_export(cfg, out_dir / domain)
        paths[domain] = out_dir / domain
    return paths
