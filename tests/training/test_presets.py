"""Presets: what each program runs, and the long ablation's document."""

from training import presets
from training.pipeline import run_ablation


def test_long_preset_only_lengthens_the_paper_protocol():
    for domain in ("nav2d", "reacher"):
        full, long = (presets.config(p, domain, "paper") for p in ("full", "long"))
        assert long.epochs == presets.LONG_PAPER_EPOCHS > full.epochs
        assert (long.lr, long.batch_size, long.trajectories) == (full.lr, full.batch_size, full.trajectories) == (
            1e-4, 32, 2000)
        assert presets.config("long", domain, "grouped") == presets.config("full", domain, "grouped")


def test_ablation_writes_its_table_into_docs(tmp_path):
    table = run_ablation(tmp_path / "out", "tiny", seed=0, workers=1, progress=False, docs_dir=tmp_path / "docs")
    doc = (tmp_path / "docs" / "ablation_tiny.md").read_text()
    assert "python -m training ablation --preset tiny --seed 0" in doc and table in doc
    assert [name for name in presets.ABLATIONS if f"| {name} |" in doc] == list(presets.ABLATIONS)
