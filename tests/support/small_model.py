"""A reacher model small enough to train inside a test (about 15 s on one core) and good enough that its
verified Adjusts pass: the tiny preset's numbers mean nothing (``training.presets``), and a test of what an
agent gets back from "reach higher" needs a model that reaches higher.

The settings are the tiny preset's graph (so the same export path runs) with the full reacher model's
optimizer and loss weights, on more data for more epochs. At seed 0 "reach higher" from the built-in
example passes its verification (tests/clients/test_mcp.py asserts it).
"""

from __future__ import annotations

import shutil
from pathlib import Path

from training import presets
from training.data.reacher_families import FAMILIES
from training.pipeline import export_dir, train_and_export

SMALL_REACHER = dict(trajectories=1500, group_size=10, epochs=10, lr=3e-3, lr_schedule="cosine", lambda2=3.0,
                     lambda3=10.0, behaviours=tuple(FAMILIES))
"""Overrides of the tiny grouped reacher config (see the module docstring); the seven controller families
only: 1500 trajectories shared with the shaped-path families left "reach higher" short of passing."""


def small_artifacts(out: Path, tiny: Path, seed: int = 0) -> Path:
    """``out`` holding the small reacher model and ``tiny``'s nav2d one (the server loads both domains)."""
    cfg = presets.config("tiny", "reacher", "grouped", seed=seed, progress=False, **SMALL_REACHER)
    train_and_export(cfg, export_dir(out, cfg))
    shutil.copytree(tiny / "nav2d", out / "nav2d")
    return out
