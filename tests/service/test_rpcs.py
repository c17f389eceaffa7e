"""Every RPC against a real server process: Info, Encode, Adjust (verified or not, recorded), Describe,
Extrapolate, Echo; reflection; the per-call log line."""

from __future__ import annotations

import json
import re
import time
import uuid

import grpc
import numpy as np
import pytest
from grpc_reflection.v1alpha import reflection_pb2, reflection_pb2_grpc

from nudge.domains import NAV2D, REACHER, get_domain
from nudge.v1 import nudge_pb2 as pb
from service.verify import verify
from tests.support.in_process import serving
from tests.support.rpc import TIMEOUT, array, example, stub, tensor

DOMAINS = ("reacher", "nav2d")


def test_info_describes_every_served_domain(server, artifacts):
    info = stub(server).Info(pb.InfoRequest(), timeout=TIMEOUT)
    assert info.default_domain == "reacher"
    assert sorted(d.name for d in info.domains) == sorted(DOMAINS)
    assert info.limits.max_lambdas == 64 and info.limits.max_abs_lambda == 10.0
    assert info.limits.max_message_bytes == 4 * 1024 * 1024
    for d in info.domains:
        dom = get_domain(d.name)
        manifest = json.loads((artifacts / d.name / "manifest.json").read_text())
        assert d.trajectory_length == dom.layout.length and d.dt == pytest.approx(dom.layout.dt)
        assert [(f.name, f.unit) for f in d.state_fields] == [(f.name, f.unit) for f in dom.layout.fields]
        assert [(g.name, tuple(g.words)) for g in d.word_groups] == [(g.name, g.words) for g in dom.vocab.groups]
        assert list(d.example_feedback) == manifest["examples"] and d.example_feedback
        assert d.model_version == manifest["model_version"]
        import hashlib
        assert d.model_sha256 == hashlib.sha256((artifacts / d.name / "manifest.json").read_bytes()).hexdigest()
        assert d.embedding_dim == manifest["embedding_dim"]
        assert set(d.metrics) == {k for k, v in manifest["metrics"].items() if isinstance(v, (int, float))}


@pytest.mark.parametrize("domain", DOMAINS)
@pytest.mark.parametrize("values", [False, True], ids=["data", "values"])
def test_encode_trajectory_answers_a_point_in_the_request_encoding(server, domain, values):
    r = stub(server).Encode(pb.EncodeRequest(domain=domain, trajectory=tensor(example(domain), values)),
                            timeout=TIMEOUT)
    assert r.domain == domain
    assert bool(r.embedding.values) == values
    point = array(r.embedding)
    assert point.shape == (32,) and np.isfinite(point).all()


def test_encode_is_deterministic_and_encoding_independent(server):
    s = stub(server)
    a = array(s.Encode(pb.EncodeRequest(trajectory=tensor(example())), timeout=TIMEOUT).embedding)
    b = array(s.Encode(pb.EncodeRequest(trajectory=tensor(example(), values=True)), timeout=TIMEOUT).embedding)
    np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("domain,text,words", [
    ("reacher", "reach higher", [("x", "none"), ("y", "up")]),
    ("reacher", "move down and to the left", [("x", "left"), ("y", "down")]),
    ("nav2d", "move 7 right and 3 down", [("x", "right_7"), ("y", "down_3")]),
])
def test_encode_feedback_answers_its_vector_and_words(server, domain, text, words):
    r = stub(server).Encode(pb.EncodeRequest(domain=domain, feedback=text), timeout=TIMEOUT)
    assert [(w.group, w.word) for w in r.feedback.words] == words
    assert r.feedback.text == get_domain(domain).render(get_domain(domain).parse(text))
    vector = array(r.embedding)
    assert vector.shape == (32,) and np.abs(vector).sum() > 0


@pytest.mark.parametrize("domain", DOMAINS)
def test_adjust_is_the_decoded_sum_of_point_and_feedback_vector(server, domain):
    s = stub(server)
    x, text = example(domain), get_domain(domain).examples[0]
    r = s.Adjust(pb.AdjustRequest(domain=domain, trajectory=tensor(x), feedback=text), timeout=TIMEOUT)
    assert r.domain == domain and not r.HasField("verification") and r.recording == ""
    adjusted = array(r.trajectory)
    assert adjusted.shape == get_domain(domain).layout.shape and np.isfinite(adjusted).all()
    point = array(s.Encode(pb.EncodeRequest(domain=domain, trajectory=tensor(x)), timeout=TIMEOUT).embedding)
    vector = array(s.Encode(pb.EncodeRequest(domain=domain, feedback=text), timeout=TIMEOUT).embedding)
    np.testing.assert_allclose(array(r.point_before), point, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(array(r.point_after), point + vector, rtol=1e-5, atol=1e-5)
    # D_tau(point_after): Extrapolate at lambda = 1 decodes the same point
    e = s.Extrapolate(pb.ExtrapolateRequest(domain=domain, trajectory=tensor(x), feedback=text, lambdas=[1.0]),
                      timeout=TIMEOUT)
    np.testing.assert_allclose(array(e.steps[0].trajectory), adjusted, rtol=1e-5, atol=1e-5)


def test_reacher_is_the_default_domain(server):
    r = stub(server).Adjust(pb.AdjustRequest(trajectory=tensor(example()), feedback="move right"), timeout=TIMEOUT)
    assert r.domain == "reacher"


def test_adjust_answers_values_when_asked_in_values(server):
    r = stub(server).Adjust(pb.AdjustRequest(trajectory=tensor(example(), values=True), feedback="move right"),
                            timeout=TIMEOUT)
    assert r.trajectory.values and not r.trajectory.data and r.point_after.values


def test_verified_reacher_adjust_reports_its_tracking_and_what_ran_it(server):
    x = example()
    r = stub(server).Adjust(pb.AdjustRequest(trajectory=tensor(x), feedback="reach higher", verify=True),
                            timeout=TIMEOUT)
    v = r.verification
    assert r.HasField("verification") and v.summary
    assert array(v.realized).shape == (51, 4) and array(v.actions).shape == (50, 2)
    assert np.abs(array(v.actions)).max() <= 1.0 + 1e-6
    assert v.tracking_rmse >= 0 and v.angle_threshold_deg == 45.0
    assert v.requested_direction.y == pytest.approx(1.0) and v.requested_direction.x == pytest.approx(0.0)
    final = get_domain("reacher").final_position(x)
    assert (v.original_final.x, v.original_final.y) == pytest.approx(tuple(final), abs=1e-6)
    change = (v.realized_final.x - v.original_final.x, v.realized_final.y - v.original_final.y)
    assert (v.realized_change.x, v.realized_change.y) == pytest.approx(change, abs=1e-9)
    # what the verifier itself says of this decoded trajectory (the tracking is deterministic): the wire carries it
    want = verify(REACHER, x, array(r.trajectory), REACHER.parse("reach higher"))
    assert (v.passed, v.direction_ok, v.summary) == (want.passed, want.direction_ok, want.summary)
    assert v.tracking_rmse == pytest.approx(want.tracking_rmse, rel=1e-6)
    # the example's reach stays clear of the elbow's limit: the identified dynamics ran it, MuJoCo did not step
    assert want.executed_by == "identified-dynamics" and v.executed_by == pb.EXECUTOR_IDENTIFIED_DYNAMICS


def test_a_verified_reach_at_the_elbows_limit_is_stepped_in_mujoco(server):
    # the arm held folded at its elbow's joint limit: anchored decoding keeps the request's first state and
    # style, so the decoded reach starts at the limit, where the identified dynamics leave off
    x = np.zeros(REACHER.layout.shape, np.float32)
    x[:, REACHER.layout.column("theta2")] = 3.0
    r = stub(server).Adjust(pb.AdjustRequest(trajectory=tensor(x), feedback="move right", verify=True),
                            timeout=TIMEOUT)
    want = verify(REACHER, x, array(r.trajectory), REACHER.parse("move right"))
    assert want.executed_by == "mujoco" and r.verification.executed_by == pb.EXECUTOR_MUJOCO
    assert r.verification.summary == want.summary and want.summary.endswith(" (stepped in MuJoCo)")


def test_verified_nav2d_adjust_walks_the_grid(server):
    x = example("nav2d")
    r = stub(server).Adjust(pb.AdjustRequest(domain="nav2d", trajectory=tensor(x), feedback="move 3 left",
                                             verify=True), timeout=TIMEOUT)
    v = r.verification
    assert r.HasField("verification") and v.summary and not v.HasField("actions")
    # the walk is the grid follower's own walk of the answer's trajectory
    want = verify(NAV2D, x, array(r.trajectory), NAV2D.parse("move 3 left"))
    np.testing.assert_array_equal(array(v.realized), want.realized)
    # "move 3 left" names its cells: a sized ask, passed only by exactly 3 cells left of the start's final cell
    cells = lambda t: np.rint(np.asarray(t)[-1] * 30).astype(int)  # noqa: E731
    moved = cells(array(v.realized)) - cells(x)
    assert v.sized and v.passed == (tuple(moved) == (-3, 0)) and v.passed == r.realization.met
    assert v.executed_by == pb.EXECUTOR_GRID_WALK


@pytest.mark.parametrize("domain", DOMAINS)
def test_describe_answers_text_distributions_and_confidence(server, domain):
    d = get_domain(domain)
    r = stub(server).Describe(pb.DescribeRequest(domain=domain, before=tensor(example(domain)),
                                                 after=tensor(example(domain, "after"))), timeout=TIMEOUT)
    assert d.render(d.parse(r.text)) == r.text
    assert [g.group for g in r.distributions] == [g.name for g in d.vocab.groups]
    chosen = 1.0
    for g, word in zip(r.distributions, r.feedback.words):
        p = np.array(g.probabilities)
        assert list(g.words) == list(d.vocab.groups[[x.name for x in d.vocab.groups].index(g.group)].words)
        assert p.sum() == pytest.approx(1.0, abs=1e-4) and (p >= 0).all()
        assert word.word == g.words[int(p.argmax())]
        chosen *= p.max()
    assert r.confidence == pytest.approx(chosen, rel=1e-5)
    assert array(r.point_before).shape == array(r.point_after).shape == (32,)


def test_extrapolate_list_and_range(server):
    s = stub(server)
    x = example()
    by_list = s.Extrapolate(pb.ExtrapolateRequest(trajectory=tensor(x), feedback="move right",
                                                  lambdas=[0.0, 0.5, 1.0, 2.0]), timeout=TIMEOUT)
    by_range = s.Extrapolate(pb.ExtrapolateRequest(trajectory=tensor(x), feedback="move right",
                                                   range=pb.LambdaRange(start=0, stop=2, count=5)), timeout=TIMEOUT)
    assert [getattr(st, "lambda") for st in by_list.steps] == [0.0, 0.5, 1.0, 2.0]
    assert [getattr(st, "lambda") for st in by_range.steps] == pytest.approx([0, 0.5, 1, 1.5, 2])
    point = array(s.Encode(pb.EncodeRequest(trajectory=tensor(x)), timeout=TIMEOUT).embedding)
    vector = array(s.Encode(pb.EncodeRequest(feedback="move right"), timeout=TIMEOUT).embedding)
    for st in by_list.steps:
        lam = getattr(st, "lambda")
        np.testing.assert_allclose(array(st.point), point + lam * vector, rtol=1e-5, atol=1e-5)
        final = get_domain("reacher").final_position(array(st.trajectory))
        assert (st.final_position.x, st.final_position.y) == pytest.approx(tuple(final), abs=1e-5)
        assert not st.HasField("verification")
    np.testing.assert_allclose(array(by_list.steps[2].trajectory), array(by_range.steps[2].trajectory), atol=1e-6)


def test_extrapolate_verifies_each_lambda(server):
    r = stub(server).Extrapolate(pb.ExtrapolateRequest(trajectory=tensor(example()), feedback="move left",
                                                       lambdas=[-1.0, 1.0, 2.0], verify=True), timeout=TIMEOUT)
    assert len(r.steps) == 3 and all(st.HasField("verification") for st in r.steps)
    # each step says what ran it (several trajectories: the batch tracker's paths)
    assert {st.verification.executed_by for st in r.steps} <= {pb.EXECUTOR_IDENTIFIED_DYNAMICS, pb.EXECUTOR_MUJOCO}
    # a negative lambda asks for the opposite of the feedback's direction
    assert r.steps[0].verification.requested_direction.x == pytest.approx(1.0)
    assert r.steps[1].verification.requested_direction.x == pytest.approx(-1.0)


@pytest.mark.parametrize("rpc", ["Adjust", "Describe", "Extrapolate"])
def test_record_flag_writes_a_file_in_the_servers_directory(server, rpc):
    x = tensor(example())
    request = {
        "Adjust": pb.AdjustRequest(trajectory=x, feedback="reach higher", verify=True, record=True),
        "Describe": pb.DescribeRequest(before=x, after=tensor(example("reacher", "after")), record=True),
        "Extrapolate": pb.ExtrapolateRequest(trajectory=x, feedback="move right", lambdas=[0, 1, 2], record=True),
    }[rpc]
    r = getattr(stub(server), rpc)(request, timeout=TIMEOUT)
    # a name relative to the recordings directory: answers never reveal the server's paths
    assert r.recording.endswith(".rrd") and "/" not in r.recording
    path = server.recordings.resolve() / r.recording
    assert path.is_file() and path.stat().st_size > 0
    assert not list(server.recordings.glob(".*.partial"))


def test_unrecorded_calls_name_no_file(server):
    r = stub(server).Describe(pb.DescribeRequest(before=tensor(example()), after=tensor(example())), timeout=TIMEOUT)
    assert r.recording == ""


def test_echo_returns_its_payload(server):
    assert stub(server).Echo(pb.EchoRequest(payload=b"\x00abc"), timeout=TIMEOUT).payload == b"\x00abc"


def test_a_deadline_ends_a_long_call_and_the_server_keeps_serving(server):
    s = stub(server)
    request = pb.ExtrapolateRequest(trajectory=tensor(example()), feedback="move right",
                                    range=pb.LambdaRange(start=-3, stop=3, count=64), verify=True)
    full = TIMEOUT
    for _ in range(3):  # the fastest of three: the first call on a thread also builds its simulators
        t0 = time.monotonic()
        s.Extrapolate(request, timeout=TIMEOUT)
        full = min(full, time.monotonic() - t0)  # 64 trackings
    seen = len(server.output)
    with pytest.raises(grpc.RpcError) as info:
        s.Extrapolate(request, timeout=full / 4)
    assert info.value.code() == grpc.StatusCode.DEADLINE_EXCEEDED
    # the server notices between simulations and stops working on it: its log line says the call ended
    # before it finished, DEADLINE_EXCEEDED or (when the client gave up a moment before the server's clock
    # reached the deadline: service.transport.status.DEADLINE_SLACK_S) CANCELLED, never OK
    # (the three calls before it may be logged after `seen`, with OK)
    def ended():
        return [m.group(1) for m in re.finditer(r"Extrapolate domain=- code=(\w+) ", server.output[seen:])
                if m.group(1) != "OK"]

    deadline = time.monotonic() + 10
    while not ended() and time.monotonic() < deadline:
        time.sleep(0.01)
    assert ended() and ended()[0] in ("DEADLINE_EXCEEDED", "CANCELLED"), server.output[seen:]
    assert s.Echo(pb.EchoRequest(payload=b"still here"), timeout=TIMEOUT).payload == b"still here"
    assert server.health() == "SERVING"


def test_reflection_lists_the_services(server):
    refl = reflection_pb2_grpc.ServerReflectionStub(server.channel())
    responses = list(refl.ServerReflectionInfo(iter([reflection_pb2.ServerReflectionRequest(list_services="")]),
                                               timeout=TIMEOUT))
    names = {s.name for s in responses[0].list_services_response.service}
    assert {"nudge.v1.Nudge", "grpc.health.v1.Health", "grpc.reflection.v1alpha.ServerReflection"} <= names
    files = list(refl.ServerReflectionInfo(iter([reflection_pb2.ServerReflectionRequest(
        file_containing_symbol="nudge.v1.Nudge")]), timeout=TIMEOUT))
    assert files[0].file_descriptor_response.file_descriptor_proto


def test_health_knows_the_service_by_name(server):
    assert server.health("") == "SERVING"
    assert server.health("nudge.v1.Nudge") == "SERVING"


def _log_mark(server) -> str:
    """A call whose log line is unique (its domain is), waited for: the log is written by a thread of its own
    (service/ops/logs.py) in the order calls end, so the lines after a mark are those of later calls."""
    mark = f"log-mark-{uuid.uuid4().hex}"
    with pytest.raises(grpc.RpcError):
        stub(server).Adjust(pb.AdjustRequest(domain=mark, trajectory=tensor(example("nav2d")), feedback="stay"),
                            timeout=TIMEOUT)
    line = f"Adjust domain={mark!r} code="
    deadline = time.monotonic() + 10
    while line not in server.output and time.monotonic() < deadline:
        time.sleep(0.01)
    assert line in server.output
    return line


def test_one_log_line_per_call(server):
    first = _log_mark(server)
    stub(server).Adjust(pb.AdjustRequest(domain="nav2d", trajectory=tensor(example("nav2d")), feedback="stay"),
                        timeout=TIMEOUT)
    with pytest.raises(grpc.RpcError):
        stub(server).Adjust(pb.AdjustRequest(domain="nav2d", trajectory=tensor(example("nav2d")), feedback="fly"),
                            timeout=TIMEOUT)
    last = _log_mark(server)
    output = server.output
    between = output[output.index(first):output.index(last)].splitlines()[1:]
    lines = [line for line in between if "Adjust domain='nav2d'" in line]
    assert len(lines) == 2, between  # one line per call, in the order they ended
    assert "Adjust domain='nav2d' code=OK " in lines[0] and lines[0].endswith(" ms"), lines
    assert "Adjust domain='nav2d' code=INVALID_ARGUMENT " in lines[1] and lines[1].endswith(" ms"), lines


def test_record_all_records_calls_that_did_not_ask(artifacts, tmp_path):
    with serving(artifacts, tmp_path, record_all=True) as server:
        nudge = stub(server)
        adjusted = nudge.Adjust(pb.AdjustRequest(trajectory=tensor(example()), feedback="move left"), timeout=TIMEOUT)
        described = nudge.Describe(pb.DescribeRequest(before=tensor(example()), after=tensor(example("reacher", "after"))),
                                   timeout=TIMEOUT)
    for r in (adjusted, described):
        assert r.recording.endswith(".rrd") and (tmp_path.resolve() / r.recording.rsplit("/", 1)[-1]).is_file()
    assert len(list(tmp_path.glob("*.rrd"))) == 2


def test_unknown_methods_answer_unimplemented(server):
    """Handlers are wrapped once at start, for the registered methods only (service.transport.pipeline):
    a method no servicer names is grpc's to answer, and nothing is kept per name a client makes up."""
    for k in range(3):
        call = server.channel().unary_unary(f"/nudge.v1.Nudge/NoSuchMethod{k}")
        with pytest.raises(grpc.RpcError) as e:
            call(b"", timeout=TIMEOUT)
        assert e.value.code() == grpc.StatusCode.UNIMPLEMENTED
    assert server.health() == "SERVING"
