"""The free-text phrasings files hold what the reader is measured on (>= 300 per domain, labelled, split),
and calibration reads their tune rows only."""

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
