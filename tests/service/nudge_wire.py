"""Helpers of the service tests: wire tensors, stubs, and the example trajectories."""

from __future__ import annotations

from pathlib import Path

import grpc
import numpy as np
import pytest

from clients.examples import example_trajectory
from clients.serverproc import free_port  # noqa: F401 - re-exported for the service tests
from nudge.v1 import nudge_pb2 as pb
from nudge.v1 import nudge_pb2_grpc as pb_grpc

REPO = Path(__file__).resolve().parents[2]
TIMEOUT = 30.0
"""Per-call deadline of the tests: generous on a busy 2-core machine."""


def tensor(a, values: bool = False, **override) -> pb.Tensor:
    a = np.asarray(a, np.float32)
    t = pb.Tensor(shape=a.shape, dtype=pb.DTYPE_FLOAT32)
    if values:
        t.values.extend(a.ravel().tolist())
    else:
        t.data = a.astype("<f4").tobytes()
    for k, v in override.items():
        setattr(t, k, v)
    return t


def array(t: pb.Tensor) -> np.ndarray:
    assert t.dtype == pb.DTYPE_FLOAT32
    assert bool(t.data) != bool(t.values), "exactly one payload"
    a = np.frombuffer(t.data, "<f4") if t.data else np.array(t.values, np.float32)
    return a.reshape(tuple(t.shape))


def stub(server) -> pb_grpc.NudgeStub:
    return pb_grpc.NudgeStub(server.channel())


def example(domain: str = "reacher", which: str = "before") -> np.ndarray:
    return example_trajectory(domain, which).astype(np.float32)


def rpc_error(call, request) -> grpc.RpcError:
    """Make the call, expecting it to fail; returns the error."""
    with pytest.raises(grpc.RpcError) as info:
        call(request, timeout=TIMEOUT)
    return info.value
