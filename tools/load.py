"""Load and failure scenarios against a real server process (prints figures; not a test).

    python tools/load.py slow-connections     # 200 connections holding slow calls: health p99, refusals, drain
    python tools/load.py soak                 # 60 s at 8 in flight, verified + recorded: RSS, threads, disk
    python tools/load.py sigterm              # SIGTERM with calls in flight, at several --grace values
    python tools/load.py sigkill              # SIGKILL during recording writes, then a restart
    python tools/load.py all --json           # every scenario, one JSON object

Each scenario starts its own ``python -m service`` on a free loopback port with a temporary recordings
directory, and exits 1 when a target is missed (the targets are printed beside the figures).
"""

from __future__ import annotations

import sys
from pathlib import Path

if __package__ in (None, ""):  # run as a script: find the repository, and its .venv if this python lacks deps
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from clients.bootstrap import prepare
    prepare(__file__)

import argparse
import json
import random
import re
import signal
import tempfile
import threading
import time
from collections import Counter

import grpc
from grpc_health.v1 import health_pb2, health_pb2_grpc

from clients.examples import example_trajectory
from nudge import wire
from nudge.v1 import nudge_pb2 as pb
from nudge.v1 import nudge_pb2_grpc as pb_grpc
from tools.proc_stats import dir_bytes, rss_mb, threads
from tools.server_process import ServerProcess

X = wire.to_tensor(example_trajectory("reacher").astype("float32"))
X_AFTER = wire.to_tensor(example_trajectory("reacher", "after").astype("float32"))
SLOW = pb.ExtrapolateRequest(trajectory=X, feedback="move right", range=pb.LambdaRange(start=-2, stop=2, count=64),
                             verify=True)
"""64 verified trackings: a call that holds a server thread for a while."""
SHUTDOWN_CODES = ("the server shut down before this call finished", "did not start this call")


def pctl(values, q: float) -> float:
    if not values:
        return float("nan")
    s = sorted(values)
    return s[min(len(s) - 1, int(q / 100 * len(s)))]


def own_channel(target: str, i: int) -> grpc.Channel:
    """A channel with its own TCP connection (grpc shares one between channels with equal arguments)."""
    return grpc.insecure_channel(target, options=[("grpc.use_local_subchannel_pool", 1), ("nudge.connection", i)])


def probe_health(target: str, duration: float, results) -> None:
    """Health Check every 20 ms for ``duration`` s (1 s deadline), and beside it one more slow call every
    50 ms -> (health latencies in ms, failures by code, latencies of the slow calls refused, in ms)."""
    channel = own_channel(target, -1)
    stub = health_pb2_grpc.HealthStub(channel)
    latencies, failures, refused = [], Counter(), []
    end = time.monotonic() + duration

    def one_more():
        nudge = pb_grpc.NudgeStub(own_channel(target, -2))
        while time.monotonic() < end:
            t0 = time.perf_counter()
            try:
                nudge.Extrapolate(SLOW, timeout=60)
            except grpc.RpcError as e:
                if e.code() == grpc.StatusCode.RESOURCE_EXHAUSTED:
                    refused.append((time.perf_counter() - t0) * 1e3)
            time.sleep(0.05)

    extra = threading.Thread(target=one_more, daemon=True)
    extra.start()
    while time.monotonic() < end:
        t0 = time.perf_counter()
        try:
            stub.Check(health_pb2.HealthCheckRequest(), timeout=1.0)
            latencies.append((time.perf_counter() - t0) * 1e3)
        except grpc.RpcError as e:
            failures[e.code().name] += 1
        time.sleep(0.02)
    extra.join(60)
    channel.close()
    results.put((latencies, dict(failures), refused))


# --- scenarios ---------------------------------------------------------------------------------------------

def slow_connections(artifacts: Path, connections: int = 200, duration: float = 20.0, server_args=()) -> dict:
    """``connections`` clients each sending slow calls back to back for ``duration`` s while a prober checks
    health every 20 ms; then every client stops, and the drain is how long the last call took to end."""
    with tempfile.TemporaryDirectory() as rec, ServerProcess(artifacts, rec, extra_args=("--no-call-log", *server_args)) as s:
        stop = threading.Event()
        lock = threading.Lock()
        calls: list[tuple[str, float]] = []
        health_failures = Counter()

        def client(i):
            channel = own_channel(s.target, i)
            stub = pb_grpc.NudgeStub(channel)
            backoff = 0.05
            while not stop.is_set():
                t0 = time.perf_counter()
                try:
                    stub.Extrapolate(SLOW, timeout=60)
                    code = "OK"
                except grpc.RpcError as e:
                    code = e.code().name
                with lock:
                    calls.append((code, time.perf_counter() - t0))
                if code == "RESOURCE_EXHAUSTED":  # a client backing off as NudgeClient does, with jitter
                    time.sleep(backoff * (0.5 + 0.5 * random.random()))
                    backoff = min(1.0, backoff * 2)
                else:
                    backoff = 0.05
            channel.close()

        # the prober is its own process, as an orchestrator is: this one's 200 threads would delay it here
        import multiprocessing as mp

        ctx = mp.get_context("spawn")
        results_q = ctx.Queue()
        probe = ctx.Process(target=probe_health, args=(s.target, duration + 1.0, results_q), daemon=True)
        probe.start()
        time.sleep(0.5)  # the prober's interpreter starts
        workers = [threading.Thread(target=client, args=(i,), daemon=True) for i in range(connections)]
        for w in workers:
            w.start()
        time.sleep(duration)
        stop.set()
        t_stop = time.monotonic()
        for w in workers:
            w.join(300)
        drain = time.monotonic() - t_stop
        health_ms, failures, refused_ms = results_q.get(timeout=120)
        health_failures.update(failures)
        probe.join(5)
    codes = Counter(c for c, _ in calls)
    out = {"connections": connections, "duration_s": duration, "calls": dict(codes),
           "health_checks": len(health_ms), "health_failures": dict(health_failures),
           "health_p50_ms": round(pctl(health_ms, 50), 2), "health_p99_ms": round(pctl(health_ms, 99), 2),
           "health_max_ms": round(max(health_ms, default=float("nan")), 2),
           "refused_probes": len(refused_ms),
           "refused_p50_ms": round(pctl(refused_ms, 50), 2), "refused_p99_ms": round(pctl(refused_ms, 99), 2),
           "refused_in_load_p99_ms": round(pctl([t * 1e3 for c, t in calls if c == "RESOURCE_EXHAUSTED"], 99), 2),
           "drain_s": round(drain, 2)}
    out["ok"] = (out["health_p99_ms"] <= 100 and not health_failures and codes.get("OK", 0) > 0
                 and (not refused_ms or out["refused_p99_ms"] <= 50) and drain < 60
                 and set(codes) <= {"OK", "RESOURCE_EXHAUSTED"})
    return out


def soak(artifacts: Path, duration: float = 60.0, in_flight: int = 8, cap_mb: float = 20.0, server_args=()) -> dict:
    """``in_flight`` clients mixing verified and recorded calls for ``duration`` s, the recordings directory
    capped at ``cap_mb``; RSS, threads and the directory's size sampled every 0.25 s."""
    cap = int(cap_mb * 1e6)
    requests = [
        ("Adjust", pb.AdjustRequest(trajectory=X, feedback="reach higher", verify=True)),
        ("Adjust", pb.AdjustRequest(trajectory=X, feedback="move left", verify=True, record=True)),
        ("Describe", pb.DescribeRequest(before=X, after=X_AFTER, record=True)),
        ("Extrapolate", pb.ExtrapolateRequest(trajectory=X, feedback="move right", lambdas=[0, 0.5, 1, 1.5, 2],
                                              verify=True, record=True)),
        ("Encode", pb.EncodeRequest(feedback="move up")),
    ]
    with tempfile.TemporaryDirectory() as rec, ServerProcess(
            artifacts, rec, extra_args=("--no-call-log", "--recordings-max-bytes", str(cap), *server_args)) as s:
        stop = threading.Event()
        codes: Counter = Counter()
        lock = threading.Lock()
        samples: list[tuple[float, float, int, int]] = []

        def client(i):
            stub = pb_grpc.NudgeStub(s.channel())
            k = i
            while not stop.is_set():
                name, req = requests[k % len(requests)]
                k += 1
                try:
                    getattr(stub, name)(req, timeout=60)
                    code = "OK"
                except grpc.RpcError as e:
                    code = f"{e.code().name}: {e.details()[:80]}"
                with lock:
                    codes[code] += 1

        workers = [threading.Thread(target=client, args=(i,), daemon=True) for i in range(in_flight)]
        t0 = time.monotonic()
        for w in workers:
            w.start()
        while time.monotonic() - t0 < duration:
            samples.append((time.monotonic() - t0, rss_mb(s.proc.pid), threads(s.proc.pid), dir_bytes(Path(rec))))
            time.sleep(0.25)
        stop.set()
        for w in workers:
            w.join(60)
    warm = [x for x in samples if x[0] >= min(5.0, duration / 4)] or samples
    out = {"duration_s": duration, "in_flight": in_flight, "calls": dict(codes),
           "errors": sum(v for k, v in codes.items() if k != "OK"),
           "rss_first_mb": round(warm[0][1], 1), "rss_last_mb": round(warm[-1][1], 1),
           "rss_growth_mb": round(warm[-1][1] - warm[0][1], 1),
           "threads_min": min(x[2] for x in warm), "threads_max": max(x[2] for x in warm),
           "recordings_max_bytes_seen": max(x[3] for x in samples), "recordings_cap_bytes": cap}
    # rerun-sdk runs a writer thread per file while it is written: the count moves by a few between samples;
    # flat means the last quarter's peak is no higher than the first quarter's
    quarter = max(1, len(warm) // 4)
    out["threads_peak_first_quarter"] = max(x[2] for x in warm[:quarter])
    out["threads_peak_last_quarter"] = max(x[2] for x in warm[-quarter:])
    out["ok"] = (out["errors"] == 0 and out["rss_growth_mb"] <= 20 and out["recordings_max_bytes_seen"] <= cap
                 and out["threads_peak_last_quarter"] <= out["threads_peak_first_quarter"])
    return out


def sigterm(artifacts: Path, graces=(0.0, 0.5, 2.0), in_flight: int = 8, server_args=()) -> dict:
    """Per grace: ``in_flight`` clients send slow recorded calls, SIGTERM lands 1 s in; exit time after the
    signal, every answer's code, and whether the log holds an INTERNAL."""
    rounds = []
    for grace in graces:
        with tempfile.TemporaryDirectory() as rec:
            s = ServerProcess(artifacts, rec, extra_args=("--grace", str(grace), "--record-all", *server_args))
            s.start()
            answers: Counter = Counter()
            lock = threading.Lock()

            def client():
                stub = pb_grpc.NudgeStub(s.channel())
                while True:
                    try:
                        stub.Extrapolate(SLOW, timeout=60)
                        kind = "OK"
                    except grpc.RpcError as e:
                        d = e.details() or ""
                        kind = e.code().name + (" (documented)" if any(m in d for m in SHUTDOWN_CODES)
                                                else " (connection gone)" if "connect" in d.lower() else f" {d[:60]}")
                    with lock:
                        answers[kind] += 1
                    if kind != "OK":
                        return

            workers = [threading.Thread(target=client, daemon=True) for _ in range(in_flight)]
            for w in workers:
                w.start()
            time.sleep(1.0)
            t0 = time.monotonic()
            s.proc.send_signal(signal.SIGTERM)
            rc = s.proc.wait(60)
            took = time.monotonic() - t0
            for w in workers:
                w.join(60)
            log = s.output
            s.close()
            bad = [k for k in answers if k != "OK" and not k.endswith(("(documented)", "(connection gone)"))]
            rounds.append({"grace_s": grace, "exit_after_s": round(took, 2), "exit_code": rc, "answers": dict(answers),
                           "internal_in_log": "INTERNAL" in log or "Traceback" in log,
                           "ok": rc == 0 and took <= grace + 1 and not bad and "INTERNAL" not in log})
    return {"rounds": rounds, "ok": all(r["ok"] for r in rounds)}


def sigkill(artifacts: Path, rounds: int = 3, in_flight: int = 4, server_args=()) -> dict:
    """Per round: clients make recorded calls, SIGKILL lands 0.2-1.0 s after the first file; then every .rrd under a final
    name is checked, and a restart on the same directory reports what it cleaned."""
    from service.ops.retention import is_complete  # here: the other scenarios also run against older trees

    out = []
    rng = random.Random(0)
    for _ in range(rounds):
        with tempfile.TemporaryDirectory() as rec:
            s = ServerProcess(artifacts, rec, extra_args=("--record-all", *server_args))
            s.start()
            stop = threading.Event()

            def client(i):
                stub = pb_grpc.NudgeStub(s.channel())
                while not stop.is_set():
                    try:
                        if i % 2:
                            stub.Describe(pb.DescribeRequest(before=X, after=X_AFTER), timeout=30)
                        else:
                            stub.Adjust(pb.AdjustRequest(trajectory=X, feedback="move left", verify=True), timeout=30)
                    except (grpc.RpcError, ValueError):  # ValueError: the kill closed the channel between calls
                        return

            workers = [threading.Thread(target=client, args=(i,), daemon=True) for i in range(in_flight)]
            for w in workers:
                w.start()
            deadline = time.monotonic() + 30
            while not list(Path(rec).glob("*.rrd")) and time.monotonic() < deadline:
                time.sleep(0.01)  # the first recording waits for `import rerun`: kill while files are written
            time.sleep(0.2 + 0.8 * rng.random())
            s.stop(signal.SIGKILL)
            stop.set()
            for w in workers:
                w.join(30)
            s.close()
            directory = Path(rec)
            finals = list(directory.glob("*.rrd"))
            partials = [p.name for p in directory.glob(".*.partial")]
            unverifiable = [p.name for p in finals if not is_complete(p)]
            again = ServerProcess(artifacts, rec)
            try:
                again.start()
                again.stop()  # its log lines are queued (service.ops.logs): all written once it has exited
                log = again.output
            finally:
                again.close()
            m = re.search(r"removed (\d+) incomplete recording", log)
            cleaned = int(m.group(1)) if m else 0
            out.append({"finals": len(finals), "unverifiable_finals": len(unverifiable), "partials_left": len(partials),
                        "restart_cleaned": cleaned, "restart_reported": bool(m) or "no incomplete files" in log,
                        "ok": not unverifiable and cleaned == len(partials)})
    return {"rounds": out, "ok": all(r["ok"] for r in out)}


# --- command line ------------------------------------------------------------------------------------------

def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="tools/load.py", description=__doc__.split("\n\n")[0])
    p.add_argument("scenario", choices=("slow-connections", "soak", "sigterm", "sigkill", "all"))
    p.add_argument("--artifacts", type=Path, default=Path("artifacts"))
    p.add_argument("--connections", type=int, default=200, help="slow-connections: clients (default 200)")
    p.add_argument("--duration", type=float, default=None, help="seconds (slow-connections 20, soak 60)")
    p.add_argument("--in-flight", type=int, default=8, help="soak/sigterm: clients (default 8)")
    p.add_argument("--graces", default="0,0.5,2", help="sigterm: comma-separated --grace values")
    p.add_argument("--rounds", type=int, default=3, help="sigkill: rounds (default 3)")
    p.add_argument("--server-arg", action="append", default=[], dest="server_args")
    p.add_argument("--json", action="store_true")
    a = p.parse_args(argv)
    if not (a.artifacts / "reacher" / "manifest.json").is_file():
        p.error(f"artifacts is {str(a.artifacts)!r}, which has no reacher/manifest.json; train first")
    results = {}
    sa = tuple(a.server_args)
    if a.scenario in ("slow-connections", "all"):
        results["slow_connections"] = slow_connections(a.artifacts, a.connections, a.duration or 20.0, sa)
    if a.scenario in ("soak", "all"):
        results["soak"] = soak(a.artifacts, a.duration or 60.0, a.in_flight, server_args=sa)
    if a.scenario in ("sigterm", "all"):
        results["sigterm"] = sigterm(a.artifacts, tuple(float(g) for g in a.graces.split(",")), a.in_flight, sa)
    if a.scenario in ("sigkill", "all"):
        results["sigkill"] = sigkill(a.artifacts, a.rounds, server_args=sa)
    ok = all(r["ok"] for r in results.values())
    if a.json:
        print(json.dumps({**results, "ok": ok}))
    else:
        for name, r in results.items():
            print(f"== {name}: {'PASS' if r['ok'] else 'FAIL'}")
            for k, v in r.items():
                if k != "ok":
                    print(f"  {k:<28} {v}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
