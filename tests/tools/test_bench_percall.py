"""tools/bench_percall.py runs end to end on a tiny budget: every server's CPU per call, the batched Adjust's per
trajectory, and a baseline checkout's server beside when asked (speed itself is measured by running the script,
never in a timed test)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
BENCH = ROOT / "tools" / "bench_percall.py"


def test_bench_percall_smoke_with_a_baseline(artifacts, tmp_path):
    r = subprocess.run([sys.executable, str(BENCH), "--artifacts", str(artifacts), "--rounds", "1", "--calls", "100",
                        "--baseline-root", str(ROOT), "--json"], cwd=tmp_path, capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    f = json.loads(r.stdout)
    servers = ("bare", "bare_aio", "bare_uvloop", "nudge", "nudge_asyncio", "baseline")
    nudges = ("nudge", "nudge_asyncio", "baseline")
    want = {f"{s}/Echo" for s in servers} | {f"{s}/{m}" for s in nudges for m in ("Adjust", "Adjust64")}
    assert set(f["server_cpu_us"]) == set(f["x_bare"]) == want
    assert len(f["rounds"]) == 1 and all(v >= 0 for v in f["server_cpu_us"].values())
    from tools.bench_percall import table

    assert "Adjust64" in table(f) and "per trajectory" in table(f)


def test_bench_percall_refuses_a_baseline_that_is_no_checkout(tmp_path):
    from tools.bench_percall import PerCallConfig

    with pytest.raises(ValueError, match="holds no service/ package"):
        PerCallConfig(artifacts=tmp_path, baseline_root=tmp_path).validate()
