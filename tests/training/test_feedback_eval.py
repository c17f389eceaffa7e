"""The free-text evaluation: the phrasings files hold what the issue asks (>= 300 per domain, labelled,
split), and ``python -m training feedback-eval`` writes its tables from the service's own core."""

import json
import subprocess
import sys
from collections import Counter

import pytest

from training.text import phrasings
from training.text.calibration import encoder_phrases


@pytest.mark.parametrize("domain", ["reacher", "nav2d"])
def test_the_phrasings_are_enough_labelled_and_split(domain):
    rows = phrasings.load(domain)
    assert len(rows) >= 300 and len({p.text for p in rows}) == len(rows)
    splits = Counter(p.split for p in rows)
    assert splits["tune"] > 50 and splits["heldout"] > 150
    assert {"typos", "politeness", "hedges", "corrections", "two clauses", "LLM agent", "needs context"} <= {
        p.category for p in rows}
    assert all(p.size in ("small", "plain", "large", "mixed") for p in rows)


def test_calibration_reads_tune_rows_only():
    heldout = {" ".join(p.text.lower().split()) for p in phrasings.load("reacher", "heldout")}
    tuned = encoder_phrases()
    assert tuned and all(phrase not in heldout for phrase, _ in tuned)


def test_feedback_eval_writes_its_tables(text_artifacts, tmp_path):
    r = subprocess.run([sys.executable, "-m", "training", "feedback-eval", "--out", str(text_artifacts),
                        "--docs", str(tmp_path)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    out = json.loads((tmp_path / "feedback.json").read_text())
    for domain in ("reacher", "nav2d"):
        cats = out["domains"][domain]["categories"]
        assert cats["all"]["n"] == len(phrasings.load(domain, "heldout"))
        assert 0 <= cats["all"]["direction"] <= cats["all"]["n"]
    g = out["magnitude"]
    assert g["triples"] > 0 and 0 <= g["ordered"] <= g["triples"]
    md = (tmp_path / "feedback.md").read_text()
    assert "| **all** |" in md and "python -m training feedback-eval" in md
