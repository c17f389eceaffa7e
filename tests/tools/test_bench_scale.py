"""tools/bench_scale.py runs end to end on a tiny budget and reports every figure and ratio (speed itself is
measured by running the script, never in a timed test)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

BENCH = Path(__file__).resolve().parents[2] / "tools" / "bench_scale.py"


def test_bench_scale_smoke(artifacts, tmp_path):
    r = subprocess.run([sys.executable, str(BENCH), "--artifacts", str(artifacts), "--calls", "20", "--repeats", "1",
                        "--json"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    f = json.loads(r.stdout)
    m = f["median"]
    for key in ("nudge_echo_p50_x_bare", "nudge_adjust_p50_x_bare", "nudge_adjust_throughput_x_bare",
                "workers2_x_workers1_futures", "workers2_x_workers1_aio", "batch64_x_single"):
        assert m[key] > 0, key
    assert m["verified_adjust_ms"]["nudge"] > 0 and m["verified_extrapolate_64_ms"]["nudge"] > 0
    # the test artifacts carry the fused Adjust graph: a copy without it is served beside
    assert set(f["cold_start_s"]) == {"bare", "bare_aio", "bare_uvloop", "nudge", "nudge_logged", "nudge_asyncio",
                                      "nudge_pinned", "nudge2", "nudge2_pinned", "nudge_four_graphs"}
    assert len(f["rss_mb"]["nudge2"]) == len(f["rss_mb"]["nudge2_pinned"]) == 2  # one figure per worker process
    assert m["nudge_pinned_adjust_throughput_x_bare"] > 0 and m["workers2_pinned_x_workers1_pinned_aio"] > 0
    # each load generator's 16-in-flight rates, the CPU each side spent per call, and the bound on 2 workers
    for client in ("futures", "aio"):
        w = m["workers_16"][client]
        assert set(w) == {"nudge", "nudge2", "nudge_pinned", "nudge2_pinned"}
        assert all(v["per_s"] > 0 and v["client_cpu_us"] >= 0 and v["server_cpu_us"] >= 0 for v in w.values())
        assert f"workers2_cpu_bound_x_workers1_{client}" in m
    # the server's CPU per call for every server started, and against the bare echo server's
    servers = {k.split("/")[0] for k in m["cpu_8_us"]}
    assert servers == set(f["cold_start_s"]) - {"nudge2", "nudge2_pinned"}  # those: in workers_16
    assert all(v["server_cpu_us"] >= 0 for v in m["cpu_8_us"].values())
    assert m["bare_uvloop_echo_server_cpu_x_bare"] > 0
    for n in ("nudge", "nudge_asyncio", "nudge_four_graphs"):
        assert m[f"{n}_adjust_server_cpu_x_bare"] >= 0 and m[f"{n}_echo_server_cpu_x_bare"] >= 0
    assert m["closed_loop_adjust_ms"]["nudge"] > 0 and m["closed_loop_server_cpu_us"]["nudge"] >= 0
    assert m["batch"]["server_cpu_us_per_trajectory"] >= 0
    from tools.bench_scale import table

    text = table(f)
    assert "closed loop" in text and "bare_aio/Echo" in text and "bare_uvloop/Echo" in text and "nudge_asyncio/Adjust" in text and "server CPU per trajectory" in text
    assert "2 workers" in text and "batch of 64" in text and "x bare" in text and "CPUs allow 2 workers" in text and "grpc.aio client" in text


def test_a_servers_cpu_is_read_to_the_nanosecond_over_every_thread():
    """The benchmarks' server CPU reads the process's CPU clock: every thread's user + system time, agreeing
    with /proc's 10 ms ticks to within two of them, and above 0 for work far shorter than a tick."""
    import os
    import time

    from tools.bench_scale import cpu_seconds

    busy = ("import threading\n"
            "def spin():\n    x = 0\n    for i in range(2 * 10**6): x += i\n"
            "ts = [threading.Thread(target=spin) for _ in range(2)]\n"
            "[t.start() for t in ts]; spin(); [t.join() for t in ts]\n"
            "print('done', flush=True)\nimport sys; sys.stdin.read()\n")
    p = subprocess.Popen([sys.executable, "-c", busy], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == "done"
        fields = open(f"/proc/{p.pid}/stat").read().rsplit(")", 1)[1].split()
        ticks = (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
        clock = cpu_seconds([p.pid])
        assert ticks > 0.05 and abs(clock - ticks) <= 2 / os.sysconf("SC_CLK_TCK") + 1e-3
        before = cpu_seconds([p.pid])
        p.stdin.write("x")  # a wake-up far shorter than a tick
        p.stdin.flush()
        time.sleep(0.05)
        assert cpu_seconds([p.pid]) > before  # /proc's ticks would most likely read no change
    finally:
        p.stdin.close()
        p.wait(timeout=10)
    assert cpu_seconds([p.pid]) == 0.0  # gone: counted 0, not an error
