"""Making calls in tests: wire tensors through the shared codec, stubs, expected failures, examples."""

from __future__ import annotations

from pathlib import Path

import grpc
import numpy as np
import pytest

from clients.examples import example_trajectory
from nudge import wire
from nudge.v1 import nudge_pb2 as pb
from nudge.v1 import nudge_pb2_grpc as pb_grpc

REPO = Path(__file__).resolve().parents[2]
TIMEOUT = 30.0
"""Per-call deadline of the tests: generous on a busy 2-core machine."""


def tensor(a, values: bool = False, **override) -> pb.Tensor:
    """``a`` as a Tensor (shared codec), then with the fields in ``override`` set as given (to break it)."""
    t = wire.to_tensor(a, values)
    for k, v in override.items():
        if k == "shape":  # a repeated field: replaced in place
            del t.shape[:]
            t.shape.extend(v)
        else:
            setattr(t, k, v)
    return t


def array(t: pb.Tensor) -> np.ndarray:
    assert bool(t.data) != bool(t.values), "exactly one payload"
    return wire.to_array(t)


def stub(server) -> pb_grpc.NudgeStub:
    return pb_grpc.NudgeStub(server.channel())


def example(domain: str = "reacher", which: str = "before") -> np.ndarray:
    return example_trajectory(domain, which).astype(np.float32)


def rpc_error(call, request) -> grpc.RpcError:
    """Make the call, expecting it to fail; returns the error."""
    with pytest.raises(grpc.RpcError) as info:
        call(request, timeout=TIMEOUT)
    return info.value


def settled_output(server) -> str:
    """The server's output once every call made so far has its log line: the log is written by a thread of
    its own (service/ops/logs.py), so a test that checks what the log does NOT say first makes a marker call (an
    unknown domain, answered with an error the log names) and waits for its line, which comes after all
    earlier ones."""
    import time
    import uuid

    marker = f"log-marker-{uuid.uuid4().hex[:8]}"
    with pytest.raises(grpc.RpcError):
        stub(server).Encode(pb.EncodeRequest(domain=marker, feedback="x"), timeout=TIMEOUT)
    deadline = time.monotonic() + 10
    while marker not in server.output:
        if time.monotonic() > deadline:
            raise AssertionError(f"the server's log never showed the marker call {marker}")
        time.sleep(0.01)
    return server.output
