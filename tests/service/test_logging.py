"""Log lines a client cannot forge or inflate (unguarded, a newline in `domain` forged a line, a 3.9 MB
domain grew the log by 41 MB over 11 calls, and every health check was logged at INFO)."""

from __future__ import annotations

import json
import time

import grpc
from grpc_health.v1 import health_pb2, health_pb2_grpc

from nudge.v1 import nudge_pb2 as pb
from tests.support.rpc import TIMEOUT, stub


def _settle(server, needle: str) -> str:
    deadline = time.monotonic() + 10
    while needle not in server.output and time.monotonic() < deadline:
        time.sleep(0.02)
    return server.output


def test_client_fields_are_quoted_and_cut(server):
    before = len(server.output)
    for domain in ("x\nFORGED code=OK", "d" * 1_000_000):
        try:
            stub(server).Encode(pb.EncodeRequest(domain=domain, feedback="up"), timeout=TIMEOUT)
        except grpc.RpcError as e:
            assert e.code() == grpc.StatusCode.INVALID_ARGUMENT
    log = _settle(server, "(1000000 chars)")[before:]
    assert not any(line.startswith("FORGED") for line in log.splitlines())
    assert "domain='x\\nFORGED code=OK'" in log and "...(1000000 chars)" in log
    # the megabyte domain's line is short (other tests' lines may still be arriving: the log is queued)
    long_domain = [line for line in log.splitlines() if "ddd" in line]
    assert len(long_domain) == 1 and len(long_domain[0]) < 300, [len(line) for line in long_domain]


def test_json_log_format_and_probes_at_debug(artifacts, start_server):
    server = start_server(artifacts, "--log-format", "json")
    health = health_pb2_grpc.HealthStub(server.channel())
    for _ in range(5):
        health.Check(health_pb2.HealthCheckRequest(), timeout=TIMEOUT)
    stub(server).Info(pb.InfoRequest(), timeout=TIMEOUT)
    log = _settle(server, '"Info domain=- code=OK')
    records = [json.loads(line) for line in log.splitlines() if line.startswith("{")]
    calls = [r for r in records if r["logger"] == "service.calls"]
    assert any(r["message"].startswith("Info domain=- code=OK") for r in calls)
    assert not any(r["message"].startswith("Check") for r in calls)  # probes are DEBUG
    assert all({"time", "level", "logger", "message"} <= set(r) for r in records)
