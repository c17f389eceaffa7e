"""A reacher model small enough to train inside a test (about 15 s on one core) and good enough that its
verified Adjusts pass: the tiny preset's numbers mean nothing (``training.presets``), and a test of what an
agent gets back from "reach higher" needs a model that reaches higher.

The settings are the tiny preset's graph (so the same export path runs) with the full reacher model's
optimizer and loss weights, on more data for more epochs. At seed 0 "reach higher" from the built-in
example moves the fingertip 2.2 cm at 14 degrees (45 passes); seed 1: 2.0 cm at 22, seed 2: 3.8 cm at 22.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from training import presets
from training.pipeline import export_dir, train_and_export

SMALL_REACHER = dict(trajectories=1500, group_size=10, epochs=10, lr=3e-3, lr_schedule="cosine", lambda2=3.0,
                     lambda3=10.0)
"""Overrides of the tiny grouped reacher config (see the module docstring)."""


def small_artifacts(out: Path, tiny: Path, seed: int = 0) -> Path:
    """``out`` holding the small reacher model and ``tiny``'s nav2d one (the server loads both domains)."""
    cfg = presets.config("tiny", "reacher", "grouped", seed=seed, progress=False, **SMALL_REACHER)
    train_and_export(cfg, export_dir(out, cfg))
    shutil.copytree(tiny / "nav2d", out / "nav2d")
    return out
