"""Recordings that cannot fill the disk or lie: retention, a temporary name until complete,
leftovers of a crash cleaned and reported at start, a full disk answered RESOURCE_EXHAUSTED, recording on
request bounded by a server flag."""

from __future__ import annotations

import os
import signal
import threading
import time

import grpc
import numpy as np
import pytest

from nudge.domains import get_domain
from nudge.v1 import nudge_pb2 as pb
from service.ops import retention
from service.ops.retention import Retention, RetentionPolicy, clean_leftovers, is_complete
from service.recording.recorder import Recorder
from tests.support.in_process import serving
from tests.support.rpc import TIMEOUT, example, rpc_error, stub, tensor
from tools.server_process import ServerProcess
from tools.synthetic_recordings import call, random_context

REACHER = get_domain("reacher")
D = 8


def _recorder(directory, **limits) -> Recorder:
    rng = np.random.default_rng(0)
    return Recorder(directory, {"reacher": random_context(rng, D)},
                    RetentionPolicy(directory, Retention(**limits)) if limits else None)


def _write(recorder, n):
    rng = np.random.default_rng(1)
    return [call(recorder, "describe", REACHER, rng, D) for _ in range(n)]


def test_retention_keeps_the_newest_files_within_the_count(tmp_path):
    paths = _write(_recorder(tmp_path, max_files=3), 5)
    assert sorted(p.name for p in tmp_path.glob("*.rrd")) == sorted(p.name for p in paths[-3:])
    assert not list(tmp_path.glob(".*"))  # no temporary file is left


def test_retention_keeps_the_directory_under_its_bytes(tmp_path):
    size = _write(_recorder(tmp_path / "probe"), 1)[0].stat().st_size
    rec = _recorder(tmp_path / "capped", max_bytes=int(2.5 * size))
    for _ in range(5):
        _write(rec, 1)
        assert sum(p.stat().st_size for p in (tmp_path / "capped").glob("*.rrd")) <= 2.5 * size
    assert len(list((tmp_path / "capped").glob("*.rrd"))) == 2


def test_retention_removes_files_past_their_age(tmp_path):
    old, new = _write(_recorder(tmp_path), 2)
    os.utime(old, (time.time() - 7200, time.time() - 7200))
    removed = RetentionPolicy(tmp_path, Retention(max_age_s=3600)).make_room()
    assert removed == [old.name] and new.is_file()


def test_every_published_file_is_complete(tmp_path):
    assert all(is_complete(p) for p in _write(_recorder(tmp_path), 3))


def test_leftovers_are_removed_and_reported(tmp_path, caplog):
    good = _write(_recorder(tmp_path), 1)[0]
    (tmp_path / ".adjust-reacher-x.rrd.partial").write_bytes(b"RRF2 half a file")
    (tmp_path / "adjust-reacher-empty.rrd").write_bytes(b"")
    (tmp_path / "adjust-reacher-cut.rrd").write_bytes(good.read_bytes()[:-20])
    with caplog.at_level("WARNING", logger="service.recordings"):
        removed = clean_leftovers(tmp_path)
    assert sorted(removed) == [".adjust-reacher-x.rrd.partial", "adjust-reacher-cut.rrd", "adjust-reacher-empty.rrd"]
    assert [p.name for p in tmp_path.iterdir()] == [good.name]
    assert "removed 3 incomplete recording(s)" in caplog.text


def test_a_full_disk_is_resource_exhausted_and_leaves_no_file(artifacts, tmp_path, monkeypatch):
    monkeypatch.setattr(retention, "MIN_FREE_BYTES", 1 << 62)  # no disk has that much free
    with serving(artifacts, tmp_path) as server:
        error = rpc_error(stub(server).Adjust, pb.AdjustRequest(trajectory=tensor(example()), feedback="up",
                                                                record=True))
        assert error.code() == grpc.StatusCode.RESOURCE_EXHAUSTED and "disk" in error.details()
        # the call itself still works without a recording
        assert stub(server).Adjust(pb.AdjustRequest(trajectory=tensor(example()), feedback="up"), timeout=TIMEOUT)
    assert not list(tmp_path.iterdir())


def test_recording_on_request_can_be_turned_off(artifacts, start_server):
    server = start_server(artifacts, "--no-allow-recording")
    error = rpc_error(stub(server).Describe, pb.DescribeRequest(before=tensor(example()), after=tensor(example()),
                                                                record=True))
    assert error.code() == grpc.StatusCode.FAILED_PRECONDITION and "--no-allow-recording" in error.details()
    assert not stub(server).Info(pb.InfoRequest(), timeout=TIMEOUT).limits.recording_allowed


def test_sigkill_during_writes_leaves_no_incomplete_file_and_the_restart_reports(artifacts, tmp_path):
    """SIGKILL during writes once left zero-byte and footerless .rrd files under final names."""
    recordings = tmp_path / "rec"
    server = ServerProcess(artifacts, recordings, extra_args=("--record-all",))
    server.start()
    nudge = stub(server)
    stop = threading.Event()
    request = pb.DescribeRequest(before=tensor(example()), after=tensor(example("reacher", "after")))

    def caller():
        while not stop.is_set():
            try:
                nudge.Describe(request, timeout=TIMEOUT)
            except grpc.RpcError:
                return

    threads = [threading.Thread(target=caller) for _ in range(3)]
    for t in threads:
        t.start()
    deadline = time.monotonic() + 30
    while len(list(recordings.glob("*.rrd"))) < 3 and time.monotonic() < deadline:
        time.sleep(0.02)
    server.stop(signal.SIGKILL)
    stop.set()
    for t in threads:
        t.join()
    finals = list(recordings.glob("*.rrd"))
    assert finals and all(is_complete(p) for p in finals), [p.name for p in finals if not is_complete(p)]
    (recordings / ".describe-reacher-planted.rrd.partial").write_bytes(b"")  # one leftover for certain
    again = ServerProcess(artifacts, recordings)
    try:
        again.start()
        again.stop()  # log lines are queued (service.ops.logs): every one is written once it has exited
        log = again.output
    finally:
        again.close()
    assert "incomplete recording(s) left by an interrupted run" in log and "planted" in log
    assert not list(recordings.glob(".*")) and all(is_complete(p) for p in recordings.glob("*.rrd"))
    server.close()
