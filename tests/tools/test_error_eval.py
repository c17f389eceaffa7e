"""tools.error_eval: an export's error predictor on the unseen families, from the command line."""

from __future__ import annotations

import contextlib
import io
import json

from training.data.reacher_unseen import UNSEEN
from tools.error_eval import main


def test_it_scores_every_unseen_family_with_the_exported_predictor(artifacts, tmp_path):
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(["--models", str(artifacts), "--groups", "1", "--limit", "5", "--json", str(tmp_path / "e.json"),
                     "--markdown", str(tmp_path / "e.md")])
    assert code == 0
    result = json.loads((tmp_path / "e.json").read_text())
    assert set(result["unseen"]) == set(UNSEEN)
    for family, ev in result["unseen"].items():
        both = ev["describe"]["all"]
        assert both["predictor"]["n"] == both["familiarity_flag"]["n"] == 5, family
        assert 0 <= ev["answers"]["predictor"]["wrong_not_flagged"] <= ev["answers"]["predictor"]["wrong"], family
    text = (tmp_path / "e.md").read_text()
    assert text == out.getvalue().rstrip("\n") + "\n" or text in out.getvalue()
    for family in UNSEEN:
        assert f"| {family} |" in text


def test_a_directory_without_a_reacher_model_is_named(tmp_path):
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        assert main(["--models", str(tmp_path)]) == 2
    assert "expected a directory holding reacher/manifest.json" in err.getvalue()
