"""tools/bench_verify.py runs on a tiny budget and prints every figure (speed itself is measured by running
the script, never in a timed test)."""

import pytest

from nudge.domains.reacher import single
from tools import bench_verify


def test_bench_verify_smoke(artifacts, capsys):
    bench_verify.main(["--artifacts", str(artifacts), "--rounds", "10"])
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("agreement, C loop vs track") and lines[0].endswith(" went to MuJoCo")
    assert int(lines[0].split("; ")[-1].split()[0]) >= 1  # the test set's item past the joint limit
    timed = [line for line in lines if line.endswith(" us")]
    assert len(timed) == 6 and all(float(line.split()[-2]) > 0 for line in timed)
    assert sum(line.endswith(" x") for line in lines) == 3
    assert all(t.compiled for t in single._pool)  # the C loop is back on for whoever executes next


def test_bench_verify_refuses_a_tiny_budget():
    with pytest.raises(ValueError, match="rounds is 3; expected at least 10"):
        bench_verify.BenchVerifyConfig(rounds=3).validate()
