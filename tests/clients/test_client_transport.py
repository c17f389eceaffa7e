"""The client's transport behaviour against tiny in-test gRPC servers: retry with backoff on UNAVAILABLE only,
bounded; other codes raised at once; a malformed answer is a NudgeClientError, not a crash."""

from __future__ import annotations

import contextlib
import threading
import time
from concurrent import futures

import grpc
import pytest
from grpc_health.v1 import health, health_pb2, health_pb2_grpc

from clients.client import NudgeClient, NudgeClientError
from tools.server_process import free_port
from nudge.v1 import nudge_pb2 as pb
from nudge.v1 import nudge_pb2_grpc


def health_servicer(status=health_pb2.HealthCheckResponse.SERVING) -> health.HealthServicer:
    h = health.HealthServicer()
    h.set("", status)
    return h


@contextlib.contextmanager
def tiny_server(*, health_only=None, nudge=None, start_after: float = 0.0):
    """A loopback gRPC server with the given servicers, started now or after ``start_after`` seconds."""
    port = free_port()
    server = grpc.server(futures.ThreadPoolExecutor(max_workers=2))
    if health_only is not None:
        health_pb2_grpc.add_HealthServicer_to_server(health_only, server)
    if nudge is not None:
        nudge_pb2_grpc.add_NudgeServicer_to_server(nudge, server)
    server.add_insecure_port(f"127.0.0.1:{port}")
    starter = threading.Timer(start_after, server.start)
    starter.start()
    try:
        yield f"127.0.0.1:{port}"
    finally:
        starter.join()
        server.stop(None)


@pytest.mark.parametrize("retries", [0, 2])
def test_a_closed_port_fails_after_the_bounded_number_of_tries(retries):
    with NudgeClient(f"127.0.0.1:{free_port()}", retries=retries, backoff=0.05, max_backoff=0.2) as c:
        t0 = time.monotonic()
        with pytest.raises(NudgeClientError) as e:
            c.info()
        elapsed = time.monotonic() - t0
    assert e.value.code == grpc.StatusCode.UNAVAILABLE and e.value.attempts == retries + 1
    # jittered pauses lie in [0.5, 1] x (0.05, 0.1, ...): at least half the nominal ones, and well bounded
    assert 0.5 * sum(0.05 * 2 ** k for k in range(retries)) <= elapsed < 3.0


def test_retry_reaches_a_server_that_comes_up_late():
    with tiny_server(health_only=health_servicer(), start_after=0.3) as target:
        with NudgeClient(target, retries=8, backoff=0.05, max_backoff=0.2) as c:
            assert c.health() == "SERVING"


def test_other_errors_are_not_retried():
    # a server without the Nudge service answers UNIMPLEMENTED: raised at the first attempt
    with tiny_server(health_only=health_servicer()) as target:
        with NudgeClient(target, retries=5) as c:
            with pytest.raises(NudgeClientError) as e:
                c.info()
    assert e.value.code == grpc.StatusCode.UNIMPLEMENTED and e.value.attempts == 1


class _Loading(nudge_pb2_grpc.NudgeServicer):
    def Info(self, request, context):
        context.abort(grpc.StatusCode.UNAVAILABLE, "the server is still loading its models; retry shortly")


def test_a_server_that_answers_unavailable_is_retried_and_not_called_unreachable():
    with tiny_server(nudge=_Loading()) as target:
        with NudgeClient(target, retries=1, backoff=0.01) as c:
            with pytest.raises(NudgeClientError) as e:
                c.info()
    assert e.value.code == grpc.StatusCode.UNAVAILABLE and e.value.attempts == 2
    assert not e.value.unreachable and "still loading" in e.value.details
    with NudgeClient(f"127.0.0.1:{free_port()}", retries=0) as c:
        with pytest.raises(NudgeClientError) as e:
            c.info()
    assert e.value.unreachable


class _Malformed(nudge_pb2_grpc.NudgeServicer):
    def Adjust(self, request, context):
        # a shape that the data does not fill
        return pb.AdjustResponse(domain="reacher",
                                 trajectory=pb.Tensor(shape=[51, 4], dtype=pb.DTYPE_FLOAT32, data=b"\0" * 8))


def test_a_malformed_answer_is_a_client_error():
    with tiny_server(nudge=_Malformed()) as target:
        with NudgeClient(target) as c:
            with pytest.raises(NudgeClientError) as e:
                c.adjust([[0.0] * 4] * 51, "reach higher")
    assert e.value.code == grpc.StatusCode.INTERNAL and "malformed" in e.value.details
    assert "816 bytes) but `data` holds 8 bytes" in e.value.details


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match="timeout"):
        NudgeClient(timeout=0)
    with pytest.raises(ValueError, match="retries"):
        NudgeClient(retries=-1)


class _CutOff(nudge_pb2_grpc.NudgeServicer):
    """Answers every Describe UNAVAILABLE with ``message``, counting the calls that reached it."""

    def __init__(self, message: str):
        self.message, self.calls = message, 0

    def Describe(self, request, context):
        self.calls += 1
        context.abort(grpc.StatusCode.UNAVAILABLE, self.message)


@pytest.mark.parametrize("record, message, attempts", [
    (False, "the server shut down before this call finished", 3),  # no side effect: retried
    (True, "the server shut down before this call finished", 1),  # it may have run: never twice
    (True, "the server is shutting down and did not start this call; retry on another server", 3),  # never ran
])
def test_calls_with_side_effects_are_retried_only_when_they_never_ran(record, message, attempts):
    """A recording call cut off at shutdown was retried by the client and could run twice."""
    import numpy as np

    servicer = _CutOff(message)
    x = np.zeros((51, 4), np.float32)
    with tiny_server(nudge=servicer) as target, NudgeClient(target, retries=2, backoff=0.01) as c:
        with pytest.raises(NudgeClientError) as e:
            c.describe(x, x, record=record)
    assert e.value.code == grpc.StatusCode.UNAVAILABLE and servicer.calls == attempts == e.value.attempts
