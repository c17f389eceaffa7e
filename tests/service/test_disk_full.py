"""A full or hung recordings disk: the write fails cleanly (RESOURCE_EXHAUSTED, no file) and the next one
succeeds once there is room; a call waiting for its turn to write keeps to its own deadline and gives its
compute thread back; health says NOT_SERVING while a write stalls, SERVING again after, by itself.

Before: ENOSPC inside rerun's file writer answered INTERNAL ("File-writer thread shut down prematurely")
and could leave a call blocked in it for good, holding the writer's turn; every later recorded call, and
every heavy call queued behind them on the compute pool, timed out while health said SERVING."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import threading
import time

import grpc
import pytest
from grpc_health.v1 import health_pb2, health_pb2_grpc

from nudge.v1 import nudge_pb2 as pb
from nudge.v1 import nudge_pb2_grpc as pb_grpc
from service.config import ServerConfig
from service.server import Server
from tests.support.rpc import REPO, example, tensor

# Runs in a private mount namespace (unshare): a 1 MiB tmpfs as the recordings disk, filled but for a
# little room, so that the file's write meets ENOSPC part of the way through.
FULL_DISK_SCRIPT = r"""
import json, os, sys
from pathlib import Path
import numpy as np
from nudge.domains import get_domain
from service.ops import retention
from service.ops.retention import RecordingsFull, is_complete
from service.recording.recorder import Recorder
from tools.synthetic_recordings import call, random_context

disk = Path(sys.argv[1])
os.system(f"mount -t tmpfs -o size=1m tmpfs {disk}")
retention.MIN_FREE_BYTES = 0  # the check before writing passes: the write itself meets the full disk
rng = np.random.default_rng(0)
d = get_domain("reacher")
recorder = Recorder(disk / "rec", {"reacher": random_context(rng, 8)})
size = call(recorder, "extrapolate", d, rng, 8).stat().st_size
for p in (disk / "rec").glob("*.rrd"):
    p.unlink()
filler = disk / "filler"
with open(filler, "wb") as f:
    try:
        f.write(b"\0" * (2 << 20))
    except OSError:
        pass
os.truncate(filler, max(0, os.path.getsize(filler) - size // 2))  # room for half a file
out = {"size": size}
try:
    call(recorder, "extrapolate", d, rng, 8)
    out["full"] = "written"
except RecordingsFull as e:
    out["full"] = "RecordingsFull: " + str(e)
out["left_behind"] = sorted(p.name for p in (disk / "rec").iterdir())
filler.unlink()  # the disk frees
path = call(recorder, "extrapolate", d, rng, 8)
out["after"] = is_complete(path)
recorder.close()
print(json.dumps(out))
"""


def _unshare_works() -> bool:
    if shutil.which("unshare") is None:
        return False
    r = subprocess.run(["unshare", "-rm", "sh", "-c", "mount -t tmpfs -o size=64k tmpfs /tmp"],
                       capture_output=True, timeout=30)
    return r.returncode == 0


@pytest.mark.skipif(not _unshare_works(), reason="needs unshare -rm (a private mount namespace) for a tmpfs")
def test_enospc_while_writing_is_resource_exhausted_and_the_next_write_succeeds(tmp_path):
    disk = tmp_path / "disk"
    disk.mkdir()
    r = subprocess.run(["unshare", "-rm", sys.executable, "-c", FULL_DISK_SCRIPT, str(disk)], cwd=REPO,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-3000:]
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["full"].startswith("RecordingsFull") and "disk is full" in out["full"], out
    assert out["left_behind"] == [], out  # neither a partial nor a final name
    assert out["after"] is True


def _server(tmp_path, artifacts, **kw) -> Server:
    return Server(ServerConfig(port=0, artifacts=artifacts, recordings=tmp_path / "rec", log_calls=False,
                               **kw)).start()


def _recorder(server: Server):
    return server.recorder.get()  # the Recorder behind the deferred import


def test_a_call_waiting_to_write_keeps_to_its_deadline_and_frees_its_thread(artifacts, tmp_path):
    """One compute thread; another write holds the turn. The recorded call ends at its deadline, and a
    heavy unrecorded call (verified Extrapolate) then gets that thread and is answered."""
    server = _server(tmp_path, artifacts, threads=1)
    channel = grpc.insecure_channel(server.address)
    nudge = pb_grpc.NudgeStub(channel)
    recorder = _recorder(server)
    try:
        with recorder._write_lock:  # another call's write holds the turn
            t0 = time.monotonic()
            with pytest.raises(grpc.RpcError) as waited:
                nudge.Adjust(pb.AdjustRequest(trajectory=tensor(example()), feedback="up", record=True), timeout=1.0)
            assert waited.value.code() == grpc.StatusCode.DEADLINE_EXCEEDED
            # the waiting call gave the one compute thread back at its deadline
            answer = nudge.Extrapolate(pb.ExtrapolateRequest(trajectory=tensor(example()), feedback="up",
                                                             lambdas=[0.5, 1.0], verify=True), timeout=10.0)
            assert len(answer.steps) == 2 and time.monotonic() - t0 < 11
        assert not list((tmp_path / "rec").glob("*.rrd"))
    finally:
        channel.close()
        server.stop(0)


def _health(channel) -> int:
    return health_pb2_grpc.HealthStub(channel).Check(health_pb2.HealthCheckRequest(service="nudge.v1.Nudge"),
                                                     timeout=5).status


def _wait_for(channel, status, within_s: float = 10.0) -> bool:
    end = time.monotonic() + within_s
    while time.monotonic() < end:
        if _health(channel) == status:
            return True
        time.sleep(0.05)
    return False


def test_health_is_not_serving_while_a_write_stalls_and_serving_after(artifacts, tmp_path, monkeypatch):
    from service.ops import readiness

    monkeypatch.setattr(readiness, "STALLED_S", 0.3)
    monkeypatch.setattr(readiness, "POLL_S", 0.05)
    server = _server(tmp_path, artifacts)
    channel = grpc.insecure_channel(server.address)
    nudge = pb_grpc.NudgeStub(channel)
    recorder = _recorder(server)
    release = threading.Event()
    held = threading.Event()

    def stalled_write():
        with recorder._turn("a write on a hung disk"):
            held.set()
            release.wait(30)

    writer = threading.Thread(target=stalled_write)
    try:
        assert _health(channel) == health_pb2.HealthCheckResponse.SERVING
        writer.start()
        held.wait(10)
        assert _wait_for(channel, health_pb2.HealthCheckResponse.NOT_SERVING)
        # a recorded call is refused at once, saying why, rather than queued behind the stalled write
        with pytest.raises(grpc.RpcError) as refused:
            nudge.Describe(pb.DescribeRequest(before=tensor(example()), after=tensor(example()), record=True),
                           timeout=10)
        assert refused.value.code() == grpc.StatusCode.UNAVAILABLE and "hung" in refused.value.details()
        release.set()
        writer.join(10)
        assert _wait_for(channel, health_pb2.HealthCheckResponse.SERVING)  # recovered by itself
        assert nudge.Describe(pb.DescribeRequest(before=tensor(example()), after=tensor(example()), record=True),
                              timeout=30).recording
    finally:
        release.set()
        channel.close()
        server.stop(0)


def test_a_full_disk_takes_a_server_that_records_every_call_out_of_service_until_it_frees(
        artifacts, tmp_path, monkeypatch):
    from service.ops import readiness, retention

    monkeypatch.setattr(readiness, "POLL_S", 0.05)
    server = _server(tmp_path, artifacts, record_all=True)
    channel = grpc.insecure_channel(server.address)
    try:
        assert _health(channel) == health_pb2.HealthCheckResponse.SERVING
        monkeypatch.setattr(retention, "MIN_FREE_BYTES", 1 << 62)  # no disk has that much free
        assert _wait_for(channel, health_pb2.HealthCheckResponse.NOT_SERVING)
        monkeypatch.setattr(retention, "MIN_FREE_BYTES", 0)  # room again
        assert _wait_for(channel, health_pb2.HealthCheckResponse.SERVING)
    finally:
        channel.close()
        server.stop(0)


def test_the_disk_message_never_contradicts_itself(tmp_path, monkeypatch):
    """A disk 1 byte short of the 64 MiB kept free read "67 MB free (under 67 MB)"."""
    from collections import namedtuple

    from service.ops import retention

    usage = namedtuple("usage", "total used free")
    for free in (retention.MIN_FREE_BYTES - 1, retention.MIN_FREE_BYTES - 50_000, 66_900_000, 0):
        monkeypatch.setattr(retention.shutil, "disk_usage", lambda path, f=free: usage(1 << 40, 0, f))
        with pytest.raises(retention.RecordingsFull) as full:
            retention.check_free(tmp_path)
        message = str(full.value)
        numbers = [float(w) for w in message.replace(",", " ").split() if w.replace(".", "", 1).isdigit()]
        assert len(numbers) == 2 and numbers[0] < numbers[1], message
        assert numbers[0] <= free / 2**20 and numbers[1] >= retention.MIN_FREE_BYTES / 2**20, message
