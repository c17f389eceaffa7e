"""One process's /metrics (off by default, on a separate port with --metrics-port), reflection under v1
and v1alpha, and the max-connection-age option reaching grpc."""

from __future__ import annotations

import urllib.request

import grpc
from grpc_reflection.v1alpha import reflection_pb2 as rpb

from clients.client import NudgeClient
from service.config import ServerConfig
from service.server import channel_options
from tests.support.rpc import example
from tools.server_process import free_port


def test_metrics_count_requests_by_method_and_code(artifacts, start_server):
    port = free_port()
    server = start_server(artifacts, "--metrics-port", str(port))
    with NudgeClient(server.target, retries=0) as c:
        c.adjust(example("reacher"), "reach higher", verify=True)
        c.echo(b"x")
        try:
            c.adjust(example("reacher"), "fly to the moon")
        except Exception:
            pass
    with urllib.request.urlopen(f"http://127.0.0.1:{port}/metrics", timeout=10) as r:
        text = r.read().decode()
    assert 'nudge_requests_total{code="OK",method="Adjust"} 1.0' in text
    assert 'nudge_requests_total{code="INVALID_ARGUMENT",method="Adjust"} 1.0' in text
    assert 'nudge_request_seconds_bucket{code="OK",le="0.0005",method="Echo"}' in text
    assert 'nudge_verifications_total{domain="reacher",result=' in text
    assert "nudge_recordings_bytes " in text


def test_metrics_are_off_by_default(server):
    assert ServerConfig().metrics_port == 0
    assert "--metrics-port" not in server.extra_args


def test_reflection_answers_under_v1_and_v1alpha(server):
    with grpc.insecure_channel(server.target) as ch:
        for package in ("grpc.reflection.v1", "grpc.reflection.v1alpha"):
            call = ch.stream_stream(f"/{package}.ServerReflection/ServerReflectionInfo",
                                    request_serializer=rpb.ServerReflectionRequest.SerializeToString,
                                    response_deserializer=rpb.ServerReflectionResponse.FromString)
            (answer,) = list(call(iter([rpb.ServerReflectionRequest(list_services="")]), timeout=10))
            names = {s.name for s in answer.list_services_response.service}
            assert {"nudge.v1.Nudge", "grpc.health.v1.Health", "grpc.reflection.v1.ServerReflection",
                    "grpc.reflection.v1alpha.ServerReflection"} <= names


def test_max_connection_age_reaches_grpc():
    opts = dict(channel_options(ServerConfig(max_connection_age_s=30, grace_s=5)))
    assert opts["grpc.max_connection_age_ms"] == 30000 and opts["grpc.max_connection_age_grace_ms"] == 6000
    assert "grpc.max_connection_age_ms" not in dict(channel_options(ServerConfig(max_connection_age_s=0)))
    assert opts["grpc.so_reuseport"] == 0
