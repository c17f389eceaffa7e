"""Starting and stopping the server: bad model files stop it at start with a clear message and a non-zero
exit; health goes NOT_SERVING -> SERVING -> NOT_SERVING; SIGTERM lets calls in flight finish; torch is
never imported at serve time."""

from __future__ import annotations

import contextlib
import io
import json
import shutil
import signal
import subprocess
import sys
import threading
import time

import grpc
import pytest
from grpc_health.v1 import health_pb2, health_pb2_grpc

from nudge import manifest as mf
from nudge.v1 import nudge_pb2 as pb
from service.__main__ import main as service_main
from service.ops import admission
from tests.support.rpc import REPO, TIMEOUT, example, stub, tensor
from tools.server_process import free_port


def run_service(*args: str, real_process: bool = False) -> subprocess.CompletedProcess:
    """``python -m service ARGS`` on a free port. In this process (its ``main``, output captured) unless
    ``real_process``: what these tests check is the start's checks and messages, not the interpreter; a
    few keep a real process for the exit status and the stream the message goes to."""
    argv = [*args] if "--port" in args else ["--port", str(free_port()), *args]
    if real_process:
        return subprocess.run([sys.executable, "-m", "service", *argv], cwd=REPO, capture_output=True, text=True,
                              timeout=60)
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = service_main(argv)
        except SystemExit as e:  # argparse
            code = e.code
    return subprocess.CompletedProcess(["python", "-m", "service", *argv], code, out.getvalue(), err.getvalue())


def assert_fails_at_start(result: subprocess.CompletedProcess, *needles: str) -> None:
    assert result.returncode != 0, result.stderr
    assert "serving on" not in result.stdout
    assert "Traceback" not in result.stderr, result.stderr
    for needle in needles:
        assert needle in result.stderr, f"{needle!r} not in {result.stderr!r}"


@pytest.fixture
def copy_of(artifacts, tmp_path):
    """A private copy of the session's artifacts to break."""
    out = tmp_path / "artifacts"
    shutil.copytree(artifacts, out)
    return out


def rehash(directory, name):
    """Write the manifest again with the current sha256 of ``name`` (a replaced file that the hash vouches for)."""
    path = directory / mf.MANIFEST
    d = json.loads(path.read_text())
    d["files"][name] = mf.sha256(directory / name)
    path.write_text(json.dumps(d))


def test_missing_artifacts_directory(tmp_path):
    assert_fails_at_start(run_service("--artifacts", str(tmp_path / "nowhere"), real_process=True), "does not exist",
                          "training pipeline")


def test_empty_artifacts_directory(tmp_path):
    assert_fails_at_start(run_service("--artifacts", str(tmp_path)), "no per-domain directories")


def test_missing_model_file(copy_of):
    (copy_of / "reacher" / "trajectory_decoder.onnx").unlink()
    assert_fails_at_start(run_service("--artifacts", str(copy_of)), "trajectory_decoder.onnx",
                          "listed in the manifest but missing")


def test_missing_manifest(copy_of):
    (copy_of / "nav2d" / "manifest.json").unlink()
    assert_fails_at_start(run_service("--artifacts", str(copy_of)), "no manifest.json in", "nav2d")


def test_corrupt_model_file(copy_of):
    with open(copy_of / "nav2d" / "feedback_encoder.onnx", "ab") as f:
        f.write(b"\0")
    assert_fails_at_start(run_service("--artifacts", str(copy_of)), "feedback_encoder.onnx",
                          "does not match its sha256")


def test_corrupt_manifest(copy_of):
    (copy_of / "reacher" / "manifest.json").write_text("{ not json")
    assert_fails_at_start(run_service("--artifacts", str(copy_of)), "is not valid JSON")


def test_unloadable_model_file(copy_of):
    (copy_of / "reacher" / "feedback_decoder.onnx").write_bytes(b"this is not onnx")
    rehash(copy_of / "reacher", "feedback_decoder.onnx")
    assert_fails_at_start(run_service("--artifacts", str(copy_of)), "feedback_decoder.onnx",
                          "not a loadable ONNX model")


def test_graph_input_name_mismatch(copy_of):
    onnx = pytest.importorskip("onnx")  # a training dependency; the server never needs it
    path = copy_of / "reacher" / "trajectory_encoder.onnx"
    model = onnx.load(path)
    old = model.graph.input[0].name
    model.graph.input[0].name = "states"
    for node in model.graph.node:
        node.input[:] = ["states" if i == old else i for i in node.input]
    onnx.save(model, path)
    rehash(copy_of / "reacher", "trajectory_encoder.onnx")
    assert_fails_at_start(run_service("--artifacts", str(copy_of)), "trajectory_encoder.onnx", "'states'",
                          "the manifest expects [('trajectory', ('batch', 51, 4)")


@pytest.mark.parametrize("projection, needle", [
    ([1, 2], "manifest's projection is [1, 2]"),
    ({"mean": [0.0] * 5, "components": [[0.0] * 5] * 3}, "projection reads 5-d points"),
    ({"mean": ["a"] * 32, "components": [[0.0] * 32] * 3}, "projection is not numeric"),
])
def test_bad_projection_stops_the_start(copy_of, projection, needle):
    # the manifest itself carries no hash: a hand-edited projection must still stop the start, not a recording
    path = copy_of / "reacher" / mf.MANIFEST
    d = json.loads(path.read_text())
    d["projection"] = projection
    path.write_text(json.dumps(d))
    assert_fails_at_start(run_service("--artifacts", str(copy_of)), needle)


def test_bad_flags_are_named(tmp_path):
    r = run_service("--threads", "0", "--max-message-bytes", "10", real_process=True)
    assert r.returncode == 2 and "threads is 0; expected 1..256" in r.stderr
    assert "max_message_bytes is 10; expected 1024.." in r.stderr


def test_a_taken_port_is_a_clear_error(server, artifacts):
    r = run_service("--port", str(server.port), "--artifacts", str(artifacts))
    assert_fails_at_start(r, f"cannot listen on 127.0.0.1:{server.port}")


def test_torch_is_never_imported_at_serve_time_and_the_engine_needs_no_grpc(artifacts, tmp_path):
    # one interpreter for both checks: first what the engine and the model loading import by themselves
    script = f"""
import sys
import service.engine, service.models, service.verify
print("ENGINE", sorted(m for m in sys.modules if m.split(".")[0] in ("grpc", "torch", "rerun")))
import numpy as np
from service.config import ServerConfig
from service.server import Server
from nudge.v1 import nudge_pb2 as pb
from clients.examples import example_trajectory
import grpc
from nudge.v1 import nudge_pb2_grpc
server = Server(ServerConfig(port=0, artifacts={str(artifacts)!r}, recordings={str(tmp_path)!r})).start()
stub = nudge_pb2_grpc.NudgeStub(grpc.insecure_channel(server.address))
x = example_trajectory("reacher").astype("<f4")
t = pb.Tensor(shape=x.shape, dtype=pb.DTYPE_FLOAT32, data=x.tobytes())
stub.Adjust(pb.AdjustRequest(trajectory=t, feedback="reach higher", verify=True, record=True), timeout=60)
stub.Describe(pb.DescribeRequest(before=t, after=t), timeout=60)
stub.Extrapolate(pb.ExtrapolateRequest(trajectory=t, feedback="move left", lambdas=[1, 2], verify=True), timeout=60)
server.stop(0)
heavy = sorted(m for m in sys.modules if m.split(".")[0] in ("torch", "onnx", "onnxscript", "training"))
print("HEAVY", heavy)
"""
    r = subprocess.run([sys.executable, "-c", script], cwd=REPO, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "ENGINE []" in r.stdout and "HEAVY []" in r.stdout, r.stdout


def test_health_is_not_serving_until_the_models_are_loaded(artifacts, tmp_path):
    from service.config import ServerConfig
    from service.server import Server

    server = Server(ServerConfig(port=0, artifacts=artifacts, recordings=tmp_path, log_calls=False)).listen()
    try:
        channel = grpc.insecure_channel(server.address)
        health = health_pb2_grpc.HealthStub(channel)
        for name in ("", "nudge.v1.Nudge"):
            status = health.Check(health_pb2.HealthCheckRequest(service=name), timeout=TIMEOUT).status
            assert status == health_pb2.HealthCheckResponse.NOT_SERVING
        nudge = stub(type("S", (), {"channel": lambda self: channel})())
        with pytest.raises(grpc.RpcError) as info:
            nudge.Info(pb.InfoRequest(), timeout=TIMEOUT)
        assert info.value.code() == grpc.StatusCode.UNAVAILABLE and "still loading" in info.value.details()
        server.load()
        status = health.Check(health_pb2.HealthCheckRequest(service=""), timeout=TIMEOUT).status
        assert status == health_pb2.HealthCheckResponse.SERVING
        assert nudge.Info(pb.InfoRequest(), timeout=TIMEOUT).domains
        channel.close()
    finally:
        server.stop(0)


def test_sigterm_lets_calls_in_flight_finish_and_health_goes_not_serving(artifacts, start_server):
    server = start_server(artifacts, "--grace", "20")
    deadline = time.monotonic() + 10  # the line follows health SERVING by a moment
    while "serving on " + server.address not in server.output and time.monotonic() < deadline:
        time.sleep(0.01)
    assert "serving on " + server.address in server.output
    s = stub(server)
    watch = health_pb2_grpc.HealthStub(server.channel()).Watch(health_pb2.HealthCheckRequest(service=""))
    seen: list[int] = []
    watcher = threading.Thread(target=lambda: [seen.append(r.status) for r in _until_ended(watch)], daemon=True)
    watcher.start()
    # back-to-back long calls (64 verified trackings each): SIGTERM lands while one is on the server
    request = pb.ExtrapolateRequest(trajectory=tensor(example()), feedback="move right",
                                    range=pb.LambdaRange(start=-2, stop=2, count=64), verify=True)
    results: list[tuple[float, float, str]] = []
    stop = threading.Event()

    def caller():
        while not stop.is_set():
            t0 = time.monotonic()
            try:
                s.Extrapolate(request, timeout=TIMEOUT)
                code = "OK"
            except grpc.RpcError as e:
                code = e.code().name
                # refused before it started (it reached the server after SIGTERM): never ran, safe to retry
                if e.code() == grpc.StatusCode.UNAVAILABLE and e.details() == admission.NOT_STARTED:
                    code = "NOT_STARTED"
            results.append((t0, time.monotonic(), code))
            if code != "OK":
                return

    thread = threading.Thread(target=caller, daemon=True)
    thread.start()
    while not results:  # the first call has gone through: the server is working on the next
        time.sleep(0.01)
    # (a call that reaches the server after SIGTERM is refused UNAVAILABLE "did not start": let it arrive)
    time.sleep(0.1)
    sent = time.monotonic()
    server.proc.send_signal(signal.SIGTERM)
    assert server.proc.wait(60) == 0
    # the open Watch stream did not hold the server for its 20 s grace
    assert time.monotonic() - sent < 10
    stop.set()
    thread.join(60)
    watcher.join(10)
    in_flight = [r for r in results if r[0] < sent < r[1]]
    # the call in flight at SIGTERM finished (or, on a busy machine, reached the server only after it)
    assert in_flight and in_flight[0][2] in ("OK", "NOT_STARTED"), (results, server.output)
    # a call sent after SIGTERM may also reach the server just as gRPC closes it: gRPC itself answers
    # CANCELLED before any handler runs (docs/hardening.md, "Shutdown")
    assert {code for t0, _, code in results if t0 < sent} <= {"OK", "UNAVAILABLE", "NOT_STARTED"}, results
    assert {code for t0, _, code in results if t0 >= sent} <= {"OK", "UNAVAILABLE", "NOT_STARTED", "CANCELLED"}, \
        results
    assert seen[0] == health_pb2.HealthCheckResponse.SERVING
    assert health_pb2.HealthCheckResponse.NOT_SERVING in seen[1:], seen
    assert "shutting down" in server.output and "stopped" in server.output
    assert "Traceback" not in server.output


def _until_ended(stream):
    try:
        yield from stream
    except grpc.RpcError:
        return


@pytest.mark.parametrize("kind", ["uvloop", "asyncio"])
def test_both_event_loops_serve_calls_and_stop(artifacts, tmp_path, kind):
    from service.config import ServerConfig
    from service.server import Server

    server = Server(ServerConfig(port=0, artifacts=artifacts, recordings=tmp_path, log_calls=False,
                                 event_loop=kind)).start()
    try:
        assert type(server._loop).__module__.split(".")[0] == kind
        channel = grpc.insecure_channel(server.address)
        nudge = stub(type("S", (), {"channel": lambda self: channel})())
        answer = nudge.Adjust(pb.AdjustRequest(trajectory=tensor(example("reacher")), feedback="reach higher",
                                               verify=True), timeout=TIMEOUT)
        assert answer.HasField("verification") and answer.verification.tracking_rmse >= 0
        health = health_pb2_grpc.HealthStub(channel)
        assert (health.Check(health_pb2.HealthCheckRequest(service=""), timeout=TIMEOUT).status
                == health_pb2.HealthCheckResponse.SERVING)
        channel.close()
    finally:
        assert server.stop(0) == 0


def test_an_unknown_event_loop_is_named(tmp_path):
    from service.config import ServerConfig

    with pytest.raises(ValueError, match=r"event_loop is 'trio'; expected one of \('uvloop', 'asyncio'\)"):
        ServerConfig(event_loop="trio").validate()
    r = run_service("--event-loop", "trio", real_process=True)
    assert r.returncode == 2 and "invalid choice: 'trio'" in r.stderr


def test_uvloop_missing_says_how_to_serve(monkeypatch):
    from service.server import StartError, new_event_loop

    monkeypatch.setitem(sys.modules, "uvloop", None)  # import uvloop now raises ImportError
    with pytest.raises(StartError, match=r"needs the uvloop package .*--event-loop asyncio"):
        new_event_loop("uvloop")
    loop = new_event_loop("asyncio")
    loop.close()
