"""Presets: what each program runs, and the long ablation's document."""

import pytest

from training import presets
from training.pipeline import run_ablation


def test_long_preset_only_lengthens_the_paper_protocol():
    for domain in ("nav2d", "reacher"):
        full, long = (presets.config(p, domain, "paper") for p in ("full", "long"))
        assert long.epochs == presets.LONG_PAPER_EPOCHS > full.epochs
        assert (long.lr, long.batch_size, long.trajectories) == (full.lr, full.batch_size, full.trajectories) == (
            1e-4, 32, 2000)
        assert presets.config("long", domain, "grouped") == presets.config("full", domain, "grouped")


@pytest.mark.parametrize("preset", presets.PRESETS)
def test_every_config_a_program_runs_can_be_made(preset):
    """Each program's configs, made without training: a field that needs another (final_point needs
    plane_features) fails here, not twenty minutes into a run."""
    from training import ablation
    from training.data.reacher import DEFAULT
    from training.evaluate import generalization as gen

    made = [presets.config(preset, d, p) for d in ("nav2d", "reacher") for p in ("grouped", "paper")]
    made += list(ablation.configs(preset, 0, False).values())
    made += [gen.held_out_config(preset, f, 0, False) for f in DEFAULT] + [gen.before_config(preset, 0, False)]
    assert len(made) == 4 + len(presets.ABLATIONS) + len(DEFAULT) + 1
    assert presets.config(preset, "reacher", "grouped").final_point
    assert not gen.before_config("full", 0, False).final_point  # the single expert's encoder as it was


def test_ablation_writes_its_table_into_docs(tmp_path):
    table = run_ablation(tmp_path / "out", "tiny", seed=0, workers=1, progress=False, docs_dir=tmp_path / "docs")
    doc = (tmp_path / "docs" / "ablation_tiny.md").read_text()
    assert "python -m training ablation --preset tiny --seed 0" in doc and table in doc
    assert [name for name in presets.ABLATIONS if f"| {name} |" in doc] == list(presets.ABLATIONS)
