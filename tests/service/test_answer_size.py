"""Answers within the message limit: a request Info allows is answered, or refused before the work with a
message naming the limit, and the call log says what the client got.

Before: 64 trajectories x 64 λ with verify computed for 0.7 s, then gRPC refused the 10 MB answer (4 MiB
limit): the client got RESOURCE_EXHAUSTED "Sent message larger than max" while the call log said OK."""

from __future__ import annotations

import math

import grpc
import numpy as np

from nudge.v1 import nudge_pb2 as pb
from tests.support.rpc import TIMEOUT, example, rpc_error, settled_output, stub, tensor

LAMBDAS = list(np.linspace(-2.0, 2.0, 64))


def _log_codes(server, method: str) -> list[str]:
    return [line.split("code=")[1].split()[0] for line in settled_output(server).splitlines()
            if f" {method} domain=" in line or line.startswith(f"{method} domain=")]


def test_the_largest_batch_info_allows_is_answered_or_refused_before_the_work(artifacts, start_server):
    server = start_server(artifacts)
    nudge = stub(server)
    info = nudge.Info(pb.InfoRequest(), timeout=TIMEOUT)
    limits, reacher = info.limits, next(d for d in info.domains if d.name == "reacher")
    batch = np.stack([example()] * limits.max_batch)
    request = pb.ExtrapolateRequest(trajectory=tensor(batch), feedback="reach higher",
                                    lambdas=LAMBDAS[:limits.max_lambdas], verify=True)
    steps = limits.max_batch * limits.max_lambdas
    # by hand: each verified step carries two float32 trajectories of 51 x 4 (816 bytes each)
    assert steps * 2 * 51 * 4 * 4 > limits.max_message_bytes
    assert reacher.max_verified_extrapolate_steps < steps
    error = rpc_error(nudge.Extrapolate, request)
    assert error.code() == grpc.StatusCode.RESOURCE_EXHAUSTED
    assert "max_message_bytes" in error.details() and f"{limits.max_message_bytes:,}" in error.details()
    assert "Sent message larger" not in error.details()  # the server's own words, not gRPC's after the work
    # as many verified steps as Info says fit: answered
    lambdas = max(1, reacher.max_verified_extrapolate_steps // limits.max_batch)
    fits = pb.ExtrapolateRequest(trajectory=tensor(batch), feedback="reach higher", lambdas=LAMBDAS[:lambdas],
                                 verify=True)
    channel = grpc.insecure_channel(server.target, options=[("grpc.max_receive_message_length", 64 << 20)])
    try:
        answer = stub_of(channel).Extrapolate(fits, timeout=120)
    finally:
        channel.close()
    assert len(answer.items) == limits.max_batch and all(len(i.steps) == lambdas for i in answer.items)
    assert answer.ByteSize() <= limits.max_message_bytes
    assert _log_codes(server, "Extrapolate")[-2:] == ["RESOURCE_EXHAUSTED", "OK"]


def stub_of(channel):
    from nudge.v1 import nudge_pb2_grpc as pb_grpc

    return pb_grpc.NudgeStub(channel)


def test_an_answer_over_the_limit_is_refused_naming_it_and_logged_as_refused(artifacts, start_server):
    """A verified Adjust batch whose request fits a small limit and whose answer (decoded, realized and
    actions per item) does not."""
    limit = 20_000
    server = start_server(artifacts, "--max-message-bytes", str(limit))
    items = 16
    request = pb.AdjustRequest(trajectory=tensor(np.stack([example()] * items)), feedback="reach higher",
                               verify=True)
    assert request.ByteSize() < limit < items * 2 * math.prod((51, 4)) * 4  # by hand: two trajectories per item
    error = rpc_error(stub(server).Adjust, request)
    assert error.code() == grpc.StatusCode.RESOURCE_EXHAUSTED
    assert "max_message_bytes" in error.details() and f"{limit:,}" in error.details()
    assert _log_codes(server, "Adjust")[-1] == "RESOURCE_EXHAUSTED"
