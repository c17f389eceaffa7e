"""``--workers 2``: two processes on one port under a supervisor; metrics summed over them; a killed
worker is restarted; SIGTERM stops them all gracefully."""

from __future__ import annotations

import os
import signal
import time
import urllib.error
import urllib.request

import pytest

from clients.client import NudgeClient
from tests.support.rpc import example
from tools.server_process import ServerProcess, free_port


def worker_pids(supervisor_pid: int) -> list[int]:
    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = open(f"/proc/{entry}/stat").read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(stat[1]) == supervisor_pid:
                out.append(int(entry))
    return sorted(out)


def scrape(port: int) -> str:
    """The supervisor's /metrics; "" until it listens (it opens the port once every worker serves, and the
    port's health answers SERVING as soon as one worker does)."""
    try:
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/metrics", timeout=10) as r:
            return r.read().decode()
    except urllib.error.URLError:
        return ""


def wait_for(predicate, timeout: float = 60.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.1)
    raise AssertionError("timed out")


def test_two_workers_share_the_port_sum_metrics_and_restart(artifacts, tmp_path):
    metrics_port = free_port()
    with ServerProcess(artifacts, tmp_path / "rec", workers=2, start_timeout=90,
                       extra_args=("--metrics-port", str(metrics_port))) as sp:
        pids = wait_for(lambda: (p := worker_pids(sp.proc.pid)) and len(p) == 2 and p)
        x = example("reacher")
        # separate channels: SO_REUSEPORT spreads connections, not calls
        for _ in range(12):
            with NudgeClient(sp.target) as c:
                c.adjust(x, "reach higher", verify=True)
        text = wait_for(lambda: (t := scrape(metrics_port)) and 'method="Adjust"' in t and t)
        total = sum(float(line.rsplit(" ", 1)[1]) for line in text.splitlines()
                    if line.startswith("nudge_requests_total{") and 'method="Adjust"' in line)
        assert total == 12
        assert 'nudge_verifications_total{domain="reacher",result=' in text
        assert "nudge_recordings_bytes" in text
        os.kill(pids[0], signal.SIGKILL)
        new = wait_for(lambda: (p := worker_pids(sp.proc.pid)) and len(p) == 2 and p != pids and p)
        assert pids[0] not in new
        wait_for(lambda: sp.health() == "SERVING")
        with NudgeClient(sp.target) as c:
            assert c.adjust(x, "reach higher").text == "reach higher"
        code = sp.stop()
        assert code == 0
        assert "restarting it" in sp.output


def test_a_worker_that_cannot_start_stops_the_supervisor(tmp_path):
    (tmp_path / "empty").mkdir()
    sp = ServerProcess(tmp_path / "empty", tmp_path / "rec", workers=2, start_timeout=60)
    with pytest.raises(Exception, match="exited with status 1"):
        sp.start()
    assert "no per-domain directories" in sp.output and "before serving" in sp.output
    sp.close()


def test_workers_stop_when_the_supervisor_is_killed(artifacts, tmp_path):
    sp = ServerProcess(artifacts, tmp_path / "rec", workers=2, start_timeout=90)
    sp.start()
    try:
        pids = wait_for(lambda: (p := worker_pids(sp.proc.pid)) and len(p) == 2 and p)
        sp.proc.kill()
        sp.proc.wait()

        def gone():
            return all(not os.path.exists(f"/proc/{p}") or "Z" in open(f"/proc/{p}/stat").read().split()[2]
                       for p in pids)

        assert wait_for(gone, 30)
    finally:
        sp.close()
