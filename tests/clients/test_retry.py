"""Retry with backoff on UNAVAILABLE only, and bounded: no server needed beyond a tiny health-only one."""

from __future__ import annotations

import threading
import time
from concurrent import futures

import grpc
import pytest
from grpc_health.v1 import health, health_pb2, health_pb2_grpc

from clients.client import NudgeClient, NudgeClientError
from clients.serverproc import free_port


@pytest.mark.parametrize("retries", [0, 2])
def test_a_closed_port_fails_after_the_bounded_number_of_tries(retries):
    with NudgeClient(f"127.0.0.1:{free_port()}", retries=retries, backoff=0.05, max_backoff=0.2) as c:
        t0 = time.monotonic()
        with pytest.raises(NudgeClientError) as e:
            c.info()
        elapsed = time.monotonic() - t0
    assert e.value.code == grpc.StatusCode.UNAVAILABLE and e.value.attempts == retries + 1
    # jittered pauses lie in [0.5, 1] x (0.05, 0.1, ...): at least half the first ones, and well bounded
    assert 0.5 * sum(0.05 * 2 ** k for k in range(retries)) <= elapsed < 3.0


def test_retry_reaches_a_server_that_comes_up_late():
    port = free_port()
    server = grpc.server(futures.ThreadPoolExecutor(max_workers=2))
    servicer = health.HealthServicer()
    servicer.set("", health_pb2.HealthCheckResponse.SERVING)
    health_pb2_grpc.add_HealthServicer_to_server(servicer, server)
    server.add_insecure_port(f"127.0.0.1:{port}")
    starter = threading.Timer(0.3, server.start)
    starter.start()
    try:
        with NudgeClient(f"127.0.0.1:{port}", retries=8, backoff=0.05, max_backoff=0.2) as c:
            assert c.health() == "SERVING"
    finally:
        starter.join()
        server.stop(None)


def test_other_errors_are_not_retried():
    # a health server without the Nudge service: UNIMPLEMENTED, raised at the first attempt
    port = free_port()
    server = grpc.server(futures.ThreadPoolExecutor(max_workers=2))
    health_pb2_grpc.add_HealthServicer_to_server(health.HealthServicer(), server)
    server.add_insecure_port(f"127.0.0.1:{port}")
    server.start()
    try:
        with NudgeClient(f"127.0.0.1:{port}", retries=5) as c:
            with pytest.raises(NudgeClientError) as e:
                c.info()
        assert e.value.code == grpc.StatusCode.UNIMPLEMENTED and e.value.attempts == 1
    finally:
        server.stop(None)


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match="timeout"):
        NudgeClient(timeout=0)
    with pytest.raises(ValueError, match="retries"):
        NudgeClient(retries=-1)
