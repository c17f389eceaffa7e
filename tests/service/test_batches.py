"""Batched Encode, Adjust, Describe and Extrapolate over a real socket: one call with a leading batch
dimension answers what single calls answer, item by item; the batch limit is reported and enforced."""

from __future__ import annotations

import grpc
import numpy as np
import pytest

from clients.client import NudgeClient, NudgeClientError
from tests.support.rpc import example

TOL = 1e-4  # onnxruntime may pick other kernels for another batch size: float32 rounding, not a new answer


@pytest.fixture(scope="module")
def client(server):
    with NudgeClient(server.target) as c:
        yield c


def batch(n: int = 3) -> np.ndarray:
    x = example("reacher")
    return np.stack([x + np.float32(0.01 * i) * np.array([1, -1, 0, 0], np.float32) for i in range(n)])


def test_adjust_batch_matches_single_calls_item_by_item(client):
    # a text repeated: its items share one built feedback (service.transport.messages.Memo), the other not
    xs, texts = batch(4), ["reach higher", "move right", "reach higher", "move left"]
    rs = client.adjust_batch(xs, texts, verify=True)
    assert len(rs) == len(xs)
    for x, text, r in zip(xs, texts, rs):
        one = client.adjust(x, text, verify=True)
        assert r.text == one.text
        np.testing.assert_allclose(r.trajectory, one.trajectory, atol=TOL)
        np.testing.assert_allclose(r.point_after, one.point_after, atol=TOL)
        assert r.verification.passed == one.verification.passed
        assert r.familiarity.familiar == one.familiarity.familiar


def test_one_feedback_serves_every_item(client):
    rs = client.adjust_batch(batch(4), "reach higher")
    assert [r.text for r in rs] == ["reach higher"] * 4


def test_describe_and_extrapolate_and_encode_batches(client):
    xs = batch()
    afters = np.stack([client.adjust(x, "move right").trajectory for x in xs])
    ds = client.describe_batch(xs, afters)
    assert [d.text for d in ds] == [client.describe(x, a).text for x, a in zip(xs, afters)]
    es = client.extrapolate_batch(xs, "move right", lambdas=[0.0, 1.0, 2.0], verify=True)
    one = client.extrapolate(xs[1], "move right", lambdas=[0.0, 1.0, 2.0], verify=True)
    assert len(es) == 3 and all(len(e.steps) == 3 for e in es)
    for a, b in zip(es[1].steps, one.steps):
        np.testing.assert_allclose(a.trajectory, b.trajectory, atol=TOL)
        assert a.verification.passed == b.verification.passed
    points = client.encode_trajectories(xs)
    np.testing.assert_allclose(points[2].embedding, client.encode_trajectory(xs[2]).embedding, atol=TOL)
    fbs = client.encode_feedbacks(["move right", "reach higher"])
    np.testing.assert_allclose(fbs[1].embedding, client.encode_feedback("reach higher").embedding, atol=TOL)


def test_batch_limits_are_reported_and_enforced(client):
    limit = client.info().limits.max_batch
    assert limit == 64
    with pytest.raises(NudgeClientError) as e:
        client.adjust_batch(np.repeat(batch(1), limit + 1, axis=0), "reach higher")
    assert e.value.code == grpc.StatusCode.INVALID_ARGUMENT and f"expected 1 to {limit}" in e.value.details
    with pytest.raises(NudgeClientError) as e:
        client.adjust_batch(batch(3), ["reach higher", "move right"])
    assert e.value.code == grpc.StatusCode.INVALID_ARGUMENT and "expected one for all or 3" in e.value.details
    bad = batch(3)
    bad[1, 5, 0] = np.nan
    with pytest.raises(NudgeClientError) as e:
        client.adjust_batch(bad, "reach higher")
    assert e.value.code == grpc.StatusCode.INVALID_ARGUMENT and "trajectory[1]" in e.value.details
    assert client.echo(b"still serving") == b"still serving"


def test_max_batch_flag(artifacts, start_server):
    server = start_server(artifacts, "--max-batch", "2")
    with NudgeClient(server.target) as c:
        assert c.info().limits.max_batch == 2
        assert len(c.adjust_batch(batch(2), "reach higher")) == 2
        with pytest.raises(NudgeClientError, match="expected 1 to 2"):
            c.adjust_batch(batch(3), "reach higher")
