"""Every kind of bad input against a real server process: the fitting status code, a message naming what
was expected, never INTERNAL, and the server keeps serving afterwards."""

from __future__ import annotations

import grpc
import numpy as np
import pytest

from nudge.v1 import nudge_pb2 as pb
from tests.support.rpc import TIMEOUT, example, rpc_error, stub, tensor, settled_output

INVALID = grpc.StatusCode.INVALID_ARGUMENT
SHAPE = "expected (51, 4)"


def with_value(index, value, domain="reacher"):
    x = example(domain).copy()
    x[index] = value
    return tensor(x)


def adjust(trajectory=None, feedback="reach higher", **kw):
    return pb.AdjustRequest(trajectory=trajectory if trajectory is not None else tensor(example()), feedback=feedback, **kw)


def extrapolate(**kw):
    return pb.ExtrapolateRequest(trajectory=tensor(example()), feedback="move right", **kw)


CASES = {
    # name: (rpc, request, code, substrings the message must hold)
    "wrong shape": ("Adjust", adjust(tensor(example()[:50])), INVALID, ["(50, 4)", SHAPE, "theta1 (rad)"]),
    "wrong rank": ("Adjust", adjust(tensor(example().ravel())), INVALID, ["(204,)", SHAPE]),
    "other domain's shape": ("Adjust", pb.AdjustRequest(domain="nav2d", trajectory=tensor(example()), feedback="stay"),
                             INVALID, ["(51, 4)", "expected (61, 2)"]),
    "shape disagrees with data": ("Adjust", adjust(pb.Tensor(shape=[51, 4], dtype=pb.DTYPE_FLOAT32, data=b"\0" * 100)),
                                  INVALID, ["816 bytes", "100 bytes", "expected shape [51, 4]"]),
    "shape disagrees with values": ("Adjust", adjust(pb.Tensor(shape=[51, 4], values=[0.0] * 10)),
                                    INVALID, ["204 floats", "10 values"]),
    "nan": ("Adjust", adjust(with_value((3, 1), np.nan)), INVALID, ["non-finite", "(3, 1)", "theta2"]),
    "inf": ("Adjust", adjust(with_value((7, 2), np.inf)), INVALID, ["non-finite", "(7, 2)", "theta1_dot"]),
    "minus inf in values": ("Adjust", adjust(tensor(np.where(np.arange(204).reshape(51, 4) == 9, -np.inf, example()),
                                                    values=True)), INVALID, ["non-finite", "(2, 1)"]),
    "out of range": ("Adjust", adjust(with_value((5, 1), 5.0)), INVALID, ["theta2", "[-3.3, 3.3] rad"]),
    "missing trajectory": ("Adjust", pb.AdjustRequest(feedback="reach higher"), INVALID, ["empty", "[51, 4]"]),
    "empty trajectory": ("Adjust", adjust(pb.Tensor(shape=[0, 4], dtype=pb.DTYPE_FLOAT32)), INVALID,
                         ["empty", "[51, 4]"]),
    "negative dimension": ("Adjust", adjust(pb.Tensor(shape=[-51, 4], dtype=pb.DTYPE_FLOAT32, data=b"")), INVALID,
                           ["negative", "[51, 4]"]),
    "too many dimensions": ("Adjust", adjust(pb.Tensor(shape=[1] * 70, dtype=pb.DTYPE_FLOAT32, data=b"\0" * 4)),
                            INVALID, ["70 dimensions", "at most 8", "[51, 4]"]),
    "too many dimensions in values": ("Adjust", adjust(pb.Tensor(shape=[1] * 65, values=[0.0])), INVALID,
                                      ["65 dimensions", "[51, 4]"]),
    "both payloads": ("Adjust", adjust(tensor(example(), values=True, data=example().tobytes())), INVALID,
                      ["both `data` and `values`", "exactly one"]),
    "unknown dtype": ("Adjust", adjust(tensor(example(), dtype=7)), INVALID, ["dtype 7", "DTYPE_FLOAT32"]),
    "unspecified dtype with bytes": ("Adjust", adjust(tensor(example(), dtype=pb.DTYPE_UNSPECIFIED)), INVALID,
                                     ["DTYPE_UNSPECIFIED", "DTYPE_FLOAT32"]),
    "unknown domain": ("Adjust", adjust(domain="mars"), INVALID, ["'mars'", "nav2d", "reacher"]),
    "empty feedback": ("Adjust", adjust(feedback=""), INVALID, ["empty", "reach higher"]),
    "blank feedback": ("Adjust", adjust(feedback="   "), INVALID, ["empty", "reach higher"]),
    "unknown word": ("Adjust", adjust(feedback="reach hihgr"), INVALID, ["'hihgr'", "did you mean 'higher'",
                                                                         "known words:", "left", "up"]),
    "unknown word without neighbour": ("Adjust", adjust(feedback="xyzzy"), INVALID, ["'xyzzy'", "known words:"]),
    # texts over --max-feedback-chars are refused before any parsing, cache or did-you-mean (unrefused, a 4 MB
    # text grew the cache and a 3.9 MB word cost 0.79 s of CPU in difflib)
    "huge unknown word": ("Adjust", adjust(feedback="x" * 100_000), INVALID,
                          ["100000 characters", "at most 256", "--max-feedback-chars", "reach higher"]),
    "huge feedback": ("Adjust", adjust(feedback="move " * 100_000), INVALID, ["500000 characters", "at most 256"]),
    "long unknown word under the cap": ("Adjust", adjust(feedback="x" * 250), INVALID,
                                        ["unknown word 'xxx", "(250 characters)", "known words:"]),
    "extrapolate text over the cap": ("Extrapolate", pb.ExtrapolateRequest(trajectory=tensor(example()),
                                                                           feedback="up " * 100, lambdas=[1.0]),
                                      INVALID, ["300 characters"]),
    "encode text over the cap": ("Encode", pb.EncodeRequest(feedback="up " * 100), INVALID, ["300 characters"]),
    # two negative dimensions multiply to the data's length: was INTERNAL (numpy's reshape), in all four RPCs
    "two negative dimensions": ("Adjust", adjust(tensor(example(), shape=[-51, -4])), INVALID,
                                ["negative dimensions [-51, -4]", "expected shape [51, 4]"]),
    "two negative dimensions, encode": ("Encode", pb.EncodeRequest(trajectory=tensor(example(), shape=[-4, -51])),
                                        INVALID, ["negative dimensions"]),
    "two negative dimensions, describe": ("Describe", pb.DescribeRequest(before=tensor(example()),
                                                                         after=tensor(example(), shape=[-51, -4])),
                                          INVALID, ["after has negative dimensions"]),
    "two negative dimensions, values": ("Extrapolate", pb.ExtrapolateRequest(
        trajectory=tensor(example(), values=True, shape=[-51, -4]), feedback="up", lambdas=[1.0]), INVALID,
        ["negative dimensions"]),
    # a number of thousands of digits was INTERNAL (Python's int-parsing digit limit)
    "nav2d number with many digits": ("Encode", pb.EncodeRequest(domain="nav2d", feedback="move " + "9" * 200 + " right"),
                                      INVALID, ["200 digits", "0..30"]),
    "nav2d number with five digits": ("Encode", pb.EncodeRequest(domain="nav2d", feedback="move 99999 right"),
                                      INVALID, ["5 digits", "0..30"]),
    "huge domain name": ("Encode", pb.EncodeRequest(domain="d\n" * 50_000, feedback="up"), INVALID,
                         ["100000 characters", "served domains are ['nav2d', 'reacher']"]),
    "no direction": ("Adjust", adjust(feedback="please"), INVALID, ["names no direction", "reach higher"]),
    "contradiction": ("Adjust", adjust(feedback="move left and right"), INVALID, ["left", "right"]),
    "size on the reacher": ("Adjust", adjust(feedback="move 3 right"), INVALID, ["has no unit", "'3'", "cm"]),
    "nav2d move too long": ("Adjust", pb.AdjustRequest(domain="nav2d", trajectory=tensor(example("nav2d")),
                                                       feedback="move 40 right"), INVALID, ["at most 30"]),
    "encode with nothing": ("Encode", pb.EncodeRequest(), INVALID, ["`trajectory`", "`feedback`", "[51, 4]"]),
    "encode bad trajectory": ("Encode", pb.EncodeRequest(trajectory=with_value((0, 0), np.nan)), INVALID,
                              ["non-finite"]),
    "encode unknown word": ("Encode", pb.EncodeRequest(feedback="go hihgr"), INVALID, ["did you mean 'higher'"]),
    "describe bad after": ("Describe", pb.DescribeRequest(before=tensor(example()), after=tensor(example()[:3])),
                           INVALID, ["after has shape (3, 4)", SHAPE]),
    "describe missing before": ("Describe", pb.DescribeRequest(after=tensor(example())), INVALID,
                                ["before is empty", "[51, 4]"]),
    "lambda out of range": ("Extrapolate", extrapolate(lambdas=[1.0, 11.0]), INVALID,
                            ["11.0", "index 1", "|lambda| <= 10.0"]),
    "lambda nan": ("Extrapolate", extrapolate(lambdas=[float("nan")]), INVALID, ["nan", "finite"]),
    "range out of range": ("Extrapolate", extrapolate(range=pb.LambdaRange(start=-20, stop=0, count=3)), INVALID,
                           ["-20.0", "|lambda| <= 10.0"]),
    "range start inf": ("Extrapolate", extrapolate(range=pb.LambdaRange(start=float("inf"), stop=0, count=3)),
                        INVALID, ["finite"]),
    "too many lambdas": ("Extrapolate", extrapolate(lambdas=[0.1] * 65), INVALID, ["65 lambdas", "at most 64"]),
    "range count too big": ("Extrapolate", extrapolate(range=pb.LambdaRange(start=0, stop=1, count=65)), INVALID,
                            ["count is 65", "count <= 64"]),
    "range count zero": ("Extrapolate", extrapolate(range=pb.LambdaRange(start=0, stop=1, count=0)), INVALID,
                         ["count is 0", "1 <= count"]),
    "both lambda forms": ("Extrapolate", extrapolate(lambdas=[1.0], range=pb.LambdaRange(start=0, stop=1, count=2)),
                          INVALID, ["both", "either `lambdas`", "or `range`"]),
    "no lambdas": ("Extrapolate", extrapolate(), INVALID, ["no lambdas", "either `lambdas`", "or `range`"]),
    "oversized message": ("Adjust", adjust(pb.Tensor(shape=[51, 4], dtype=pb.DTYPE_FLOAT32, data=b"\0" * (5 << 20))),
                          grpc.StatusCode.RESOURCE_EXHAUSTED, ["larger than max"]),
}


@pytest.mark.parametrize("name", list(CASES))
def test_bad_input_gets_a_fitting_code_and_says_what_was_expected(server, name):
    rpc, request, code, needles = CASES[name]
    error = rpc_error(getattr(stub(server), rpc), request)
    assert error.code() == code, error.details()
    for needle in needles:
        assert needle in error.details(), f"{needle!r} not in {error.details()!r}"
    assert "Traceback" not in error.details()


def test_the_server_still_serves_after_all_bad_input(server):
    for rpc, request, _, _ in CASES.values():
        with pytest.raises(grpc.RpcError):
            getattr(stub(server), rpc)(request, timeout=TIMEOUT)
    assert server.health() == "SERVING"
    r = stub(server).Adjust(adjust(), timeout=TIMEOUT)
    assert r.domain == "reacher" and len(r.trajectory.data) == 51 * 4 * 4
    output = settled_output(server)
    assert "INTERNAL" not in output and "Traceback" not in output


def test_request_bytes_that_are_no_message_are_invalid_argument(server):
    feedback = pb.AdjustRequest.DESCRIPTOR.fields_by_name["feedback"].number
    not_utf8 = bytes([feedback << 3 | 2, 2, 0xFF, 0xFE])  # a string field holding invalid UTF-8
    for method, raw in (("Adjust", b"\xff\xff\xff"), ("Adjust", not_utf8), ("Describe", b"\x0a\x05ab")):
        error = rpc_error(server.channel().unary_unary(f"/nudge.v1.Nudge/{method}"), raw)
        assert error.code() == INVALID, error.details()
        assert f"expected a serialized nudge.v1.{method}Request message" in error.details()
    assert server.health() == "SERVING"
    output = settled_output(server)
    assert "Exception deserializing" not in output and "Traceback" not in output


def test_undecodable_health_watch_and_reflection_requests_are_invalid_argument(artifacts, start_server):
    """Health Watch and both reflection services parse with grpc's deserializers: bytes that are no request
    get INVALID_ARGUMENT naming the message expected, no traceback in the log, and reflection still answers."""
    from grpc_reflection.v1alpha import reflection_pb2 as rpb

    own = start_server(artifacts)
    channel = own.channel()
    watch = channel.unary_stream("/grpc.health.v1.Health/Watch")(b"\xff\xff\xff", timeout=TIMEOUT)
    with pytest.raises(grpc.RpcError) as info:
        list(watch)
    assert info.value.code() == INVALID
    assert "expected a serialized grpc.health.v1.HealthCheckRequest message" in info.value.details()
    for version in ("v1", "v1alpha"):
        method = f"/grpc.reflection.{version}.ServerReflection/ServerReflectionInfo"
        with pytest.raises(grpc.RpcError) as info:
            list(channel.stream_stream(method)(iter([b"\xff\xff\xff"]), timeout=TIMEOUT))
        assert info.value.code() == INVALID
        assert "expected a serialized grpc.reflection.v1alpha.ServerReflectionRequest message" in info.value.details()
        listing = rpb.ServerReflectionRequest(list_services="").SerializeToString()
        answers = list(channel.stream_stream(method)(iter([listing]), timeout=TIMEOUT))
        names = {s.name for s in rpb.ServerReflectionResponse.FromString(answers[0]).list_services_response.service}
        assert "nudge.v1.Nudge" in names
    assert own.health() == "SERVING"
    output = settled_output(own)
    assert "Traceback" not in output and "Unexpected" not in output, output[-2000:]
