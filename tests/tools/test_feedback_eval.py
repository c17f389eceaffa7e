"""``python -m tools.feedback_eval`` writes its tables from the service's own core: every held-out phrasing
of both domains scored, and the size words' ordering on verified reacher Adjusts."""

import json
import subprocess
import sys
from pathlib import Path

from training.text import phrasings

REPO = Path(__file__).resolve().parents[2]


def test_feedback_eval_writes_its_tables(text_artifacts, tmp_path):
    r = subprocess.run([sys.executable, "-m", "tools.feedback_eval", "--out", str(text_artifacts),
                        "--docs", str(tmp_path)], cwd=REPO, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    out = json.loads((tmp_path / "feedback.json").read_text())
    for domain in ("reacher", "nav2d"):
        cats = out["domains"][domain]["categories"]
        assert cats["all"]["n"] == len(phrasings.load(domain, "heldout"))
        assert 0 <= cats["all"]["direction"] <= cats["all"]["n"]
    g = out["magnitude"]
    assert g["triples"] > 0 and 0 <= g["ordered"] <= g["triples"]
    md = (tmp_path / "feedback.md").read_text()
    assert "| **all** |" in md and "python -m tools.feedback_eval" in md
    assert f"written to {tmp_path / 'feedback.md'}" in r.stdout
