"""``python -m training generalization`` end to end (tiny preset), and training.evaluate.behaviour.score on a
tiny trained model."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from training.data.reacher import DEFAULT
from training.evaluate.generalization import BUDGETS

REPO = Path(__file__).resolve().parents[2]
SCORE_FIELDS = ("describe_accuracy", "describe_within_one", "adjust_pass", "max_start_error", "pairs")


def _check_scores(s: dict, where: str) -> None:
    for k in SCORE_FIELDS:
        assert k in s, f"{where}: {k} missing"
    assert 0.0 <= s["describe_accuracy"] <= 1.0, where
    assert 0.0 <= s["describe_within_one"] <= 1.0 and s["describe_within_one"] >= s["describe_accuracy"], where
    assert s["pairs"] > 0, where


def test_generalization_program(tmp_path):
    docs = tmp_path / "docs"
    r = subprocess.run([sys.executable, "-m", "training", "generalization", "--preset", "tiny", "--docs", str(docs),
                        "--out", str(tmp_path / "out"), "--workers", "2", "--no-progress"], cwd=REPO,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    matrix, _, errors = r.stdout.partition("### Error prediction, leave one family out")
    rows = [line for line in matrix.splitlines() if line.startswith("| ")]
    named = [line.split("|")[1].strip() for line in rows]
    for family in DEFAULT:
        assert named.count(family) == 1, f"{family} rows in the table: {named.count(family)}\n{r.stdout}"
    # the error prediction's tables: Describe, Adjust, all answers, one row per family each
    error_rows = [line.split("|")[1].strip() for line in errors.splitlines() if line.startswith("| ")]
    for family in DEFAULT:
        assert error_rows.count(family) == 3, f"{family} rows in the error tables: {error_rows}"
    assert str(tmp_path / "out" / "generalization.json") in r.stdout
    summary = json.loads((docs / "generalization.json").read_text())
    assert summary == json.loads((tmp_path / "out" / "generalization.json").read_text())
    assert summary["preset"] == "tiny" and summary["workers"] == 2  # the worker pool is exercised here
    loo = summary["leave_one_out"]
    assert [row["family"] for row in loo] == list(DEFAULT)
    for row in loo:
        for side in ("held_out", "validation"):
            assert set(row[side]) == {"anchored", "plain"}
            for mode in ("anchored", "plain"):
                _check_scores(row[side][mode], f"{row['family']} {side} {mode}")
            assert row[side]["anchored"]["max_start_error"] == 0.0, f"{row['family']} {side}"
            assert row[side]["plain"]["max_start_error"] > 0.0, f"{row['family']} {side}"
        # the held-out test set holds the held-out family only, scored up to the tiny budget's limit
        assert row["held_out"]["anchored"]["pairs"] == BUDGETS["tiny"].limit
        # the same pairs' answers, scored by a predictor calibrated on the run's own validation answers
        e = row["error_prediction"]
        assert e["held_out"]["describe"]["all"]["predictor"]["n"] == BUDGETS["tiny"].limit
        assert set(e["held_out"]["describe"]) == {"all", row["family"]}
        assert e["calibration"]["describe"]["answers"] > 0


@pytest.fixture(scope="module")
def tiny_reacher():
    from training import presets
    from training.pipeline import data_for
    from training.train import train

    cfg = presets.config("tiny", "reacher", "grouped", progress=False)
    train_pairs, val_pairs = data_for(cfg)
    return train(cfg, train_pairs, val_pairs).model, val_pairs


def test_behaviour_score_anchored_starts_where_the_caller_starts(tiny_reacher):
    from training.evaluate.behaviour import Scores, score

    model, val = tiny_reacher
    out = score(model, "reacher", val, limit=30)
    assert set(out) == {"anchored", "plain"}
    a, p = out["anchored"], out["plain"]
    assert isinstance(a, Scores) and isinstance(p, Scores)
    assert a.pairs == p.pairs == min(30, len(val))
    assert a.max_start_error == 0.0
    assert p.max_start_error > 0.0
    # Describe does not depend on the decoding
    assert a.describe_accuracy == p.describe_accuracy and 0.0 <= a.describe_accuracy <= 1.0
    for s in (a, p):
        assert 0.0 <= s.adjust_pass <= 1.0 and math.isfinite(s.stay_median_error)
        assert s.to_json()["max_start_error"] == s.max_start_error
    # the correction in execution only adds passes, and runs on the anchored answers the service returns
    assert a.adjust_pass <= a.adjust_pass_corrected <= 1.0 and math.isnan(p.adjust_pass_corrected)
    # an answer the tracker did not follow never passes
    for s in (a, p):
        assert 0.0 <= s.tracking_failures <= 1.0 and s.adjust_pass <= 1.0 - s.tracking_failures
    # the reconstruction is the same model's D(E(tau)) for both: same number
    assert a.reconstruction_median_error == p.reconstruction_median_error
