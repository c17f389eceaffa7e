"""The client's conversations against a real server process: client.session(...) moves on turn by turn,
keeps the history the server returned, saves and loads it, and the CLI's --session file does the same across
processes; what the server refuses leaves the session as it was."""

from __future__ import annotations

import json

import numpy as np
import pytest

from clients.client import NudgeClient, NudgeClientError
from clients.examples import example_trajectory
from clients.session import Session
from tests.clients.test_client_cli import cli


@pytest.fixture(scope="module")
def client(server):
    with NudgeClient(server.address, timeout=60.0) as c:
        yield c


def test_a_session_moves_on_with_each_turn(client):
    start = example_trajectory("nav2d")
    s = client.session(start, domain="nav2d")
    np.testing.assert_array_equal(s.trajectory, start)
    r1 = s.adjust("move 2 right")
    assert r1.turn.kind == "new" and (r1.turn.ask.dx, r1.turn.ask.dy) == (2.0, 0.0)
    # verified by default: the session stands where the realized walk ended
    np.testing.assert_array_equal(s.trajectory, r1.verification.realized)
    r2 = s.adjust("again")
    assert r2.turn.kind == "more" and r2.turn.refers_to == (1,) and r2.reading.path == "conversation"
    assert [t.kind for t in s.history] == ["new", "more"]
    before_undo = s.history[0].executed
    r3 = s.undo()
    assert r3.turn.kind == "undo" and "undoes turn 2" in r3.turn.read_as
    np.testing.assert_array_equal(s.trajectory, before_undo)  # exactly the behaviour turn 1 left
    assert len(s.history) == 3


def test_a_refused_turn_leaves_the_session_as_it_was(client):
    s = client.session(domain="reacher")
    with pytest.raises(NudgeClientError) as e:
        s.undo()
    assert e.value.code.name == "INVALID_ARGUMENT" and "first" in e.value.details
    assert s.history == [] and np.array_equal(s.trajectory, example_trajectory("reacher"))


def test_a_session_survives_a_file(client, tmp_path):
    s = client.session(domain="nav2d", verify=False)
    s.adjust("move 1 up")
    s.save(tmp_path / "s.json")
    again = Session.load(client, tmp_path / "s.json")
    assert again.domain == "nav2d" and not again.verify and len(again.history) == 1
    np.testing.assert_array_equal(again.trajectory, s.trajectory)
    np.testing.assert_array_equal(again.start, s.start)
    (tmp_path / "bad.json").write_text(json.dumps({"format": 99}))
    with pytest.raises(ValueError, match="not a nudge session file"):
        Session.load(client, tmp_path / "bad.json")


def test_the_cli_keeps_a_conversation_in_its_session_file(server, tmp_path):
    target = server.address
    first = cli("--domain", "nav2d", "adjust", "--session", "s.json", "--feedback", "move 2 right", "--no-record",
                "--target", target, cwd=tmp_path, real_process=True)
    assert first.returncode == 0, first.stderr
    assert "turn 1" in first.stdout and "since the start" in first.stdout
    second = cli("adjust", "--session", "s.json", "--feedback", "no, I meant up", "--no-record", "--json",
                 "--target", target, cwd=tmp_path, real_process=True)
    assert second.returncode == 0, second.stderr
    turn = json.loads(second.stdout)["turn"]
    assert turn["kind"] == "replace" and (turn["ask"]["dx"], turn["ask"]["dy"]) == (0.0, 2.0)
    shown = cli("session", "show", "--session", "s.json", "--target", target, cwd=tmp_path)
    assert shown.returncode == 0 and "'move 2 right' -> new" in shown.stdout and "turn 2" in shown.stdout
    # the file's domain stands; another one is refused, as is a trajectory for a session that has one
    wrong = cli("--domain", "reacher", "adjust", "--session", "s.json", "--feedback", "again", "--target", target,
                cwd=tmp_path)
    assert wrong.returncode == 2 and "nav2d session" in wrong.stderr
    reset = cli("session", "reset", "--session", "s.json", "--target", target, cwd=tmp_path)
    assert reset.returncode == 0 and json.loads((tmp_path / "s.json").read_text())["turns"] == []
    undo = cli("adjust", "--session", "s.json", "--feedback", "undo", "--no-record", "--target", target, cwd=tmp_path)
    assert undo.returncode == 1 and "first" in undo.stderr
    missing = cli("session", "show", "--session", "nope.json", "--target", target, cwd=tmp_path)
    assert missing.returncode == 2 and "no session file" in missing.stderr
