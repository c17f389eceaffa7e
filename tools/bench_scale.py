"""Throughput and scale benchmark, every server side by side in one run; prints figures and ratios (not a test).

    python tools/bench_scale.py                               # ~3 min on 2 busy cores
    python tools/bench_scale.py --baseline-root /tmp/main     # also another checkout (e.g. `git archive main`)
    python tools/bench_scale.py --baseline-root /tmp/main --baseline-args "--workers 1 --no-call-log"
    python tools/bench_scale.py --calls 300 --repeats 1 --json

Starts, each in its own process on a free loopback port: a bare grpc-python echo server
(:mod:`tools.bare_echo`, the floor) and the same on grpc.aio (``--aio``) and on grpc.aio with uvloop
(``--aio --uvloop``, the floor of nudge's server design), nudge with ``--workers 1`` (without and with its
call log, on asyncio's event loop instead of uvloop's, and with ``--pin-cpus``), nudge on a copy
of the artifacts without the optional fused Adjust graph (``nudge_four_graphs``, when the artifacts have it),
nudge with ``--workers 2 --no-call-log`` (unpinned and pinned), and the baseline checkout's ``python -m
service`` with its default flags, when given. Then, ``--repeats`` times, interleaved so that a noisy moment
hits every server alike:

1. sequential p50 of bare Echo, nudge Echo and nudge Adjust (reacher, no verification), and their ratios;
2. throughput with 8 calls in flight on one channel: bare Echo (both floors), nudge Echo, nudge Adjust, each
   with the CPU time the client and the server spent per call (on shared CPUs their sums bound the ratios),
   and each server's CPU per call against the bare echo server's;
3. Adjust throughput with 16 in flight spread over 8 connections, 1 worker vs 2 workers (each unpinned and
   pinned), from two load generators: grpc's synchronous stubs with futures (as in the other figures) and a
   grpc.aio client, which spends less CPU per call. With each, the CPU time the client (this process) and
   the servers spent per call: where the client shares the machine's CPUs, ``CPUs / (client + server)``
   calls per second is the most 2 workers can reach;
4. a batch of 64 trajectories in one Adjust vs 64 single Adjusts: trajectories per second;
5. verified Adjust p50, the closed loop's (a sized ask met in execution: ``CLOSED_LOOP``) p50 and verified
   Extrapolate of 64 lambdas p50, each with the server's CPU per call.

Quoted: the median over repeats of each figure and each ratio. Also: cold start to SERVING per server and the
resident memory (RSS) of each worker process. The machine is shared: read the ratios, not the absolute times.
"""

from __future__ import annotations

import sys
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from clients.bootstrap import prepare
    prepare(__file__)

import argparse
import asyncio
import json
import os
import shutil
import statistics
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass

import grpc
import numpy as np

from clients.arrays import to_tensor
from clients.examples import example_trajectory
from nudge.v1 import nudge_pb2 as pb
from nudge.v1 import nudge_pb2_grpc
from nudge import manifest as mf
from tools import timing
from tools.server_process import ServerProcess

FEEDBACK = "reach higher"
WORKER_SETS = ("nudge", "nudge2", "nudge_pinned", "nudge2_pinned")
"""The servers of the 16-in-flight figure: 1 and 2 workers, unpinned and with --pin-cpus."""
LAMBDAS = 64
BATCH = 64
CLOSED_LOOP = (1.5, -1.0)
"""The closed loop's sized ask, cm (README's ``adjust --dx 1.5 --dy -1``): verifications until it is met."""


@dataclass
class ScaleConfig:
    # the exported models every nudge server loads
    artifacts: Path = Path("artifacts")
    # sequential calls per figure and repeat (throughput runs use 2x, verified calls 1/10)
    calls: int = 1000
    # interleaved repeats; the median of each figure and ratio is quoted
    repeats: int = 3
    # another checkout whose `python -m service` (default flags) runs beside, e.g. main before this work
    baseline_root: Path | None = None
    # flags for the baseline's server instead of its defaults, e.g. "--workers 1 --no-call-log" (as nudge's)
    baseline_args: str = ""
    # the export the baseline serves (None: ``artifacts``); a checkout from before an interface change refuses
    # this build's export, so it is given one of its own
    baseline_artifacts: Path | None = None
    # print JSON instead of the table
    json: bool = False

    def validate(self) -> "ScaleConfig":
        if self.calls < 20 or self.repeats < 1:
            raise ValueError(f"calls is {self.calls} and repeats {self.repeats}; expected calls >= 20, repeats >= 1")
        if self.baseline_root is not None and not (Path(self.baseline_root) / "service").is_dir():
            raise ValueError(f"baseline_root {self.baseline_root} holds no service/ package")
        if self.baseline_artifacts is not None and not Path(self.baseline_artifacts).is_dir():
            raise ValueError(f"baseline_artifacts {self.baseline_artifacts} is not a directory")
        return self


def rss_mb(pid: int) -> float:
    for line in open(f"/proc/{pid}/status"):
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def children(pid: int) -> list[int]:
    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                if int(open(f"/proc/{entry}/stat").read().rsplit(")", 1)[1].split()[1]) == pid:
                    out.append(int(entry))
            except OSError:
                pass
    return out


def process_cpu_clock(pid: int) -> int:
    """The clock id of process ``pid``'s CPU time, every thread, user and system (clock_getcpuclockid(3) on
    Linux: ``((~pid) << 3) | CPUCLOCK_SCHED``), read to the nanosecond; /proc's utime and stime count in
    10 ms ticks, so a figure of a few dozen calls could read 0 or a tick too many."""
    return ((~pid) << 3) | 2


def cpu_seconds(pids: list[int]) -> float:
    """User + system CPU seconds the processes ``pids`` have used so far (a process that has exited counts
    0)."""
    total = 0.0
    for pid in pids:
        try:
            total += time.clock_gettime(process_cpu_clock(pid))
        except OSError:
            continue
    return total


def own_cpu_seconds() -> float:
    """User + system CPU seconds of this process, every thread (the client's share of a run)."""
    t = os.times()
    return t.user + t.system


def accounted(run: Callable[[], float], n: int, server_pids: list[int]) -> dict:
    """``run()`` (n calls -> calls per second) plus the CPU each side spent per call: on a machine where the
    load generator shares the cores, ``cores / (client + server)`` calls per second is the most any number of
    workers can serve."""
    c0, s0 = own_cpu_seconds(), cpu_seconds(server_pids)
    rate = run()
    return {"per_s": rate, "client_cpu_us": (own_cpu_seconds() - c0) / n * 1e6,
            "server_cpu_us": (cpu_seconds(server_pids) - s0) / n * 1e6}


def without_fused(artifacts: Path, out: Path) -> Path | None:
    """A copy of ``artifacts`` whose domains lack the optional fused Adjust graph (served by the four graphs),
    or None when no domain has it: the fused graph's worth, side by side."""
    domains = [d for d in sorted(Path(artifacts).iterdir()) if (d / mf.MANIFEST).is_file()]
    if not any(set(mf.FUSED_ADJUST) & set(mf.load(d).optional_graphs) for d in domains):
        return None
    for d in Path(artifacts).iterdir():
        if d.is_dir():
            shutil.copytree(d, out / d.name, ignore=shutil.ignore_patterns("*.rrd"))
    for d in domains:
        m = mf.load(out / d.name)
        for spec in [m.optional_graphs.pop(name) for name in mf.FUSED_ADJUST if name in m.optional_graphs]:
            (out / d.name / spec.file).unlink()
            m.files.pop(spec.file)
        m.write(out / d.name)
    return out


def server_cpu_per_call(call: Callable[[], object], n: int, pids: list[int]) -> tuple[np.ndarray, float]:
    """(n,) seconds of ``n`` sequential calls after 2 untimed ones, and the server's CPU µs per timed call."""
    for _ in range(2):
        call()
    s0 = cpu_seconds(pids)
    times = timing.per_call(call, n)
    return times, (cpu_seconds(pids) - s0) / n * 1e6


def aio_throughput(target: str, method: str, request, n: int, in_flight: int, connections: int) -> float:
    """Calls per second for ``n`` calls of ``method`` with ``in_flight`` outstanding, spread over
    ``connections`` grpc.aio channels with a connection each: a load generator on one event loop, which
    spends less CPU per call than grpc's synchronous stubs with futures (their callbacks hop threads)."""

    async def drive() -> float:
        chans = [grpc.aio.insecure_channel(target, options=[("grpc.use_local_subchannel_pool", 1)])
                 for _ in range(connections)]
        try:
            calls = [getattr(nudge_pb2_grpc.NudgeStub(c), method) for c in chans]
            for call in calls:  # every connection open before the clock starts
                await call(request, timeout=30)
            left = n

            async def caller(k: int) -> None:
                nonlocal left
                call = calls[k % len(calls)]
                while left > 0:
                    left -= 1  # one event loop: no other caller runs between the test and the decrement
                    await call(request, timeout=30)

            t0 = time.perf_counter()
            await asyncio.gather(*(caller(k) for k in range(in_flight)))
            return n / (time.perf_counter() - t0)
        finally:
            for c in chans:
                await c.close()

    return asyncio.run(drive())


def channels(target: str, n: int) -> list[grpc.Channel]:
    """``n`` channels with their own connections (grpc shares a subchannel between identical channels; a
    local subchannel pool per channel prevents it), so that SO_REUSEPORT can spread them over workers."""
    return [grpc.insecure_channel(target, options=[("grpc.use_local_subchannel_pool", 1)]) for _ in range(n)]


def spread(stubs, method: str, request):
    """A start function for timing.throughput that cycles the calls over ``stubs``."""
    calls = [getattr(s, method).future for s in stubs]
    state = {"i": 0}

    def start():
        state["i"] += 1
        return calls[state["i"] % len(calls)](request, timeout=30)

    return start


def run(cfg: ScaleConfig) -> dict:
    traj = example_trajectory("reacher")
    echo = pb.EchoRequest()
    adjust = pb.AdjustRequest(domain="reacher", trajectory=to_tensor(traj), feedback=FEEDBACK)
    verified = pb.AdjustRequest(domain="reacher", trajectory=to_tensor(traj), feedback=FEEDBACK, verify=True)
    batch = pb.AdjustRequest(domain="reacher", trajectory=to_tensor(np.repeat(traj[None], BATCH, 0)),
                             feedback=FEEDBACK)
    extrapolate = pb.ExtrapolateRequest(domain="reacher", trajectory=to_tensor(traj), feedback=FEEDBACK,
                                        verify=True, range=pb.LambdaRange(start=-2, stop=2, count=LAMBDAS))
    closed = pb.AdjustRequest(domain="reacher", trajectory=to_tensor(traj), verify=True,
                              ask=pb.Ask(dx=CLOSED_LOOP[0], dy=CLOSED_LOOP[1], sized=True))
    figures: dict = {"runs": [], "load_average_1min_start": os.getloadavg()[0]}
    with tempfile.TemporaryDirectory(prefix="nudge-scale-") as tmp:
        servers = {"bare": ServerProcess(cfg.artifacts, Path(tmp) / "b", workers=None, module="tools.bare_echo"),
                   "bare_aio": ServerProcess(cfg.artifacts, Path(tmp) / "ba", workers=None, module="tools.bare_echo",
                                             extra_args=("--aio",)),
                   "bare_uvloop": ServerProcess(cfg.artifacts, Path(tmp) / "bu", workers=None,
                                                module="tools.bare_echo", extra_args=("--aio", "--uvloop")),
                   "nudge": ServerProcess(cfg.artifacts, Path(tmp) / "n1", workers=1, extra_args=("--no-call-log",)),
                   "nudge_logged": ServerProcess(cfg.artifacts, Path(tmp) / "nl", workers=1),
                   # the same as "nudge" on asyncio's own event loop instead of uvloop's (the default)
                   "nudge_asyncio": ServerProcess(cfg.artifacts, Path(tmp) / "na", workers=1,
                                                  extra_args=("--no-call-log", "--event-loop", "asyncio")),
                   "nudge_pinned": ServerProcess(cfg.artifacts, Path(tmp) / "np", workers=1,
                                                 extra_args=("--no-call-log", "--pin-cpus")),
                   # as the 1-worker servers they are compared with: without the call log
                   "nudge2": ServerProcess(cfg.artifacts, Path(tmp) / "n2", workers=2, extra_args=("--no-call-log",)),
                   "nudge2_pinned": ServerProcess(cfg.artifacts, Path(tmp) / "n2p", workers=2,
                                                  extra_args=("--no-call-log", "--pin-cpus"))}
        four = without_fused(cfg.artifacts, Path(tmp) / "four-graphs")
        if four is not None:
            servers["nudge_four_graphs"] = ServerProcess(four, Path(tmp) / "n4", workers=1,
                                                         extra_args=("--no-call-log",))
        if cfg.baseline_root is not None:
            servers["baseline"] = ServerProcess(cfg.baseline_artifacts or cfg.artifacts, Path(tmp) / "m", workers=None,
                                                root=cfg.baseline_root,
                                                extra_args=tuple(cfg.baseline_args.split()))
        try:
            figures["cold_start_s"] = {name: s.start() for name, s in servers.items()}
            figures["rss_mb"] = {name: [round(rss_mb(p), 1) for p in ([s.proc.pid] if not name.startswith("nudge2")
                                                                     else children(s.proc.pid))]
                                 for name, s in servers.items()}
            # every process that serves: the server, and a supervisor's workers
            pids = {name: [s.proc.pid, *children(s.proc.pid)] for name, s in servers.items()}
            chans = {name: grpc.insecure_channel(s.target) for name, s in servers.items()}
            stubs = {name: nudge_pb2_grpc.NudgeStub(c) for name, c in chans.items()}
            multi = {name: [nudge_pb2_grpc.NudgeStub(c) for c in channels(servers[name].target, 8)]
                     for name in WORKER_SETS}
            nudges = [n for n in ("nudge", "nudge_logged", "nudge_asyncio", "nudge_pinned", "nudge_four_graphs", "baseline")
                      if n in servers]
            seq = {"bare/Echo": lambda: stubs["bare"].Echo(echo, timeout=10)}
            for n in nudges:
                seq[f"{n}/Echo"] = (lambda st: lambda: st.Echo(echo, timeout=10))(stubs[n])
                seq[f"{n}/Adjust"] = (lambda st: lambda: st.Adjust(adjust, timeout=10))(stubs[n])
            timing.sequential(seq, 100)  # warm-up, every connection open
            for _ in range(cfg.repeats):
                r: dict = {}
                lat = timing.sequential(seq, cfg.calls)
                r["p50_us"] = {k: float(np.median(v)) * 1e6 for k, v in lat.items()}
                calls8 = 2 * cfg.calls
                eight = {f"{b}/Echo": accounted((lambda st: lambda: timing.throughput(
                    lambda: st.Echo.future(echo, timeout=30), calls8, 8))(stubs[b]), calls8, pids[b])
                    for b in ("bare", "bare_aio", "bare_uvloop")}
                for n in nudges:
                    st = stubs[n]
                    for method, req in (("Echo", echo), ("Adjust", adjust)):
                        future = getattr(st, method).future
                        eight[f"{n}/{method}"] = accounted(lambda: timing.throughput(
                            lambda: future(req, timeout=30), calls8, 8), calls8, pids[n])
                r["throughput_8"] = {k: v["per_s"] for k, v in eight.items()}
                r["cpu_8_us"] = {k: {c: v[c] for c in ("client_cpu_us", "server_cpu_us")} for k, v in eight.items()}
                # 16 in flight over 8 connections, from each load generator
                loaders = {"futures": lambda n: timing.throughput(spread(multi[n], "Adjust", adjust), calls8, 16),
                           "aio": lambda n: aio_throughput(servers[n].target, "Adjust", adjust, calls8, 16, 8)}
                r["workers_16"] = {client: {n: accounted(lambda: load(n), calls8, pids[n]) for n in WORKER_SETS}
                                   for client, load in loaders.items()}
                singles = timing.per_call(lambda: stubs["nudge"].Adjust(adjust, timeout=10), max(20, cfg.calls // 10))
                # with the server's CPU per trajectory of the batch, against a single Adjust's (8 in flight above)
                n_batch = max(5, cfg.calls // 50)
                batched, batch_cpu = server_cpu_per_call(lambda: stubs["nudge"].Adjust(batch, timeout=30), n_batch,
                                                         pids["nudge"])
                r["batch"] = {"single_per_s": 1 / float(np.median(singles)),
                              "batch_trajectories_per_s": BATCH / float(np.median(batched)),
                              "server_cpu_us_per_trajectory": batch_cpu / BATCH}
                n_ver = max(10, cfg.calls // 20)
                verified_runs = {n: server_cpu_per_call((lambda st: lambda: st.Adjust(verified, timeout=30))(stubs[n]),
                                                        n_ver, pids[n]) for n in nudges}
                r["verified_adjust_ms"] = {n: float(np.median(v[0])) * 1e3 for n, v in verified_runs.items()}
                r["verified_adjust_server_cpu_us"] = {n: v[1] for n, v in verified_runs.items()}
                closed_runs = {n: server_cpu_per_call((lambda st: lambda: st.Adjust(closed, timeout=30))(stubs[n]),
                                                      n_ver, pids[n]) for n in nudges}
                r["closed_loop_adjust_ms"] = {n: float(np.median(v[0])) * 1e3 for n, v in closed_runs.items()}
                r["closed_loop_server_cpu_us"] = {n: v[1] for n, v in closed_runs.items()}
                r["verified_extrapolate_64_ms"] = {n: float(np.median(timing.per_call(
                    (lambda st: lambda: st.Extrapolate(extrapolate, timeout=60))(stubs[n]), max(5, n_ver // 4),
                    warmup=1))) * 1e3 for n in nudges}
                figures["runs"].append(ratios(r, nudges))
            for c in chans.values():
                c.close()
        finally:
            for s in servers.values():
                s.close()
    figures["median"] = median_of(figures["runs"])
    figures["load_average_1min"] = os.getloadavg()[0]
    return figures


def ratios(r: dict, nudges: list[str]) -> dict:
    p, t, c = r["p50_us"], r["throughput_8"], r["cpu_8_us"]
    bare_cpu = c["bare/Echo"]["server_cpu_us"] or float("nan")  # 0 only if the server's clock could not be read
    r["bare_aio_echo_server_cpu_x_bare"] = c["bare_aio/Echo"]["server_cpu_us"] / bare_cpu
    r["bare_uvloop_echo_server_cpu_x_bare"] = c["bare_uvloop/Echo"]["server_cpu_us"] / bare_cpu
    for n in nudges:
        r[f"{n}_echo_server_cpu_x_bare"] = c[f"{n}/Echo"]["server_cpu_us"] / bare_cpu
        r[f"{n}_adjust_server_cpu_x_bare"] = c[f"{n}/Adjust"]["server_cpu_us"] / bare_cpu
        r[f"{n}_echo_p50_x_bare"] = p[f"{n}/Echo"] / p["bare/Echo"]
        r[f"{n}_adjust_p50_x_bare"] = p[f"{n}/Adjust"] / p["bare/Echo"]
        r[f"{n}_adjust_throughput_x_bare"] = t[f"{n}/Adjust"] / t["bare/Echo"]
        r[f"{n}_echo_throughput_x_bare"] = t[f"{n}/Echo"] / t["bare/Echo"]
    r["batch64_x_single"] = r["batch"]["batch_trajectories_per_s"] / r["batch"]["single_per_s"]
    for client, w in r["workers_16"].items():
        r[f"workers2_x_workers1_{client}"] = w["nudge2"]["per_s"] / w["nudge"]["per_s"]
        r[f"workers2_pinned_x_workers1_pinned_{client}"] = w["nudge2_pinned"]["per_s"] / w["nudge_pinned"]["per_s"]
        # the most 2 workers can serve when the client's CPU comes out of the same cores, against 1 worker's
        spent = w["nudge2"]["client_cpu_us"] + w["nudge2"]["server_cpu_us"]  # 0 only if no clock could be read
        bound = (os.cpu_count() or 1) * 1e6 / spent if spent else float("nan")
        r[f"workers2_cpu_bound_x_workers1_{client}"] = bound / w["nudge"]["per_s"]
    return r


def median_of(runs: list[dict]) -> dict:
    """Per leaf, the median over runs."""
    first = runs[0]
    if isinstance(first, dict):
        return {k: median_of([r[k] for r in runs]) for k in first}
    return statistics.median(runs)


def table(f: dict) -> str:
    m = f["median"]
    p, t = m["p50_us"], m["throughput_8"]
    rows = [("bare echo p50 (us)", f"{p['bare/Echo']:.0f}", "")]
    names = [n for n in ("baseline", "nudge_logged", "nudge", "nudge_asyncio", "nudge_pinned", "nudge_four_graphs")
             if f"{n}/Echo" in p]
    for n in names:
        rows += [(f"{n}: Echo p50 (us)", f"{p[n + '/Echo']:.0f}", f"{m[n + '_echo_p50_x_bare']:.2f}x bare"),
                 (f"{n}: Adjust p50 (us)", f"{p[n + '/Adjust']:.0f}", f"{m[n + '_adjust_p50_x_bare']:.2f}x bare")]
    rows.append(("bare echo throughput, 8 in flight (/s)", f"{t['bare/Echo']:.0f}", ""))
    for n in names:
        rows += [(f"{n}: Echo throughput, 8 in flight (/s)", f"{t[n + '/Echo']:.0f}",
                  f"{m[n + '_echo_throughput_x_bare']:.2f}x bare"),
                 (f"{n}: Adjust throughput, 8 in flight (/s)", f"{t[n + '/Adjust']:.0f}",
                  f"{m[n + '_adjust_throughput_x_bare']:.2f}x bare")]
    c8 = m["cpu_8_us"]
    rows += [("CPU per call, 8 in flight: client / server (us)", "", "server x bare echo's")]
    for k in c8:  # every server started, each method timed
        n, _, method = k.partition("/")
        ratio = m.get(f"{n}_{method.lower()}_server_cpu_x_bare", 1.0 if n == "bare" else float("nan"))
        rows.append((f"  {k}", f"{c8[k]['client_cpu_us']:.0f} / {c8[k]['server_cpu_us']:.0f}", f"{ratio:.2f}x"))
    rows += [("Adjust throughput, 16 in flight over 8 connections", "", "")]
    for client, label in (("futures", "grpc sync stubs + futures"), ("aio", "grpc.aio client")):
        w = m["workers_16"][client]
        cpu = [f"{w[n]['client_cpu_us']:.0f} / {w[n]['server_cpu_us']:.0f}" for n in WORKER_SETS]
        rows += [(f"  {label}: 1 worker (/s)", f"{w['nudge']['per_s']:.0f}", ""),
                 (f"  {label}: 2 workers (/s)", f"{w['nudge2']['per_s']:.0f}",
                  f"{m['workers2_x_workers1_' + client]:.2f}x 1 worker"),
                 (f"  {label}: 1 / 2 workers with --pin-cpus (/s)",
                  f"{w['nudge_pinned']['per_s']:.0f} / {w['nudge2_pinned']['per_s']:.0f}",
                  f"{m['workers2_pinned_x_workers1_pinned_' + client]:.2f}x"),
                 (f"  {label}: CPU per call, client / server, {' | '.join(WORKER_SETS)} (us)", " | ".join(cpu), ""),
                 (f"  {label}: most {os.cpu_count()} CPUs allow 2 workers", "",
                  f"{m['workers2_cpu_bound_x_workers1_' + client]:.2f}x 1 worker")]
    rows += [("single Adjust, trajectories/s", f"{m['batch']['single_per_s']:.0f}", ""),
             (f"batch of {BATCH} in one Adjust, trajectories/s", f"{m['batch']['batch_trajectories_per_s']:.0f}",
              f"{m['batch64_x_single']:.1f}x single"),
             (f"batch of {BATCH}: server CPU per trajectory (us)", f"{m['batch']['server_cpu_us_per_trajectory']:.0f}",
              f"single Adjust at 8 in flight: {c8['nudge/Adjust']['server_cpu_us']:.0f}")]
    for n in names:
        rows += [(f"{n}: verified Adjust p50 (ms)", f"{m['verified_adjust_ms'][n]:.2f}",
                  f"server CPU {m['verified_adjust_server_cpu_us'][n]:.0f} us/call"),
                 (f"{n}: closed loop (sized ask {CLOSED_LOOP[0]:g}, {CLOSED_LOOP[1]:g} cm, verified) p50 (ms)",
                  f"{m['closed_loop_adjust_ms'][n]:.2f}", f"server CPU {m['closed_loop_server_cpu_us'][n]:.0f} us/call"),
                 (f"{n}: verified Extrapolate, {LAMBDAS} lambdas, p50 (ms)",
                  f"{m['verified_extrapolate_64_ms'][n]:.1f}", "")]
    rows += [(f"cold start to SERVING (s): {name}", f"{s:.2f}", "") for name, s in f["cold_start_s"].items()]
    rows += [(f"RSS per process (MB): {name}", ", ".join(f"{v:.0f}" for v in rss), "")
             for name, rss in f["rss_mb"].items()]
    w0 = max(len(r[0]) for r in rows)
    lines = [f"{r[0].ljust(w0)}  {r[1]:>10}  {r[2]}" for r in rows]
    lines.append(f"medians of {len(f['runs'])} interleaved repeats; bare = grpc's thread-pool server, bare_aio = "
                 "grpc.aio, bare_uvloop = grpc.aio on uvloop, all echoing bytes; nudge = --workers 1 --no-call-log "
                 "(on uvloop), nudge_asyncio = nudge on asyncio's event loop, nudge_logged = --workers 1 with "
                 "the call log, nudge_pinned = nudge with --pin-cpus, nudge_four_graphs = nudge without the fused "
                 "Adjust graph, nudge2 = --workers 2 --no-call-log; 1-min load average "
                 f"{f.get('load_average_1min_start', float('nan')):.2f} at the start, {f['load_average_1min']:.2f} "
                 f"at the end, on {os.cpu_count()} CPUs")
    return "\n".join(lines)


def parse_args(argv=None) -> ScaleConfig:
    d = ScaleConfig()
    ap = argparse.ArgumentParser(prog="bench_scale.py", description=__doc__.split("\n\n")[0],
                                 epilog=__doc__.split("\n\n", 1)[1], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--artifacts", default=str(d.artifacts))
    ap.add_argument("--calls", type=int, default=d.calls)
    ap.add_argument("--repeats", type=int, default=d.repeats)
    ap.add_argument("--baseline-root", default=None, help="another checkout to run beside (default: none)")
    ap.add_argument("--baseline-args", default=d.baseline_args,
                    help="the baseline server's flags instead of its defaults, e.g. '--workers 1 --no-call-log'")
    ap.add_argument("--baseline-artifacts", default=None,
                    help="the export the baseline serves (default: --artifacts; an older checkout may not read it)")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    try:
        return ScaleConfig(Path(a.artifacts), a.calls, a.repeats,
                           None if a.baseline_root is None else Path(a.baseline_root), baseline_args=a.baseline_args,
                           baseline_artifacts=None if a.baseline_artifacts is None else Path(a.baseline_artifacts),
                           json=a.json).validate()
    except ValueError as e:
        ap.error(str(e))


def main(argv=None) -> int:
    cfg = parse_args(argv)
    f = run(cfg)
    print(json.dumps(f, indent=2) if cfg.json else table(f))
    return 0


if __name__ == "__main__":
    sys.exit(main())
