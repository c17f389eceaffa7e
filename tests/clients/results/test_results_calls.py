"""Each call's answer as the client reports it (Encode, Adjust, Describe, Extrapolate): arrays as float32,
the nested results built, and what an older server leaves unset read as its documented default."""

from __future__ import annotations

import numpy as np

from clients.arrays import to_tensor
from clients.results.adjust import AdjustResult, adjust_of
from clients.results.describe import DescribeResult, describe_of
from clients.results.encode import EncodeResult, encode_of
from clients.results.extrapolate import ExtrapolateResult, extrapolate_of
from nudge.familiarity import Familiarity
from nudge.v1 import nudge_pb2 as pb

TRAJECTORY = np.arange(8, dtype=np.float32).reshape(4, 2)
FEEDBACK = pb.ParsedFeedback(text="move up", words=[pb.GroupWord(group="x", word="none"),
                                                    pb.GroupWord(group="y", word="up")])


def point(v: float) -> pb.Tensor:
    return to_tensor(np.full(3, v))


def test_encode_a_trajectory_and_a_feedback():
    t = encode_of(pb.EncodeResponse(domain="reacher", embedding=point(1.0), familiarity=pb.Familiarity(familiar=True)))
    assert isinstance(t, EncodeResult) and t.domain == "reacher" and t.embedding.tolist() == [1.0, 1.0, 1.0]
    assert t.feedback is None and t.reading is None and isinstance(t.familiarity, Familiarity)
    f = encode_of(pb.EncodeResponse(domain="reacher", embedding=point(2.0), feedback=FEEDBACK,
                                    reading=pb.FeedbackReading(label_text="move up")))
    assert f.feedback.text == "move up" and f.reading.label_text == "move up" and f.familiarity is None


def test_adjust():
    r = adjust_of(pb.AdjustResponse(
        domain="nav2d", trajectory=to_tensor(TRAJECTORY), feedback=FEEDBACK, point_before=point(0.0),
        point_after=point(1.0), verification=pb.Verification(passed=True), recording="adjust/a.rrd",
        decoding=pb.DECODING_ANCHORED))
    assert isinstance(r, AdjustResult) and r.domain == "nav2d" and r.trajectory.dtype == np.float32
    assert np.array_equal(r.trajectory, TRAJECTORY) and r.point_after.tolist() == [1.0, 1.0, 1.0]
    assert r.verification.passed and r.recording == "adjust/a.rrd" and r.decoding == "anchored"
    assert r.text == "move up" and r.words == (("x", "none"), ("y", "up"))


def test_adjust_from_an_older_server():
    r = adjust_of(pb.AdjustResponse(domain="reacher", trajectory=to_tensor(TRAJECTORY), feedback=FEEDBACK,
                                    point_before=point(0.0), point_after=point(1.0)))
    assert (r.verification, r.recording, r.familiarity, r.reading, r.decoding) == (None, None, None, None, "plain")


def test_describe():
    r = describe_of(pb.DescribeResponse(
        domain="reacher", text="move up", feedback=FEEDBACK, confidence=0.72, point_before=point(0.0),
        point_after=point(1.0), familiarity_after=pb.Familiarity(familiar=False),
        distributions=[pb.GroupDistribution(group="y", words=["down", "none", "up"], probabilities=[0.1, 0.1, 0.8])]))
    assert isinstance(r, DescribeResult) and (r.text, r.confidence, r.recording) == ("move up", 0.72, None)
    (d,) = r.distributions
    assert d.group == "y" and d.words == ("down", "none", "up") and d.probabilities.dtype == np.float32
    assert np.allclose(d.probabilities, [0.1, 0.1, 0.8])
    assert r.familiarity_before is None and r.familiarity_after.familiar is False


def test_extrapolate_in_request_order():
    steps = []
    for lam in (-1.0, 0.5, 2.0):
        s = pb.ExtrapolationStep(trajectory=to_tensor(TRAJECTORY * lam), point=point(lam),
                                 final_position=pb.Point2(x=lam, y=0.0))
        setattr(s, "lambda", lam)
        steps.append(s)
    steps[1].verification.passed = True
    r = extrapolate_of(pb.ExtrapolateResponse(domain="reacher", feedback=FEEDBACK, steps=steps,
                                              decoding=pb.DECODING_PLAIN, recording="extrapolate/e.rrd"))
    assert isinstance(r, ExtrapolateResult) and r.lambdas == (-1.0, 0.5, 2.0)
    assert [s.final_position for s in r.steps] == [(-1.0, 0.0), (0.5, 0.0), (2.0, 0.0)]
    assert [s.verification is not None for s in r.steps] == [False, True, False]
    assert np.array_equal(r.steps[2].trajectory, TRAJECTORY * 2.0) and r.steps[0].point.tolist() == [-1.0] * 3
    assert (r.decoding, r.recording, r.familiarity, r.reading) == ("plain", "extrapolate/e.rrd", None, None)
