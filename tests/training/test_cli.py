"""``python -m training all --preset tiny`` end to end, in a temporary directory."""

import subprocess
import sys
from pathlib import Path

from nudge.manifest import load

REPO = Path(__file__).resolve().parents[2]


def test_cli_all_tiny(tmp_path):
    out, docs = tmp_path / "artifacts", tmp_path / "docs"
    run = subprocess.run([sys.executable, "-m", "training", "all", "--preset", "tiny", "--out", str(out),
                          "--docs", str(docs), "--no-progress"], cwd=REPO, capture_output=True, text=True,
                         timeout=240)
    assert run.returncode == 0, run.stderr[-3000:]
    assert "Ablation" in run.stdout and "Stage times" in run.stdout
    for domain in ("nav2d", "reacher"):
        m = load(out / domain)
        assert m.training["config"]["protocol"] == "grouped"
    text = (docs / "results.md").read_text()
    assert "Without L_align" in text and "fig6_reacher_extrapolation.png" in text
    for fig in ("fig3_nav2d_predictions.png", "fig6_reacher_extrapolation.png", "ablation_curves.png"):
        assert (docs / "figures" / fig).stat().st_size > 1000
    rrd = out / "nav2d" / "training.rrd"
    verify = subprocess.run([str(Path(sys.executable).parent / "rerun"), "rrd", "verify", str(rrd)],
                            capture_output=True, text=True, timeout=120)
    assert verify.returncode == 0, verify.stderr
    show = subprocess.run([sys.executable, "-m", "training", "show", "--out", str(out)], cwd=REPO,
                          capture_output=True, text=True, timeout=60)
    assert show.returncode == 0 and "val_desc_ce" in show.stdout
