"""Free text over a real server with the sentence encoder loaded (the session's tiny models plus the
encoder exported from the pinned MiniLM package): how a text was read comes back with Encode, Adjust and
Extrapolate; Info says what is understood; unreadable text is INVALID_ARGUMENT naming the nearest
readings; a hostile text is refused at a bounded cost."""

import time

import grpc
import numpy as np
import pytest

from clients.examples import example_trajectory
from nudge import wire
from nudge.v1 import nudge_pb2 as pb
from nudge.v1 import nudge_pb2_grpc as pb_grpc
from tests.support.in_process import serving


@pytest.fixture(scope="module")
def stub(text_artifacts, tmp_path_factory):
    with serving(text_artifacts, tmp_path_factory.mktemp("rec")) as s:
        yield pb_grpc.NudgeStub(s.channel())


def traj(domain="reacher"):
    t = pb.Tensor()
    wire.fill(t, np.asarray(example_trajectory(domain), np.float32), False)
    return t


def test_encode_says_how_a_text_was_read(stub):
    r = stub.Encode(pb.EncodeRequest(feedback="could you lift it a little"))
    g = r.reading
    assert r.feedback.text == "reach higher" and g.label_text == "reach higher"
    assert g.path == pb.READING_PATH_ENCODER and 0.0 < g.confidence <= 1.0
    assert getattr(g, "lambda") == 0.5 and g.size == "small" and list(g.size_words) == ["a little"]
    plain = stub.Encode(pb.EncodeRequest(feedback="reach higher"))
    assert plain.reading.path == pb.READING_PATH_GRAMMAR and getattr(plain.reading, "lambda") == 1.0
    np.testing.assert_allclose(r.embedding.values, 0.5 * np.asarray(plain.embedding.values), atol=1e-6)


def test_adjust_reads_corrections_and_clauses(stub):
    r = stub.Adjust(pb.AdjustRequest(trajectory=traj(), feedback="less to the right"))
    assert r.feedback.text == "move left" and getattr(r.reading, "lambda") == 0.5
    assert any("reverses" in n for n in r.reading.notes)
    r = stub.Adjust(pb.AdjustRequest(trajectory=traj(), feedback="higher, and a bit to the left"))
    assert r.feedback.text == "move up and to the left" and r.reading.size == "mixed"
    assert [getattr(c, "lambda") for c in r.reading.clauses] == [1.0, 0.5]


def test_size_words_scale_the_change_in_the_embedding(stub):
    # z + λ v: the point moves λ times the plain feedback's vector ("a bit" 0.5, "a lot" 2); how far the
    # arm then moves is the model's quality (docs/feedback.md measures its ordering on the trained models)
    moved = []
    for text in ("move a bit to the left", "move to the left", "move a lot to the left"):
        r = stub.Adjust(pb.AdjustRequest(trajectory=traj(), feedback=text, verify=True))
        assert r.verification.executed_by != pb.EXECUTOR_UNSPECIFIED
        moved.append(np.asarray(r.point_after.values) - np.asarray(r.point_before.values))
    np.testing.assert_allclose(moved[0], 0.5 * moved[1], rtol=1e-4, atol=1e-6)
    np.testing.assert_allclose(moved[2], 2.0 * moved[1], rtol=1e-4, atol=1e-6)


def test_extrapolate_composes_its_lambdas_with_the_texts(stub):
    r = stub.Extrapolate(pb.ExtrapolateRequest(trajectory=traj(), feedback="a bit to the left", lambdas=[2.0]))
    p = stub.Extrapolate(pb.ExtrapolateRequest(trajectory=traj(), feedback="move left", lambdas=[1.0]))
    assert getattr(r.reading, "lambda") == 0.5
    np.testing.assert_allclose(wire.to_array(r.steps[0].point, "p"), wire.to_array(p.steps[0].point, "p"), atol=1e-5)


def test_nav2d_numbers_in_words(stub):
    r = stub.Encode(pb.EncodeRequest(domain="nav2d", feedback="a bit more than five to the right"))
    assert r.feedback.text == "move 6 right"


@pytest.mark.parametrize("text, needles", [
    ("banana", ["did you mean", "'"]),
    ("the opposite way", ["earlier feedback"]),
    ("go up, and go down", ["contradicts itself"]),
])
def test_what_cannot_be_read_is_invalid_argument(stub, text, needles):
    with pytest.raises(grpc.RpcError) as e:
        stub.Encode(pb.EncodeRequest(feedback=text))
    assert e.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    for n in needles:
        assert n in e.value.details()


def test_a_hostile_text_is_refused_quickly(stub):
    # over the service's 256 characters: refused before any reading; under it, each of the reader's own
    # bounds is reached: 65 words, 9 clauses, and 40 made-up words that each cost a typo search until the
    # clause's budget of 8 is spent
    cases = [("lift " * 100_000, "500000 characters"), ("zq" * 200_000, "400000 characters"),
             (("xy " * 40 + ", ") * 20, "2440 characters"),
             ("up " * 65, "feedback has 65 words; at most 64 are read"),
             ("up, " * 9, "feedback has 9 clauses; at most 8 are read"),
             (" ".join(f"zqx{a}{b}" for a in "bcdfghjk" for b in "mnprt"), "")]
    assert all(len(text) <= 256 for text, _ in cases[3:])
    t0 = time.perf_counter()
    for text, message in cases:
        with pytest.raises(grpc.RpcError) as e:
            stub.Encode(pb.EncodeRequest(feedback=text))
        assert e.value.code() == grpc.StatusCode.INVALID_ARGUMENT
        assert message in e.value.details(), (message, e.value.details())
    assert time.perf_counter() - t0 < 10.0  # generous: a bound on the cost, not a timing


def test_info_lists_what_is_understood(stub):
    info = stub.Info(pb.InfoRequest())
    u = {d.name: d.understanding for d in info.domains}
    assert u["reacher"].encoder and u["reacher"].encoder_version.startswith("text-")
    assert {s.name: getattr(s, "lambda") for s in u["reacher"].sizes} == {"small": 0.5, "plain": 1.0, "large": 2.0}
    assert "less" in u["reacher"].reversing and "opposite" in u["reacher"].needs_context
    assert u["nav2d"].sized_moves and not u["reacher"].sized_moves
