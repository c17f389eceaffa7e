"""tools/own_trajectories.py against the session's server: the example runs end to end and its page embeds
what it printed."""

from __future__ import annotations

import pytest

from tools import own_trajectories as tool


def test_the_example_runs_and_writes_its_page(server, tmp_path):
    pytest.importorskip("gymnasium")
    cfg = tool.ExampleConfig(target=server.address, docs=str(tmp_path))
    assert tool.main(["--target", server.address, "--docs", str(tmp_path)]) == 0
    page = (tmp_path / "own_trajectories.md").read_text()
    lines = tool.run(cfg.validate(), server.address)
    assert "101 observations x 10 at dt 0.01 s" in lines[0]
    assert any("resampled from 101 states at 0.01 s (1 s) to the model's 51 states at 0.02 s" in line for line in lines)
    # the replayed actions land where the service said its execution ended (the same Reacher-v5 dynamics)
    replay = next(line for line in lines if "replayed in a fresh Reacher-v5" in line)
    assert "(0.00 mm from the answer's realized_final)" in replay
    assert "python -m tools.own_trajectories --docs docs" in page and lines[0] in page


def test_config_names_the_bad_values():
    with pytest.raises(ValueError, match="frame_skip is 3"):
        tool.ExampleConfig(target="x:1", frame_skip=3).validate()
