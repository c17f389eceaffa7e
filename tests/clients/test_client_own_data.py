"""The client and the CLI with a caller's own trajectories: any length with dt=/--dt, nav2d in cells, Gymnasium
Reacher-v5 observations; the server's note surfaced; conversations from a start in another layout."""

from __future__ import annotations

import numpy as np
import pytest

from clients.client import NudgeClient, NudgeClientError
from clients.examples import example_trajectory
from nudge.domains import REACHER
from nudge.resampling import hermite
from tests.clients.test_client_cli import cli


@pytest.fixture(scope="module")
def client(server):
    with NudgeClient(server.address, timeout=30) as c:
        yield c


def at_100_hz(x: np.ndarray) -> np.ndarray:
    return hermite(x, 0.02, np.arange(101) * 0.01, REACHER.layout).astype(np.float32)


def test_adjust_with_dt_returns_the_note(client):
    x = example_trajectory("reacher")
    r = client.adjust(at_100_hz(x), "reach higher", dt=0.01)
    assert r.input_report is not None and r.input_report.states == 101 and r.input_report.model_states == 51
    assert "resampled from 101 states" in r.input_report.note and r.trajectory.shape == (51, 4)
    assert client.adjust(x, "reach higher").input_report is None


def test_batches_carry_the_note_on_every_item(client):
    xs = np.stack([at_100_hz(example_trajectory("reacher")), at_100_hz(example_trajectory("reacher", "after"))])
    rs = client.adjust_batch(xs, "move left", dt=0.01)
    assert len(rs) == 2 and all(r.input_report is not None and "101 states" in r.input_report.note for r in rs)


def test_info_lists_what_own_data_may_be(client):
    d = client.info().domain("nav2d")
    assert d.state_fields[0].input_units == (("cells", 30.0),) and d.input_rules is not None
    assert not d.input_rules.continuous


def test_a_refusal_reaches_the_caller_with_its_reason(client):
    x = example_trajectory("reacher")
    with pytest.raises(NudgeClientError) as e:
        client.adjust(x[::10], "reach higher", dt=0.2)
    assert e.value.code.name == "INVALID_ARGUMENT" and "too coarse" in e.value.details


def test_a_session_starts_from_a_trajectory_in_another_layout(client):
    x = example_trajectory("reacher")
    s = client.session(at_100_hz(x), dt=0.01)
    np.testing.assert_allclose(s.start, x, atol=1e-5)  # brought into the model's layout on this side
    r = s.adjust("move 2 cm left")
    assert r.turn is not None and s.trajectory.shape == (51, 4)


def test_cli_nav2d_in_cells_of_any_length(server, tmp_path):
    walk = np.array([[3 + min(k, 7), 4] for k in range(20)], np.float32)  # 7 moves right, then staying: 20 states
    np.save(tmp_path / "walk.npy", walk)
    r = cli("--target", server.address, "--domain", "nav2d", "adjust", "--trajectory", "walk.npy", "--units", "cells",
            "--feedback", "move 3 up", "--no-record", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "input" in r.stdout and "from cells to arena" in r.stdout and "held at its last state" in r.stdout
    assert "61 states" in r.stdout


def test_cli_gymnasium_observations(server, tmp_path):
    gym = pytest.importorskip("gymnasium")
    env = gym.make("Reacher-v5")
    obs, _ = env.reset(seed=5)
    rng = np.random.default_rng(1)
    observations = [obs] + [env.step(rng.uniform(-0.2, 0.2, 2).astype(np.float32))[0] for _ in range(50)]
    env.close()
    np.save(tmp_path / "episode.npy", np.array(observations))
    r = cli("--target", server.address, "describe", "--before", "episode.npy", "--after", "episode.npy",
            "--gymnasium", "--no-record", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "input" in r.stdout and "already the model's layout" in r.stdout and "description" in r.stdout
    r = cli("--target", server.address, "adjust", "--trajectory", "episode.npy", "--gymnasium", "--feedback",
            "reach higher", "--no-record", "--dt", "0.01", cwd=tmp_path)
    assert r.returncode == 1 and "as if they were 0.02" in r.stderr  # the episode's own dt is 0.02, not 0.01
