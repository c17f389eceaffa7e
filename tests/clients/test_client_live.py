"""--connect / NudgeClient.stream_recording: a call's recording shown live in a running Rerun viewer. The
viewer is Rerun's own gRPC proxy (``rerun --serve-grpc``, what ``rerun --serve-web`` and the desktop viewer
listen with), started here on a free loopback port and told to save what reaches it; the test reads that
back."""

from __future__ import annotations

import contextlib
import io
from collections import Counter
import json
import os
import signal
import socket
import subprocess
import time
from pathlib import Path

import pytest
from rerun.chunk import RrdReader

from clients.client import NudgeClient
from clients.live import DEFAULT_VIEWER, ViewerError, viewer_url
from tools.server_process import free_port


def rerun_binary() -> str:
    import rerun_cli

    return str(Path(rerun_cli.__file__).with_name("rerun"))


@contextlib.contextmanager
def viewer(tmp_path: Path):
    """(port, the file the viewer saves what it received into, once stopped)."""
    port, saved = free_port(), tmp_path / "received.rrd"
    proc = subprocess.Popen([rerun_binary(), "--serve-grpc", "--bind", "127.0.0.1", "--port", str(port),
                             "--save", str(saved)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 30
        while True:
            with socket.socket() as s:
                if s.connect_ex(("127.0.0.1", port)) == 0:
                    break
            assert proc.poll() is None and time.monotonic() < deadline, "the viewer did not start"
            time.sleep(0.1)
        yield port, saved
        settle(saved)
    finally:
        os.killpg(proc.pid, signal.SIGINT)  # the viewer finishes its file on Ctrl-C
        try:
            proc.wait(20)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(10)


def settle(path: Path, timeout: float = 20.0) -> None:
    """Wait until the viewer has written what reached it (its file stops growing): stopped at once, it
    dropped the last messages it had received but not yet written."""
    deadline, last = time.monotonic() + timeout, -1
    while time.monotonic() < deadline:
        size = path.stat().st_size if path.exists() else -1
        if size == last and size > 0:
            return
        last = size
        time.sleep(1.0)


def stores(path: Path) -> tuple[list, list, set[str]]:
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a streamed file has no footer: read by a whole-file scan
        r = RrdReader(path)
        recordings, blueprints = r.recordings(), r.blueprints()
        entities = {c.entity_path for c in r.stream(store=recordings[0]).to_chunks()} if recordings else set()
    return recordings, blueprints, entities


def run_cli(*args: str, cwd: Path) -> tuple[int, str, str]:
    from clients.cli import main

    out, err = io.StringIO(), io.StringIO()
    here = os.getcwd()
    os.chdir(cwd)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(list(args))
            except SystemExit as e:
                code = e.code
    finally:
        os.chdir(here)
    return code, out.getvalue(), err.getvalue()


def test_viewer_addresses():
    assert viewer_url(None) == viewer_url("") == DEFAULT_VIEWER == "rerun+http://127.0.0.1:9876/proxy"
    assert viewer_url("9877") == "rerun+http://127.0.0.1:9877/proxy"
    assert viewer_url("rerun+https://viewer.example:443/proxy") == "rerun+https://viewer.example:443/proxy"
    for bad in ("http://127.0.0.1:9876/proxy", "rerun+http://127.0.0.1:9876/", "127.0.0.1:9876"):
        with pytest.raises(ViewerError, match="not one Rerun connects to"):
            viewer_url(bad)


def test_cli_connect_streams_a_verified_adjust_into_a_running_viewer(server, tmp_path):
    with viewer(tmp_path) as (port, received):
        code, out, err = run_cli("adjust", "--feedback", "reach higher", "--connect", str(port), "--save", "call.rrd",
                                 "--json", "--target", server.address, cwd=tmp_path)
        assert code == 0, err
        assert json.loads(out)["streamed_to"] == f"rerun+http://127.0.0.1:{port}/proxy"
    recordings, blueprints, entities = stores(received)
    saved = RrdReader(tmp_path / "call.rrd").recordings()[0]
    # what --save fetched: a verified Adjust's joint angles, torques, tracking error, target and arm
    fetched = Counter()
    for c in RrdReader(tmp_path / "call.rrd").stream().to_chunks():
        fetched[c.entity_path] += c.num_rows
    for e in ("/series/rad/realized", "/series/rad/adjusted", "/series/torque/realized", "/series/tracking/realized",
              "/series/tracking_tip/realized", "/arm/geoms/link1"):
        assert e in fetched, e
    assert fetched["/series/torque/realized"] >= 50 and fetched["/plane/target/mark"] == 1
    # the call's own recording (its ids: its layout applies, two calls are two recordings), and its layout
    assert [(s.application_id, s.recording_id) for s in recordings] == [("nudge-reacher-adjust", saved.recording_id)]
    assert [b.application_id for b in blueprints] == ["nudge-reacher-adjust"]
    for e in ("/series/rad/realized", "/series/torque/realized", "/series/tracking/realized", "/plane/target/mark",
              "/arm/geoms/link0", "/arm/geoms/fingertip"):
        assert e in entities, e


def test_the_python_client_streams_a_recording_it_names(server, tmp_path):
    with NudgeClient(server.address) as c, viewer(tmp_path) as (port, received):
        r = c.extrapolate(_example(), "move right", lambdas=[0, 1], verify=True, record=True)
        streamed = c.stream_recording(r.recording, f"rerun+http://127.0.0.1:{port}/proxy")
        assert streamed.application_id == "nudge-reacher-extrapolate"
    recordings, _, entities = stores(received)
    assert [s.recording_id for s in recordings] == [streamed.recording_id]
    assert "/series/rad/lambda_1" in entities


def test_no_viewer_and_a_bad_address_exit_1_with_one_line(server, tmp_path):
    code, _, err = run_cli("adjust", "--feedback", "reach higher", "--connect", str(free_port()),
                           "--target", server.address, cwd=tmp_path)
    assert code == 1 and "no Rerun viewer listens at rerun+http://127.0.0.1:" in err and "rerun --serve-web" in err
    code, _, err = run_cli("adjust", "--feedback", "reach higher", "--connect", "http://127.0.0.1:9876",
                           "--target", server.address, cwd=tmp_path)
    assert code == 1 and "not one Rerun connects to" in err and "Traceback" not in err


def _example():
    from clients.examples import example_trajectory

    return example_trajectory("reacher")
