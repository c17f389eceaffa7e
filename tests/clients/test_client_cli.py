"""clients/cli.py against a real server, from another directory: a few runs as a user runs it (the script in a
subprocess), the others through its ``main`` in this process (argument handling, output and exit codes are
the same code; only the interpreter start is left out)."""

from __future__ import annotations

import re
import contextlib
import io
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from clients.examples import example_trajectory
from tools.server_process import free_port
from nudge.domains import REACHER

CLI = Path(__file__).resolve().parents[2] / "clients" / "cli.py"


@pytest.fixture(scope="module")
def target(server) -> str:
    """Address of the session's real server process (tests/conftest.py)."""
    return server.address


def cli(*args: str, cwd: Path, real_process: bool = False) -> subprocess.CompletedProcess:
    if real_process:
        return subprocess.run([sys.executable, str(CLI), *args], cwd=cwd, capture_output=True, text=True, timeout=60)
    from clients.cli import main

    out, err = io.StringIO(), io.StringIO()
    here = os.getcwd()
    os.chdir(cwd)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(list(args))
            except SystemExit as e:  # argparse
                code = e.code
    finally:
        os.chdir(here)
    return subprocess.CompletedProcess([str(CLI), *args], code, out.getvalue(), err.getvalue())


def test_info(target, tmp_path):
    r = cli("info", "--target", target, cwd=tmp_path, real_process=True)
    assert r.returncode == 0, r.stderr
    assert "reacher:" in r.stdout and "nav2d:" in r.stdout and "theta1 (rad)" in r.stdout


def test_health_before_and_after_the_subcommand(target, tmp_path):
    for args in (("--target", target, "health"), ("health", "--target", target)):
        r = cli(*args, cwd=tmp_path)
        assert r.returncode == 0 and r.stdout.strip() == "SERVING", r.stderr


def test_adjust_with_only_feedback_verifies_records_and_summarizes(target, server, tmp_path):
    r = cli("adjust", "--feedback", "reach higher", "--target", target, cwd=tmp_path, real_process=True)
    assert r.returncode == 0, r.stderr
    lines = dict(line.split(None, 1) for line in r.stdout.strip().splitlines())
    assert lines["parsed"].startswith("'reach higher' (x=none, y=up)")
    assert " cm " in lines["decoded"] and " cm " in lines["realized"]
    assert lines["verified"].split(":")[0] in ("PASSED", "FAILED")
    rrd = Path(server.recordings) / lines["recording"]
    assert rrd.suffix == ".rrd" and rrd.is_file() and "/" not in lines["recording"]


def test_adjust_json_is_the_result(target, tmp_path):
    r = cli("adjust", "--feedback", "move right", "--no-record", "--json", "--target", target, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert np.asarray(d["trajectory"]).shape == REACHER.layout.shape
    assert d["feedback"]["text"] == "move right" and d["recording"] is None
    assert np.asarray(d["verification"]["realized"]).shape == REACHER.layout.shape


def test_trajectory_files_and_out(target, tmp_path):
    tau = example_trajectory("reacher")
    (tmp_path / "tau.json").write_text(json.dumps({"trajectory": tau.tolist()}))
    np.save(tmp_path / "tau.npy", tau)
    outs = []
    for f in ("tau.json", "tau.npy"):
        out = tmp_path / f"out_{f}.npy"
        r = cli("adjust", "--feedback", "move left", "--trajectory", f, "--no-verify", "--no-record",
                "--out", str(out), "--target", target, cwd=tmp_path)
        assert r.returncode == 0, r.stderr
        assert re.search(r"^verified +not asked", r.stdout, re.M)
        outs.append(np.load(out))
    np.testing.assert_allclose(outs[0], outs[1], atol=1e-6)
    assert outs[0].shape == REACHER.layout.shape


def test_describe_encode_extrapolate(target, tmp_path):
    r = cli("describe", "--no-record", "--json", "--target", target, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert [d["group"] for d in json.loads(r.stdout)["distributions"]] == ["x", "y"]
    r = cli("encode", "--feedback", "move down and to the left", "--json", "--target", target, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["feedback"]["words"] == [["x", "left"], ["y", "down"]]
    r = cli("extrapolate", "--feedback", "move right", "--range", "0", "2", "3", "--no-record", "--target", target,
            cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert [line.split()[1] for line in r.stdout.splitlines() if line.startswith("lambda")] == ["+0.00", "+1.00", "+2.00"]
    r = cli("--domain", "nav2d", "adjust", "--feedback", "move 7 right and 3 down", "--no-record", "--target", target,
            cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert " cells " in r.stdout


def test_a_bad_word_exits_nonzero_with_one_line(target, tmp_path):
    r = cli("adjust", "--feedback", "reach hihgr", "--target", target, cwd=tmp_path)
    assert r.returncode == 1 and r.stdout == ""
    assert r.stderr.startswith("INVALID_ARGUMENT: unknown word 'hihgr'; did you mean 'higher'?")
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr


def test_the_cli_prints_how_it_read_free_text(text_artifacts, start_server, tmp_path):
    target = start_server(text_artifacts).address
    r = cli("adjust", "--feedback", "could you lift it a little", "--no-record", "--target", target, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert re.search(r"read as\s+'reach higher' at λ 0.5 \(small: 'a little'\), by the sentence encoder, confidence",
                     r.stdout), r.stdout
    r = cli("encode", "--feedback", "less to the right", "--target", target, cwd=tmp_path)
    assert "'move left' at λ 0.5 (small), by the rules; 'less' reverses the direction" in r.stdout, r.stdout
    r = cli("info", "--target", target, cwd=tmp_path)
    assert re.search(r"free text\s+sentence encoder text-\w+ .*small λ 0.5", r.stdout), r.stdout
    assert "sizes in cells" in r.stdout


def test_an_unreachable_server_is_named(tmp_path):
    target = f"127.0.0.1:{free_port()}"
    r = cli("info", "--target", target, "--retries", "1", cwd=tmp_path)
    assert r.returncode == 1
    assert r.stderr.strip() == f"cannot reach the nudge server at {target} — start it with `python -m service`"


def test_error_lines():
    import grpc

    from clients.cli import error_line
    from clients.client import NudgeClientError

    loading = NudgeClientError(grpc.StatusCode.UNAVAILABLE, "the server is still loading its models; retry shortly")
    assert error_line(loading, "h:1") == "UNAVAILABLE: the server is still loading its models; retry shortly"
    refused = NudgeClientError(grpc.StatusCode.UNAVAILABLE, "failed to connect to all addresses; last error: ...")
    assert error_line(refused, "h:1") == "cannot reach the nudge server at h:1 — start it with `python -m service`"


@pytest.mark.parametrize("args, message", [
    (("adjust", "--feedback", "move right", "--trajectory", "nope.npy"), "does not exist"),
    (("extrapolate", "--feedback", "move right", "--lambdas", "1,x"), "comma-separated numbers"),
    (("extrapolate", "--feedback", "move right", "--range", "0", "1", "2.5"), "whole number"),
    (("info", "--timeout", "0"), "--timeout is 0; expected seconds > 0"),
])
def test_bad_command_lines_exit_2(args, message, tmp_path):
    r = cli(*args, "--target", f"127.0.0.1:{free_port()}", cwd=tmp_path)
    assert r.returncode == 2 and message in r.stderr and "Traceback" not in r.stderr


def test_an_unwritable_out_file_exits_2(target, tmp_path):
    r = cli("adjust", "--feedback", "move right", "--no-verify", "--no-record", "--out", "no-such-dir/out.npy",
            "--target", target, cwd=tmp_path)
    assert r.returncode == 2 and "No such file" in r.stderr and "Traceback" not in r.stderr


# --- what a new user met ---------------------------------------------------------------------------------

def test_a_closed_pipe_ends_quietly(target, tmp_path):
    """`cli.py info | head` printed a BrokenPipeError traceback."""
    p = subprocess.Popen([sys.executable, str(CLI), "info", "--json", "--target", target], cwd=tmp_path,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    p.stdout.close()  # the reader is gone before the CLI writes
    err = p.stderr.read().decode()
    assert p.wait(60) == 0 and "Traceback" not in err and "BrokenPipe" not in err, err


def test_health_of_an_unknown_service_says_what_not_found_means(target, tmp_path):
    r = cli("health", "--service", "foo", "--target", target, cwd=tmp_path)
    assert r.returncode == 1 and "no health status for service 'foo'" in r.stderr and "nudge.v1.Nudge" in r.stderr


def test_an_unknown_domain_is_named_with_the_known_ones(target, tmp_path):
    r = cli("--domain", "foo", "adjust", "--feedback", "up", "--target", target, cwd=tmp_path)
    assert r.returncode == 2 and "unknown domain 'foo'" in r.stderr and "nav2d, reacher" in r.stderr


@pytest.mark.parametrize("feedback", ["reach higher", "move left", "move right and down"])
def test_strict_exits_1_exactly_when_verification_failed(target, tmp_path, feedback):
    loose = cli("adjust", "--feedback", feedback, "--no-record", "--target", target, cwd=tmp_path)
    strict = cli("adjust", "--feedback", feedback, "--no-record", "--strict", "--target", target, cwd=tmp_path)
    failed = next(line for line in strict.stdout.splitlines() if line.startswith("verified")).split()[1] \
        .startswith("FAILED")
    assert loose.returncode == 0 and strict.returncode == (1 if failed else 0), strict.stdout


# --- --save: a recording copied to the caller -----------------------------------------------------------

@pytest.mark.parametrize("command", [("adjust", "--feedback", "reach higher"), ("describe",),
                                     ("extrapolate", "--feedback", "move right", "--lambdas", "0,1")])
def test_save_copies_the_recording_here(target, server, tmp_path, command):
    from rerun.chunk import RrdReader

    r = cli(*command, "--save", "call.rrd", "--json", "--target", target, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    data = json.loads(r.stdout)
    assert data["saved_recording"] == "call.rrd"
    on_server = server.recordings / Path(data["recording"]).name
    assert (tmp_path / "call.rrd").read_bytes() == on_server.read_bytes()
    assert len(RrdReader(tmp_path / "call.rrd").recordings()) == 1


def test_save_without_a_recording_exits_2(target, tmp_path):
    r = cli("adjust", "--feedback", "reach higher", "--no-record", "--save", "x.rrd", "--target", target, cwd=tmp_path)
    assert r.returncode == 2 and "drop --no-record" in r.stderr and not (tmp_path / "x.rrd").exists()


# --- batches and targets ----------------------------------------------------------------------------------

def test_adjust_and_encode_a_batch_file(target, tmp_path):
    x = example_trajectory("reacher")
    np.save(tmp_path / "batch.npy", np.stack([x, x, x]))
    r = cli("adjust", "--feedback", "move right", "--batch", "batch.npy", "--no-record", "--no-verify", "--json",
            "--out", "out.npy", "--target", target, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    items = json.loads(r.stdout)
    assert len(items) == 3 and all(i["feedback"]["text"] == "move right" for i in items)
    assert np.load(tmp_path / "out.npy").shape == (3, *x.shape)
    r = cli("encode", "--batch", "batch.npy", "--target", target, cwd=tmp_path)
    assert r.returncode == 0 and r.stdout.count("[") >= 3, r.stderr
    np.save(tmp_path / "flat.npy", x)
    r = cli("adjust", "--feedback", "move right", "--batch", "flat.npy", "--target", target, cwd=tmp_path)
    assert r.returncode == 2 and "expected [batch, length, state_dim]" in r.stderr


def test_target_from_the_environment_and_dns_targets(target, tmp_path):
    env = dict(os.environ, NUDGE_TARGET=target)
    r = subprocess.run([sys.executable, str(CLI), "health"], cwd=tmp_path, capture_output=True, text=True,
                       timeout=60, env=env)
    assert r.returncode == 0 and r.stdout.strip() == "SERVING", r.stderr
    r = cli("health", "--target", f"dns:///{target}", cwd=tmp_path)
    assert r.returncode == 0 and r.stdout.strip() == "SERVING", r.stderr
