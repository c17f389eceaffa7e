"""tools/bench.py runs end to end on a tiny budget and reports every figure (its numbers are not judged
here: speed is measured by running the script, never in a timed test)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[2] / "tools" / "bench.py"


def test_bench_smoke(artifacts, tmp_path):
    r = subprocess.run([sys.executable, str(BENCH), "--artifacts", str(artifacts), "--calls", "20", "--rounds", "1",
                        "--starts", "1", "--json"], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    f = json.loads(r.stdout)
    assert set(f["checks"]) == {"adjust_echo_p50_ratio", "adjust_echo_throughput_ratio", "server_adjust_us",
                                "sized_adjust_p50_ms", "verified_adjust_p50_ms", "cold_start_s"}
    for key in ("echo_latency_s", "adjust_latency_s", "verified_adjust_latency_s", "server_adjust_latency_s"):
        assert 0 < f[key]["p50"] <= f[key]["p90"] <= f[key]["p99"]
    assert f["echo_throughput"] > 0 and f["adjust_throughput"] > 0 and 0 < f["cold_start_s"] < 60
    assert set(f["wire"]) == {"trajectory/data", "trajectory/values", "64_trajectories/data", "64_trajectories/values"}
    # the readable table shows every target with its verdict
    from tools.bench import TARGETS, BenchConfig, table

    text = table(f, BenchConfig(artifacts=artifacts, calls=20, rounds=1, starts=1))
    verdicts = [line.rsplit(None, 1)[-1] for line in text.splitlines() if line.endswith(("PASS", "FAIL"))]
    assert len(verdicts) == len(TARGETS)


def test_bench_refuses_artifacts_without_models(tmp_path, capsys):
    from tools.bench import parse_args

    with pytest.raises(SystemExit) as e:
        parse_args(["--artifacts", str(tmp_path), "--calls", "20"])
    assert e.value.code == 2 and f"artifacts is {str(tmp_path)!r}, which has no reacher/manifest.json" in capsys.readouterr().err
