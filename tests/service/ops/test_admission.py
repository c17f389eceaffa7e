"""Backpressure: at most --max-concurrent-rpcs Nudge calls at once, the rest answered
RESOURCE_EXHAUSTED at once with a message, and health answering throughout."""

from __future__ import annotations

import threading
import time

import grpc
import pytest
from grpc_health.v1 import health_pb2, health_pb2_grpc

from nudge.v1 import nudge_pb2 as pb
from nudge.v1 import nudge_pb2_grpc as nudge_grpc
from tests.support.rpc import TIMEOUT, example, stub, tensor

SLOW = pb.ExtrapolateRequest(trajectory=tensor(example()), feedback="move right",
                             range=pb.LambdaRange(start=-2, stop=2, count=64), verify=True)
"""64 verified trackings: a call that holds its thread for a while (~8 ms of compute in process)."""


def test_calls_beyond_the_limit_are_refused_at_once_and_health_answers(artifacts, tmp_path, monkeypatch):
    """At --max-concurrent-rpcs 2 with one compute thread: two heavy calls are held inside the engine (one
    computing, one waiting for the thread), so exactly two are in flight; each further call is refused
    RESOURCE_EXHAUSTED at once and health answers; once the two are let go, a slot is free again."""
    from service.config import ServerConfig
    from service.engine import Engine
    from service.server import Server

    release, entered = threading.Event(), threading.Semaphore(0)
    extrapolate = Engine.extrapolate

    def held(self, *args, **kwargs):
        entered.release()
        assert release.wait(TIMEOUT)
        return extrapolate(self, *args, **kwargs)

    monkeypatch.setattr(Engine, "extrapolate", held)
    server = Server(ServerConfig(port=0, artifacts=artifacts, recordings=tmp_path, log_calls=False,
                                 max_concurrent_rpcs=2, threads=1)).start()
    channel = grpc.insecure_channel(server.address)
    try:
        nudge = nudge_grpc.NudgeStub(channel)
        health = health_pb2_grpc.HealthStub(channel)
        admitted = [nudge.Extrapolate.future(SLOW, timeout=TIMEOUT) for _ in range(2)]
        assert entered.acquire(timeout=TIMEOUT)  # one computes (held); the other waits for the one thread
        deadline = time.monotonic() + TIMEOUT
        while server.admission.in_flight < 2 and time.monotonic() < deadline:
            time.sleep(0.005)
        assert server.admission.in_flight == 2
        refused = []
        for _ in range(6):
            t0 = time.monotonic()
            with pytest.raises(grpc.RpcError) as e:
                nudge.Extrapolate(SLOW, timeout=5.0)  # a call admitted past the limit would hang to its deadline
            refused.append((e.value.code(), e.value.details(), time.monotonic() - t0))
            assert health.Check(health_pb2.HealthCheckRequest(), timeout=TIMEOUT).status == \
                health_pb2.HealthCheckResponse.SERVING
        assert all(code == grpc.StatusCode.RESOURCE_EXHAUSTED for code, _, _ in refused), refused
        assert all("limit of 2 calls in flight" in d and "--max-concurrent-rpcs" in d for _, d, _ in refused)
        assert max(t for _, _, t in refused) < 2.0  # at once: not after the held calls (they wait for us)
        assert server.admission.in_flight == 2
        release.set()
        assert all(len(c.result(timeout=TIMEOUT).steps) == 64 for c in admitted)
        assert len(nudge.Extrapolate(SLOW, timeout=TIMEOUT).steps) == 64  # a slot is free again
    finally:
        release.set()
        channel.close()
        server.stop(0)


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
