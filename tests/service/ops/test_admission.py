"""Backpressure: at most --max-concurrent-rpcs Nudge calls at once, the rest answered
RESOURCE_EXHAUSTED at once with a message, and health answering throughout."""

from __future__ import annotations

import threading
import time

import grpc
import pytest
from grpc_health.v1 import health_pb2, health_pb2_grpc

from nudge.v1 import nudge_pb2 as pb
from tests.support.rpc import TIMEOUT, example, stub, tensor

SLOW = pb.ExtrapolateRequest(trajectory=tensor(example()), feedback="move right",
                             range=pb.LambdaRange(start=-2, stop=2, count=64), verify=True)
"""64 verified trackings: a call that holds its thread for a while (~8 ms of compute in process)."""


def test_calls_beyond_the_limit_are_refused_at_once_and_health_answers(artifacts, start_server):
    server = start_server(artifacts, "--max-concurrent-rpcs", "2", "--threads", "1")
    nudge = stub(server)
    results: list[tuple[str, str, float]] = []

    def call():
        t0 = time.monotonic()
        try:
            nudge.Extrapolate(SLOW, timeout=TIMEOUT)
            results.append(("OK", "", time.monotonic() - t0))
        except grpc.RpcError as e:
            results.append((e.code().name, e.details(), time.monotonic() - t0))

    threads = [threading.Thread(target=call) for _ in range(8)]
    for t in threads:
        t.start()
    health = health_pb2_grpc.HealthStub(server.channel())
    statuses = []
    while any(t.is_alive() for t in threads):
        statuses.append(health.Check(health_pb2.HealthCheckRequest(), timeout=TIMEOUT).status)
        time.sleep(0.02)
    for t in threads:
        t.join()
    codes = sorted(r[0] for r in results)
    assert set(codes) == {"OK", "RESOURCE_EXHAUSTED"} and codes.count("OK") >= 2, results
    refused = [r for r in results if r[0] == "RESOURCE_EXHAUSTED"]
    assert all("limit of 2 calls in flight" in r[1] and "--max-concurrent-rpcs" in r[1] for r in refused)
    # refused without waiting for a slot: faster than the fastest call that ran
    assert max(r[2] for r in refused) < min(r[2] for r in results if r[0] == "OK")
    assert statuses and set(statuses) == {health_pb2.HealthCheckResponse.SERVING}


def test_a_flood_of_light_calls_leaves_health_answering(server):
    """Light calls run on the event loop one after another; 500 sent at once queue in gRPC, and a health
    check still gets its turn between them (measured: max 10 ms, median 2 ms; the bound is for a busy CI)."""
    nudge = stub(server)
    light = pb.AdjustRequest(trajectory=tensor(example()), feedback="reach higher")
    calls = [nudge.Adjust.future(light, timeout=TIMEOUT) for _ in range(500)]
    health = health_pb2_grpc.HealthStub(server.channel())
    waits = []
    while not all(c.done() for c in calls):
        t0 = time.monotonic()
        assert health.Check(health_pb2.HealthCheckRequest(), timeout=TIMEOUT).status == \
            health_pb2.HealthCheckResponse.SERVING
        waits.append(time.monotonic() - t0)
    assert all(c.exception() is None for c in calls)
    assert waits and max(waits) < 0.5, max(waits)


def test_info_reports_the_limits(server):
    limits = stub(server).Info(pb.InfoRequest(), timeout=TIMEOUT).limits
    assert limits.max_feedback_chars == 256 and limits.max_concurrent_rpcs == 32 and limits.recording_allowed


def test_a_call_without_a_deadline_is_admitted(server):
    """grpc reports ~forever as the time remaining of a call without a deadline; admission waited on it and
    failed with UNKNOWN ("timestamp out of range")."""
    r = stub(server).Encode(pb.EncodeRequest(feedback="reach higher"))  # no timeout
    assert r.feedback.text == "reach higher"


def test_a_streaming_call_holds_a_streams_place_not_a_calls():
    """FetchRecording streams are counted apart: 33 slow readers once held every place of the call limit,
    so that every Nudge call, Info included, got RESOURCE_EXHAUSTED. While one streams at a call limit of 1
    and a stream limit of 1, a unary call still runs and a second stream is refused; once the first ended,
    its place is free again."""
    import asyncio

    from service.ops.admission import Admission
    from service.transport.pipeline import Pipeline

    class Aborted(Exception):
        pass

    class Context:  # the part of grpc.aio.ServicerContext the pipeline uses
        def __init__(self):
            self.written = []

        async def abort(self, code, details):
            raise Aborted(code, details)

        async def write(self, piece):
            self.written.append(piece)
            await asyncio.sleep(0)

        def time_remaining(self):
            return 10.0

        def invocation_metadata(self):
            return ()

    first_written = None

    def pieces(request, context):
        yield b"first"
        first_written.set()
        yield b"last"

    admission = Admission(max_calls=1, threads=1, max_streams=1)
    pipeline = Pipeline(admission, heavy=lambda method, request: False, stopping=threading.Event())
    stream = pipeline.wrap("/nudge.v1.Nudge/FetchRecording", grpc.unary_stream_rpc_method_handler(pieces))
    echo = pipeline.wrap("/nudge.v1.Nudge/Echo",
                         grpc.unary_unary_rpc_method_handler(lambda request, context: b"echo"))

    async def scenario():
        nonlocal first_written
        first_written = asyncio.Event()
        held = Context()
        reading = asyncio.ensure_future(stream.unary_stream(None, held))
        await first_written.wait()  # the first stream is open
        assert await echo.unary_unary(None, Context()) == b"echo"  # a call is not refused for it
        with pytest.raises(Aborted) as refused:
            await stream.unary_stream(None, Context())
        assert refused.value.args[0] == grpc.StatusCode.RESOURCE_EXHAUSTED and "--max-fetch-streams" in refused.value.args[1]
        await reading
        assert held.written == [b"first", b"last"]
        again = Context()
        await stream.unary_stream(None, again)  # the stream ended: its place is free again
        assert again.written == [b"first", b"last"]

    asyncio.run(scenario())
    admission.shutdown()
