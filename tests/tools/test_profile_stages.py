"""tools/profile_stages.py runs on a tiny budget and times every stage (the numbers are not judged here)."""

import pytest

from tools import profile_stages


def test_profile_stages_smoke(artifacts, capsys):
    profile_stages.main(["--artifacts", str(artifacts), "--calls", "10"])
    lines = capsys.readouterr().out.splitlines()
    timed = [line for line in lines if line.endswith(" us")]
    # each stage: back to back, and after an idle gap (an export made now has the fused Adjust graph: 2 stages)
    assert len(timed) == 20 and all(float(line.split()[-2]) > 0 and float(line.split()[-4]) > 0 for line in timed)
    text = "\n".join(timed)
    assert "whole path bytes -> bytes" in text and "cache sweep" in text and "after 2 ms idle" in lines[0]
    assert "fused Adjust graph, one run" in text and "fused Adjust graph, 64 trajectories" in text


def test_profile_stages_refuses_a_tiny_budget():
    with pytest.raises(ValueError, match="calls is 3; expected at least 10"):
        profile_stages.StagesConfig(calls=3).validate()
