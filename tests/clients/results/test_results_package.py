"""clients.results as callers import it: every public name from the package, and every field of the answers
read into a result (the fields left unread are named here, with why)."""

from __future__ import annotations

import dataclasses

import pytest

import clients.results as R
from nudge.v1 import nudge_pb2 as pb

PUBLIC = ("Info", "DomainInfo", "Limits", "StateField", "WordGroup", "info_of", "Familiarity", "FamiliarityCalibration",
          "Understanding", "ParsedFeedback", "ClauseReading", "FeedbackReading", "PATH_NAMES", "feedback_of",
          "reading_of", "VerificationResult", "verification_of", "EncodeResult", "encode_of", "AdjustResult",
          "adjust_of", "GroupDistribution", "DescribeResult", "describe_of", "ExtrapolationStep", "ExtrapolateResult",
          "extrapolate_of", "Point2", "as_json")
"""What ``from clients.results import X`` offered when it was one module."""
ASKS = ("Ask", "Realization", "LabelLambda", "StepSize", "ask_of", "realization_of")
"""The structured ask's names (clients/results/ask.py)."""

READS = [(pb.InfoResponse, R.Info), (pb.DomainInfo, R.DomainInfo), (pb.Limits, R.Limits),
         (pb.StateField, R.StateField), (pb.WordGroup, R.WordGroup),
         (pb.FamiliarityCalibration, R.FamiliarityCalibration), (pb.Familiarity, R.Familiarity),
         (pb.FeedbackUnderstanding, R.Understanding), (pb.ParsedFeedback, R.ParsedFeedback),
         (pb.FeedbackReading, R.FeedbackReading), (pb.FeedbackClauseReading, R.ClauseReading),
         (pb.Verification, R.VerificationResult), (pb.EncodeResponse, R.EncodeResult),
         (pb.AdjustResponse, R.AdjustResult), (pb.GroupDistribution, R.GroupDistribution),
         (pb.DescribeResponse, R.DescribeResult), (pb.ExtrapolationStep, R.ExtrapolationStep),
         (pb.ExtrapolateResponse, R.ExtrapolateResult), (pb.Ask, R.Ask), (pb.Realization, R.Realization),
         (pb.LabelLambda, R.LabelLambda), (pb.StepSize, R.StepSize)]
RENAMED = {"lambda": "lam"}  # a Python keyword
UNREAD = {
    # a batched answer becomes one result per item (NudgeClient's *_batch methods)
    "EncodeResponse": {"items"}, "AdjustResponse": {"items"}, "DescribeResponse": {"items"},
    "ExtrapolateResponse": {"items"},
    # the answer's own ParsedFeedback carries the label's words
    "FeedbackReading": {"words"},
    # not read by the client today
    "FeedbackUnderstanding": {"encoder_model"},
    "Limits": {"max_feedback_chars", "max_concurrent_rpcs", "recording_allowed"},
}


@pytest.mark.parametrize("name", PUBLIC + ASKS)
def test_every_public_name_is_importable_from_the_package(name):
    assert hasattr(R, name) and name in R.__all__


def test_all_names_only_what_the_package_has():
    assert [n for n in R.__all__ if not hasattr(R, n)] == []


@pytest.mark.parametrize("message, result", READS, ids=[m.DESCRIPTOR.name for m, _ in READS])
def test_every_wire_field_reaches_a_result(message, result):
    wire = {RENAMED.get(f.name, f.name) for f in message.DESCRIPTOR.fields}
    fields = {f.name for f in dataclasses.fields(result)}
    assert wire - fields == UNREAD.get(message.DESCRIPTOR.name, set())


def test_results_are_frozen():
    for _, result in READS:
        assert result.__dataclass_params__.frozen, result.__name__
