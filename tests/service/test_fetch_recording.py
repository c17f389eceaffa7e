"""FetchRecording against a real server: a recording's bytes come back whole, in pieces, and no name
reaches a file outside the recordings directory."""

from __future__ import annotations

import os

import grpc
import pytest

from clients.client import NudgeClient, NudgeClientError
from nudge.errors import InvalidInput, NotFound, TooLarge
from nudge.v1 import nudge_pb2 as pb
from service.recording import fetch
from tests.support.rpc import TIMEOUT, example, stub, tensor


def _recorded(server) -> str:
    r = stub(server).Adjust(pb.AdjustRequest(trajectory=tensor(example("reacher")), feedback="reach higher",
                                             verify=True, record=True), timeout=TIMEOUT)
    assert r.recording
    return r.recording


def test_fetch_returns_the_files_bytes_in_order(server, tmp_path):
    name = _recorded(server)
    on_server = (server.recordings / os.path.basename(name)).read_bytes()
    pieces = list(stub(server).FetchRecording(pb.FetchRecordingRequest(name=os.path.basename(name)), timeout=TIMEOUT))
    assert b"".join(p.data for p in pieces) == on_server
    assert [p.offset for p in pieces] == [sum(len(q.data) for q in pieces[:k]) for k in range(len(pieces))]
    assert {p.total_bytes for p in pieces} == {len(on_server)}
    # the client's copy, named as the response names it (today an absolute path inside the directory)
    with NudgeClient(server.target) as c:
        assert c.fetch_recording(name, tmp_path / "copy.rrd") == len(on_server)
    assert (tmp_path / "copy.rrd").read_bytes() == on_server
    assert [p.name for p in tmp_path.iterdir()] == ["copy.rrd"], "no partial file left behind"


@pytest.mark.parametrize("name, code", [
    ("", grpc.StatusCode.INVALID_ARGUMENT),
    ("../server.log", grpc.StatusCode.INVALID_ARGUMENT),
    ("../../../../../../etc/passwd", grpc.StatusCode.INVALID_ARGUMENT),
    ("/etc/passwd", grpc.StatusCode.INVALID_ARGUMENT),
    ("x/../../escape.rrd", grpc.StatusCode.INVALID_ARGUMENT),
    ("nul\x00.rrd", grpc.StatusCode.INVALID_ARGUMENT),
    ("adjust-reacher-19700101T000000-000001.rrd", grpc.StatusCode.NOT_FOUND),
])
def test_fetch_refuses_names_outside_the_directory(server, name, code):
    with pytest.raises(grpc.RpcError) as e:
        list(stub(server).FetchRecording(pb.FetchRecordingRequest(name=name), timeout=TIMEOUT))
    assert e.value.code() == code, e.value.details()
    assert "Traceback" not in (e.value.details() or "")


def test_resolve_follows_links_and_suffixes(tmp_path):
    root = tmp_path / "recordings"
    root.mkdir()
    (tmp_path / "secret.rrd").write_bytes(b"x")
    (root / "link.rrd").symlink_to(tmp_path / "secret.rrd")
    (root / "notes.txt").write_text("x")
    (root / "ok.rrd").write_bytes(b"rrd")
    with pytest.raises(InvalidInput, match="outside"):
        fetch.resolve(root, "link.rrd")
    with pytest.raises(InvalidInput, match="not a .rrd"):
        fetch.resolve(root, "notes.txt")
    assert fetch.resolve(root, "ok.rrd") == fetch.resolve(root, str(root / "ok.rrd")) == (root / "ok.rrd").resolve()
    (root / "empty.rrd").touch()
    with pytest.raises(NotFound, match="still being written"):
        fetch.pieces(root / "empty.rrd")
    with pytest.raises(TooLarge, match="at most 2"):
        fetch.pieces(root / "ok.rrd", max_bytes=2)
    size, pieces = fetch.pieces(root / "ok.rrd", piece_bytes=2)
    assert size == 3 and list(pieces) == [(0, b"rr"), (2, b"d")]


def test_client_refuses_a_missing_recording(server, tmp_path):
    with NudgeClient(server.target) as c, pytest.raises(NudgeClientError) as e:
        c.fetch_recording("missing.rrd", tmp_path / "x.rrd")
    assert e.value.code == grpc.StatusCode.NOT_FOUND and not list(tmp_path.iterdir())
