"""One batched call with `record` writes one file per item: at most Info's max_recorded_batch of them, so
that no single call pushes every other caller's recordings out of the file cap (a batch of 64 wrote 64
files; 16 such calls emptied a 1000-file cap)."""

from __future__ import annotations

import grpc
import numpy as np

from nudge.v1 import nudge_pb2 as pb
from tests.support.rpc import TIMEOUT, example, rpc_error, stub, tensor


def test_a_recorded_batch_over_the_limit_is_refused_before_any_file(artifacts, start_server):
    server = start_server(artifacts, "--max-recorded-batch", "3")
    nudge = stub(server)
    assert nudge.Info(pb.InfoRequest(), timeout=TIMEOUT).limits.max_recorded_batch == 3
    four = tensor(np.stack([example()] * 4))
    for call, request in ((nudge.Adjust, pb.AdjustRequest(trajectory=four, feedback="up", record=True)),
                          (nudge.Describe, pb.DescribeRequest(before=four, after=four, record=True)),
                          (nudge.Extrapolate, pb.ExtrapolateRequest(trajectory=four, feedback="up", lambdas=[1.0],
                                                                    record=True))):
        error = rpc_error(call, request)
        assert error.code() == grpc.StatusCode.INVALID_ARGUMENT and "max_recorded_batch" in error.details()
    assert not list(server.recordings.glob("*.rrd"))
    # within the limit: one file per item; without `record` the whole batch is served
    answer = nudge.Describe(pb.DescribeRequest(before=tensor(np.stack([example()] * 3)),
                                               after=tensor(np.stack([example()] * 3)), record=True), timeout=TIMEOUT)
    assert len({item.recording for item in answer.items}) == 3 and len(list(server.recordings.glob("*.rrd"))) == 3
    assert len(nudge.Adjust(pb.AdjustRequest(trajectory=four, feedback="up"), timeout=TIMEOUT).items) == 4


def test_the_default_limit_is_far_below_a_full_batch(artifacts, server):
    """By default a full batch (max_batch, 64) with `record` is refused; Info says how many items may record."""
    limits = stub(server).Info(pb.InfoRequest(), timeout=TIMEOUT).limits
    assert 1 <= limits.max_recorded_batch < limits.max_batch
    full = tensor(np.stack([example()] * limits.max_batch))
    error = rpc_error(stub(server).Describe, pb.DescribeRequest(before=full, after=full, record=True))
    assert error.code() == grpc.StatusCode.INVALID_ARGUMENT
