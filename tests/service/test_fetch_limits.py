"""FetchRecording under hostile readers: slow streams never take a computing call's place, a stream not
read within the server's limit is cut off saying so, too many streams are refused, and a name the file
system cannot take is INVALID_ARGUMENT (it was INTERNAL, ENAMETOOLONG from ``Path.is_file()``)."""

from __future__ import annotations

import time

import grpc
import pytest

from nudge.v1 import nudge_pb2 as pb
from tests.support.rpc import TIMEOUT, rpc_error, settled_output, stub

BIG = "big.rrd"
BIG_BYTES = 64 << 20
"""Far more than any flow-control window holds: a reader that stops after one piece leaves the server
with pieces it cannot send."""


def _plant(server) -> None:
    with open(server.recordings / BIG, "wb") as f:  # sparse: no disk is spent on it
        f.truncate(BIG_BYTES)


def _stalled_streams(nudge, n: int) -> list:
    """``n`` streams that read one piece each, then stop reading (left open)."""
    streams = []
    for _ in range(n):
        s = nudge.FetchRecording(pb.FetchRecordingRequest(name=BIG), timeout=60)
        assert next(s).offset == 0
        streams.append(s)
    return streams


def test_slow_readers_never_refuse_the_computing_calls(artifacts, start_server):
    """More slow readers than the call limit (2): Info and Echo are still answered; beyond the stream limit
    Info advertises, the next stream is refused, naming its flag."""
    server = start_server(artifacts, "--max-concurrent-rpcs", "2")
    _plant(server)
    nudge = stub(server)
    streams = _stalled_streams(nudge, 3)
    try:
        time.sleep(0.5)  # the server's writes now wait for readers that do not read
        info = nudge.Info(pb.InfoRequest(), timeout=TIMEOUT)
        assert nudge.Echo(pb.EchoRequest(payload=b"x"), timeout=TIMEOUT).payload == b"x"
        assert info.limits.max_concurrent_rpcs == 2 and info.limits.max_fetch_streams == 4
        streams += _stalled_streams(nudge, info.limits.max_fetch_streams - len(streams))
        with pytest.raises(grpc.RpcError) as refused:
            next(nudge.FetchRecording(pb.FetchRecordingRequest(name=BIG), timeout=TIMEOUT))
        assert refused.value.code() == grpc.StatusCode.RESOURCE_EXHAUSTED
        assert "--max-fetch-streams" in refused.value.details()
    finally:
        for s in streams:
            s.cancel()


def test_a_stream_not_read_in_time_is_cut_off_and_its_place_freed(artifacts, start_server):
    server = start_server(artifacts, "--fetch-stream-s", "1", "--max-fetch-streams", "1")
    _plant(server)
    nudge = stub(server)
    info = nudge.Info(pb.InfoRequest(), timeout=TIMEOUT)
    assert info.limits.fetch_stream_seconds == 1.0
    (stream,) = _stalled_streams(nudge, 1)
    time.sleep(2.0)  # past the server's limit without reading
    with pytest.raises(grpc.RpcError) as cut:
        for _ in stream:
            pass
    assert cut.value.code() == grpc.StatusCode.DEADLINE_EXCEEDED and "--fetch-stream-s" in cut.value.details()
    # its place is free again: a small file is streamed whole by the next reader
    (server.recordings / "small.rrd").write_bytes(b"R" * 1000)
    pieces = list(nudge.FetchRecording(pb.FetchRecordingRequest(name="small.rrd"), timeout=TIMEOUT))
    assert b"".join(p.data for p in pieces) == b"R" * 1000


@pytest.mark.parametrize("name", ["a" * 300 + ".rrd", "a" * 255 + "/" + "b" * 256 + ".rrd", "é" * 200 + ".rrd"])
def test_a_name_the_file_system_cannot_take_is_invalid_argument(server, name):
    error = rpc_error(lambda r, timeout: list(stub(server).FetchRecording(r, timeout=timeout)),
                      pb.FetchRecordingRequest(name=name))
    assert error.code() == grpc.StatusCode.INVALID_ARGUMENT, error.details()
    assert "recording's name" in error.details() and len(error.details()) < 300
    assert "internal error" not in settled_output(server)
