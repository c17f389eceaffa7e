"""tools/load.py's scenarios, each in a small version (the script's defaults are the targets' sizes).
Figures that measure speed are not judged here; what the scenarios count (codes, files) is."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from tools import load

LOAD = Path(__file__).resolve().parents[2] / "tools" / "load.py"


def test_slow_connections_small(artifacts):
    out = load.slow_connections(artifacts, connections=12, duration=1.5,
                                server_args=("--max-concurrent-rpcs", "4", "--threads", "1"))
    assert set(out["calls"]) <= {"OK", "RESOURCE_EXHAUSTED"} and out["calls"].get("RESOURCE_EXHAUSTED", 0) > 0
    assert out["health_checks"] > 0 and not out["health_failures"]
    assert out["drain_s"] < 60


def test_soak_small(artifacts):
    out = load.soak(artifacts, duration=2.0, in_flight=4, cap_mb=0.6)
    assert out["errors"] == 0, out["calls"]
    assert out["recordings_max_bytes_seen"] <= out["recordings_cap_bytes"]


SLACK_S = 1.0
"""Beyond the target (grace + 1 s): the 2-core test machine is shared; the script itself measures."""


def test_sigterm_small(artifacts):
    """With --grace 0.5 handlers once ran on, the recorder was closed under them (INTERNAL answers) and
    exit came 1.6-4.8 s after SIGTERM. Now every call ends OK or UNAVAILABLE with one of the documented
    messages (or finds the connection gone once the process exited), nothing INTERNAL, exit within grace + 1 s."""
    grace, in_flight = 0.5, 4
    out = load.sigterm(artifacts, graces=(grace,), in_flight=in_flight)
    r = out["rounds"][0]
    assert r["exit_code"] == 0 and not r["internal_in_log"], r
    assert r["exit_after_s"] <= grace + 1 + SLACK_S, r
    assert all(k == "OK" or k.endswith(("(documented)", "(connection gone)")) for k in r["answers"]), r
    # every client ended on a non-OK answer: the server stopped each one
    assert sum(n for k, n in r["answers"].items() if k != "OK") == in_flight, r


def test_sigkill_small(artifacts):
    out = load.sigkill(artifacts, rounds=1, in_flight=2)
    r = out["rounds"][0]
    assert r["unverifiable_finals"] == 0 and r["restart_reported"] and r["restart_cleaned"] == r["partials_left"], r


def test_cli_refuses_missing_artifacts(tmp_path):
    r = subprocess.run([sys.executable, str(LOAD), "soak", "--artifacts", str(tmp_path)], capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 2 and "no reacher/manifest.json" in r.stderr
