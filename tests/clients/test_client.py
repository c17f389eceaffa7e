"""NudgeClient against a real server process: every method returns typed results, errors carry codes."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import grpc
import numpy as np
import pytest
from google.protobuf.message import Message

from clients import results as R
from clients.client import NudgeClient, NudgeClientError
from clients.examples import example_trajectory
from nudge.domains import DOMAINS, NAV2D, REACHER
from service.verify import verify


@pytest.fixture(scope="module")
def target(server) -> str:
    """Address of the session's real server process (tests/conftest.py)."""
    return server.address


@pytest.fixture(scope="module")
def client(target):
    with NudgeClient(target, timeout=30.0) as c:
        yield c


def no_protobuf(value, where="result"):
    """Walk a result: only dataclasses, tuples, dicts, numpy arrays and plain values, never a message."""
    assert not isinstance(value, Message), f"{where} is a protobuf {type(value).__name__}"
    if dataclasses.is_dataclass(value):
        assert type(value).__dataclass_params__.frozen, f"{where}: {type(value).__name__} is not frozen"
        for f in dataclasses.fields(value):
            no_protobuf(getattr(value, f.name), f"{where}.{f.name}")
    elif isinstance(value, (tuple, list)):
        for i, v in enumerate(value):
            no_protobuf(v, f"{where}[{i}]")
    elif isinstance(value, dict):
        for k, v in value.items():
            no_protobuf(v, f"{where}[{k!r}]")
    else:
        assert value is None or isinstance(value, (str, bytes, bool, int, float, np.ndarray)), \
            f"{where} is a {type(value).__name__}"


def test_info_describes_every_domain(client):
    info = client.info()
    no_protobuf(info)
    assert isinstance(info, R.Info) and info.default_domain == REACHER.name
    assert {d.name for d in info.domains} == set(DOMAINS)
    for name, domain in DOMAINS.items():
        d = info.domain(name)
        assert d.state_shape == domain.layout.shape
        assert d.state_fields == domain.layout.fields
        assert d.word_groups == domain.vocab.groups
        assert d.embedding_dim > 0 and len(d.model_sha256) == 64 and d.model_version.startswith(name)
    assert info.limits.max_lambdas >= 1 and info.limits.max_abs_lambda > 0
    with pytest.raises(KeyError, match="not served"):
        info.domain("cartpole")


def test_health_is_serving(client):
    assert client.health() == "SERVING"
    assert client.health("nudge.v1.Nudge") == "SERVING"


def test_encode(client):
    dim = client.info().domain("reacher").embedding_dim
    p = client.encode_trajectory(example_trajectory("reacher"))
    assert isinstance(p, R.EncodeResult) and p.domain == "reacher" and p.feedback is None
    assert p.embedding.shape == (dim,) and p.embedding.dtype == np.float32
    f = client.encode_feedback("reach higher")
    assert f.embedding.shape == (dim,) and f.feedback.as_dict() == {"x": "none", "y": "up"}
    assert f.feedback.text == "reach higher"
    no_protobuf(p), no_protobuf(f)


def test_adjust_is_the_decoded_sum_of_point_and_feedback(client):
    tau = example_trajectory("reacher")
    r = client.adjust(tau, "move a bit to the left")
    no_protobuf(r)
    assert r.trajectory.shape == REACHER.layout.shape and r.trajectory.dtype == np.float32
    assert r.words == (("x", "left"), ("y", "none")) and r.text == "move left"
    assert r.verification is None and r.recording is None
    np.testing.assert_allclose(r.point_before, client.encode_trajectory(tau).embedding, atol=1e-5)
    # "a bit" is the small size: half the plain step's vector (nudge.text.sizes), as Encode of the text says
    assert r.reading.lam == 0.5 and r.reading.size_words == ("a bit",) and r.reading.path == "rules"
    np.testing.assert_allclose(r.point_after - r.point_before, 0.5 * client.encode_feedback("move left").embedding,
                               atol=1e-5)
    np.testing.assert_allclose(r.point_after - r.point_before,
                               client.encode_feedback("move a bit to the left").embedding, atol=1e-5)


def test_adjust_verified_and_recorded(client, server):
    r = client.adjust(example_trajectory("reacher"), "reach higher", verify=True, record=True)
    no_protobuf(r)
    v = r.verification
    assert isinstance(v, R.VerificationResult) and v.summary
    assert v.realized.shape == REACHER.layout.shape
    assert v.actions.shape == (REACHER.layout.length - 1, 2) and np.abs(v.actions).max() <= 1.0
    assert v.requested_direction is not None and v.realized_change is not None
    np.testing.assert_allclose(np.subtract(v.realized_final, v.original_final), v.realized_change, atol=1e-6)
    # the service's verifier, run here on the same decoded trajectory (MuJoCo is deterministic)
    want = verify(REACHER, example_trajectory("reacher"), r.trajectory, REACHER.parse("reach higher"))
    assert (v.passed, v.direction_ok, v.summary) == (want.passed, want.direction_ok, want.summary)
    assert v.angle_deg == pytest.approx(want.angle_deg)
    # named relative to the server's recordings directory
    assert r.recording and "/" not in r.recording and (Path(server.recordings) / r.recording).is_file()


def test_nav2d_adjust_verified(client):
    r = client.adjust(example_trajectory("nav2d"), "move 2 left", domain="nav2d", verify=True)
    assert r.domain == "nav2d" and r.trajectory.shape == NAV2D.layout.shape
    assert r.verification.actions is None and r.verification.realized.shape == NAV2D.layout.shape
    executed = NAV2D.execute(r.trajectory)
    np.testing.assert_array_equal(r.verification.realized, executed.states)


def test_values_encoding_gives_the_same_answer(target, client):
    tau = example_trajectory("reacher")
    with NudgeClient(target, encoding="values") as readable:
        a = readable.adjust(tau, "move right")
    b = client.adjust(tau, "move right")
    np.testing.assert_allclose(a.trajectory, b.trajectory, atol=1e-6)


def test_describe(client):
    r = client.describe(example_trajectory("reacher"), example_trajectory("reacher", "after"))
    no_protobuf(r)
    assert isinstance(r, R.DescribeResult) and r.recording is None
    assert [d.group for d in r.distributions] == [g.name for g in REACHER.vocab.groups]
    chosen = []
    for d, g in zip(r.distributions, REACHER.vocab.groups):
        assert d.words == g.words and abs(float(d.probabilities.sum()) - 1.0) < 1e-4
        chosen.append(int(np.argmax(d.probabilities)))
    assert r.text == REACHER.render(tuple(chosen)) and r.feedback.text == r.text
    expected = np.prod([d.probabilities[k] for d, k in zip(r.distributions, chosen)])
    assert r.confidence == pytest.approx(float(expected), rel=1e-4)


def test_extrapolate_list_and_range(client):
    tau = example_trajectory("reacher")
    r = client.extrapolate(tau, "move right", lambdas=[0, 1, 2.5])
    no_protobuf(r)
    assert r.lambdas == (0.0, 1.0, 2.5) and r.feedback.text == "move right"
    vec = client.encode_feedback("move right").embedding
    base = client.encode_trajectory(tau).embedding
    for s in r.steps:
        assert s.trajectory.shape == REACHER.layout.shape and s.verification is None
        np.testing.assert_allclose(s.point, base + s.lam * vec, atol=1e-4)
        np.testing.assert_allclose(s.final_position, REACHER.final_position(s.trajectory), atol=1e-5)
    np.testing.assert_allclose(r.steps[1].trajectory, client.adjust(tau, "move right").trajectory, atol=1e-5)
    ranged = client.extrapolate(tau, "move right", range=(0.0, 2.0, 5), verify=True)
    assert ranged.lambdas == pytest.approx((0.0, 0.5, 1.0, 1.5, 2.0))
    assert all(isinstance(s.verification, R.VerificationResult) for s in ranged.steps)
    with pytest.raises(ValueError, match="exactly one"):
        client.extrapolate(tau, "move right", lambdas=[1], range=(0, 1, 2))


def test_results_serialize_to_json(client):
    import json

    r = client.adjust(example_trajectory("reacher"), "reach higher", verify=True)
    d = json.loads(json.dumps(R.as_json(r)))
    assert np.asarray(d["trajectory"]).shape == REACHER.layout.shape
    assert d["feedback"]["words"] == [["x", "none"], ["y", "up"]]
    assert isinstance(d["verification"]["passed"], bool)


def test_a_bad_word_is_invalid_argument_with_the_servers_message_and_no_retry(client):
    with pytest.raises(NudgeClientError) as e:
        client.adjust(example_trajectory("reacher"), "reach hihgr")
    err = e.value
    assert err.code == grpc.StatusCode.INVALID_ARGUMENT and err.attempts == 1
    assert "did you mean 'higher'" in err.details
    assert str(err).startswith("INVALID_ARGUMENT: unknown word 'hihgr'")
    assert err.__cause__ is None and err.__suppress_context__  # no gRPC internals chained behind it


@pytest.mark.parametrize("call", [
    lambda c: c.adjust(np.zeros((50, 4)), "move right"),
    lambda c: c.encode_trajectory(np.full(REACHER.layout.shape, np.nan)),
    lambda c: c.adjust(example_trajectory("reacher"), "move right", domain="cartpole"),
    lambda c: c.extrapolate(example_trajectory("reacher"), "move right", lambdas=[1e6]),
])
def test_bad_requests_are_invalid_argument(client, call):
    with pytest.raises(NudgeClientError) as e:
        call(client)
    assert e.value.code == grpc.StatusCode.INVALID_ARGUMENT and e.value.details


def test_unconvertible_input_fails_in_the_client(client):
    with pytest.raises(NudgeClientError) as e:
        client.adjust([[1.0, 2.0], [3.0]], "move right")
    assert e.value.code == grpc.StatusCode.INVALID_ARGUMENT and "trajectory" in e.value.details


def test_deadline_is_applied(target):
    with NudgeClient(target, timeout=1e-6, retries=0) as c:
        with pytest.raises(NudgeClientError) as e:
            c.adjust(example_trajectory("reacher"), "move right", verify=True)
    assert e.value.code == grpc.StatusCode.DEADLINE_EXCEEDED
