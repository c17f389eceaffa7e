"""Scoring a model pair by pair on the unseen families (training.evaluate.unseen), served from its export."""

from __future__ import annotations

import numpy as np
import torch

from nudge.domains import REACHER
from training.data.reacher_unseen import unseen_pairs
from training.evaluate.served_model import ServedModel
from training.evaluate.unseen import score_pairs, score_unseen, summarize


def test_records_hold_the_inputs_and_the_outcomes(artifacts):
    model = ServedModel(artifacts / "reacher")
    pairs = unseen_pairs("waypoint", 2)
    r = score_pairs(model, pairs, "waypoint", limit=20)
    n = len(r.family)
    assert n == 20 and set(r.family) == {"waypoint"}
    assert r.first.shape == r.second.shape == r.adjusted.shape == (n, 51, 4)
    # each record's inputs are one of the family's pairs, with its label
    keys = {(a.tobytes(), b.tobytes()): tuple(lab) for a, b, lab in
            zip(pairs.trajectories[pairs.first], pairs.trajectories[pairs.second], pairs.labels)}
    for a, b, lab in zip(r.first, r.second, r.label):
        assert keys[(a.tobytes(), b.tobytes())] == tuple(lab)
    np.testing.assert_array_equal(r.describe_ok, (r.described == r.label).all(axis=1))
    # a pair of tau with itself is "stay": no Adjust is judged for it
    stay = (r.label == 1).all(axis=1)
    np.testing.assert_array_equal(r.stay, stay)
    assert not r.adjust_ok[stay].any()
    # the served (anchored) Adjust starts where tau_1 starts
    np.testing.assert_allclose(r.adjusted[:, 0], r.first[:, 0], atol=1e-6)


def test_describe_matches_the_model_run_by_hand(artifacts):
    model = ServedModel(artifacts / "reacher")
    r = score_pairs(model, unseen_pairs("near_base", 1), "near_base", limit=10)
    with torch.no_grad():
        delta = model.trajectory_encoder(torch.from_numpy(r.second)) - model.trajectory_encoder(torch.from_numpy(r.first))
        probs = model.feedback_decoder(delta).numpy()
    named = np.stack([probs[:, s].argmax(axis=1) for s in REACHER.vocab.slices], axis=1)
    np.testing.assert_array_equal(named, r.described)


def test_per_family_summaries_count_what_the_records_say(artifacts):
    model = ServedModel(artifacts / "reacher")
    scores, records = score_unseen(model, families=("long_way", "wobbly"), groups=1, limit=17)
    assert list(scores) == ["long_way", "wobbly"] and len(records.family) == 34
    for f, s in scores.items():
        r = records.of(f)
        assert s.pairs == 17
        assert s.describe_accuracy == r.describe_ok.mean()
        assert s.adjust_pass == r.adjust_ok[~r.stay].mean()
        assert s.adjust_pass_corrected == r.corrected_ok[~r.stay].mean()
        assert (r.corrected_ok >= r.adjust_ok).all() and not r.corrected_ok[r.stay].any()
        assert s == summarize(r)


def test_the_page_names_its_command_and_every_family(artifacts, tmp_path):
    from training.data.reacher_unseen import UNSEEN
    from training.evaluate.unseen import page

    model = ServedModel(artifacts / "reacher")
    scores, records = score_unseen(model, families=("near_base",), groups=1, limit=5)
    runs = {"now": {"model_version": "m1", "groups": 1, "limit": 5,
                    "families": {f: s.to_json() for f, s in scores.items()}, "all": summarize(records).to_json()}}
    text = page(runs, with_before=False)
    assert "python -m training unseen --models MODELS --docs docs" in text and "(m1)" in text
    assert "| near_base | 5 |" in text and "| all | 5 |" in text
    assert len(UNSEEN) >= 10
