"""tools/profile_graphs.py profiles every graph of an export on a tiny budget (the numbers are not judged)."""

import pytest

from tools import profile_graphs


def test_profile_graphs_smoke(artifacts, capsys):
    profile_graphs.main(["--artifacts", str(artifacts), "--batch", "3", "--runs", "2"])
    out = capsys.readouterr().out
    for graph in ("trajectory_encoder", "trajectory_decoder", "feedback_encoder", "feedback_decoder"):
        assert f"{graph} (reacher, batch 3" in out
    assert out.count("sum of") == 4 and "Gemm" in out


def test_profile_graphs_refuses_a_missing_export(tmp_path):
    with pytest.raises(ValueError, match=f"{tmp_path}/reacher holds no manifest.json"):
        profile_graphs.GraphsConfig(artifacts=tmp_path).validate()
