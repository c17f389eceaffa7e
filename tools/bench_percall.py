"""Server CPU per call, many short interleaved rounds: the floors and nudge on each event loop (prints figures; not
a test).

    python tools/bench_percall.py                       # 9 rounds of 3000 calls per server and method
    python tools/bench_percall.py --rounds 15 --json
    python tools/bench_percall.py --baseline-root /tmp/main     # another checkout's server beside, same calls

``tools/bench_scale.py`` measures everything once per repeat, a few seconds apart; on a shared 2-vCPU VM one
server's CPU per call moves by ±25% between its repeats, more than the event loops differ. This runs only the
per-call figures, in many short rounds, each round every server in turn (a noisy moment hits all alike), and
quotes the median over rounds of each server's CPU per call and of its ratio to the thread-pool echo server's
in the same round. Servers, each its own process on loopback: grpc's thread-pool echo (``bare``, the floor),
grpc.aio's echo on asyncio's loop and on uvloop's (``bare_aio``, ``bare_uvloop``), and nudge ``--workers 1
--no-call-log`` on uvloop (the default) and on asyncio (``nudge_asyncio``). Calls: Echo on every server, Adjust
(reacher, "reach higher", no verification) on nudge's, 8 in flight on one channel, grpc's synchronous stubs
with futures, and a batch of 64 trajectories in one Adjust (``Adjust64``, one call in flight, a fifteenth as many
calls: its CPU is quoted per trajectory). Server CPU is user + system time of the server's process, every thread,
from its CPU clock (``tools.bench_scale.cpu_seconds``, to the nanosecond);
with ``--baseline-root``, that checkout's server (``baseline``, ``--workers 1 --no-call-log`` on its own default
loop) gets the same calls in every round.
"""

from __future__ import annotations

import sys
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from clients.bootstrap import prepare
    prepare(__file__)

import argparse
import json
import os
import statistics
import tempfile
from dataclasses import dataclass

import grpc
import numpy as np

from clients.arrays import to_tensor
from clients.examples import example_trajectory
from nudge.v1 import nudge_pb2 as pb
from nudge.v1 import nudge_pb2_grpc
from tools import timing
from tools.bench_scale import accounted, children
from tools.server_process import ServerProcess

IN_FLIGHT = 8
BATCH = 64
"""Trajectories in the batched Adjust (its figure is server CPU per trajectory)."""
FLOORS = {"bare": (), "bare_aio": ("--aio",), "bare_uvloop": ("--aio", "--uvloop")}
"""The echo servers (tools/bare_echo.py) and their flags."""
NUDGES = {"nudge": ("--no-call-log",), "nudge_asyncio": ("--no-call-log", "--event-loop", "asyncio")}
"""nudge's servers and their flags (each with --workers 1)."""


@dataclass
class PerCallConfig:
    # the exported models nudge serves
    artifacts: Path = Path("artifacts")
    # interleaved rounds; each figure is the median over them
    rounds: int = 9
    # calls per server and method in one round (a batch of 64: a fifteenth as many)
    calls: int = 3000
    # another checkout whose server gets the same calls (None: none)
    baseline_root: Path | None = None
    # the exported models that checkout serves (None: ``artifacts``)
    baseline_artifacts: Path | None = None

    def validate(self) -> "PerCallConfig":
        if self.rounds < 1:
            raise ValueError(f"rounds is {self.rounds}; expected at least 1")
        if self.calls < 100:
            raise ValueError(f"calls is {self.calls}; expected at least 100")
        if not Path(self.artifacts).is_dir():
            raise ValueError(f"artifacts {self.artifacts} is not a directory; train first (python -m training all)")
        if self.baseline_root is not None and not (Path(self.baseline_root) / "service").is_dir():
            raise ValueError(f"baseline root {self.baseline_root} holds no service/ package; expected a checkout")
        if self.baseline_artifacts is not None and not Path(self.baseline_artifacts).is_dir():
            raise ValueError(f"baseline artifacts {self.baseline_artifacts} is not a directory")
        return self


def run(cfg: PerCallConfig) -> dict:
    echo = pb.EchoRequest()
    trajectory = example_trajectory("reacher")
    adjust = pb.AdjustRequest(domain="reacher", trajectory=to_tensor(trajectory), feedback="reach higher")
    batch = pb.AdjustRequest(domain="reacher", trajectory=to_tensor(np.repeat(trajectory[None], BATCH, 0)),
                             feedback="reach higher")
    rounds = []
    with tempfile.TemporaryDirectory(prefix="nudge-percall-") as tmp:
        servers = {name: ServerProcess(cfg.artifacts, Path(tmp) / name, workers=None, module="tools.bare_echo",
                                       extra_args=args) for name, args in FLOORS.items()}
        servers.update({name: ServerProcess(cfg.artifacts, Path(tmp) / name, workers=1, extra_args=args)
                        for name, args in NUDGES.items()})
        nudges = list(NUDGES)
        if cfg.baseline_root is not None:
            servers["baseline"] = ServerProcess(cfg.baseline_artifacts or cfg.artifacts, Path(tmp) / "baseline",
                                                workers=1, root=cfg.baseline_root, extra_args=("--no-call-log",))
            nudges.append("baseline")
        try:
            for s in servers.values():
                s.start()
            stubs = {name: nudge_pb2_grpc.NudgeStub(grpc.insecure_channel(s.target)) for name, s in servers.items()}
            pids = {name: [s.proc.pid, *children(s.proc.pid)] for name, s in servers.items()}
            # (server, figure, method, request, calls per round, calls in flight, trajectories per call)
            calls = ([(name, "Echo", "Echo", echo, cfg.calls, IN_FLIGHT, 1) for name in servers]
                     + [(name, "Adjust", "Adjust", adjust, cfg.calls, IN_FLIGHT, 1) for name in nudges]
                     + [(name, f"Adjust{BATCH}", "Adjust", batch, max(20, cfg.calls // 15), 1, BATCH)
                        for name in nudges])
            for name, _, method, request, *_ in calls:  # warm-up: connections open, first calls' costs paid
                for _ in range(50):
                    getattr(stubs[name], method)(request, timeout=10)
            for _ in range(cfg.rounds):
                cpu = {}
                for name, figure, method, request, n, in_flight, per_call in calls:
                    start = getattr(stubs[name], method).future
                    figures = accounted(lambda: timing.throughput(lambda: start(request, timeout=30), n, in_flight),
                                        n, pids[name])
                    cpu[f"{name}/{figure}"] = figures["server_cpu_us"] / per_call
                rounds.append(cpu)
        finally:
            for s in servers.values():
                s.close()
    return summary(rounds)


def summary(rounds: list[dict]) -> dict:
    """Medians over rounds of each server's CPU per call and of its ratio to ``bare/Echo`` in the same round."""
    keys = list(rounds[0])
    return {"rounds": rounds, "load_average_1min": os.getloadavg()[0],
            "server_cpu_us": {k: statistics.median(r[k] for r in rounds) for k in keys},
            "x_bare": {k: statistics.median(r[k] / r["bare/Echo"] for r in rounds if r["bare/Echo"] > 0)
                       for k in keys}}


def table(f: dict) -> str:
    lines = [f"{'server/method':24s} {'server CPU/call':>16s} {'x bare':>8s}"]
    for k, us in f["server_cpu_us"].items():
        lines.append(f"{k:24s} {us:13.0f} us {f['x_bare'][k]:7.2f}x")
    lines.append(f"medians of {len(f['rounds'])} interleaved rounds, {IN_FLIGHT} in flight (Adjust{BATCH}: one, "
                 f"server CPU per trajectory); 1-min load average "
                 f"{f['load_average_1min']:.2f} at the end, on {os.cpu_count()} CPUs")
    return "\n".join(lines)


def main(argv=None) -> int:
    d = PerCallConfig()
    ap = argparse.ArgumentParser(prog="bench_percall.py", description=__doc__.split("\n\n")[0])
    ap.add_argument("--artifacts", type=Path, default=d.artifacts)
    ap.add_argument("--rounds", type=int, default=d.rounds)
    ap.add_argument("--calls", type=int, default=d.calls)
    ap.add_argument("--baseline-root", type=Path, default=None, help="another checkout whose server runs beside")
    ap.add_argument("--baseline-artifacts", type=Path, default=None, help="what it serves (default: --artifacts)")
    ap.add_argument("--json", action="store_true", help="print the figures as JSON instead of a table")
    a = ap.parse_args(argv)
    try:
        cfg = PerCallConfig(a.artifacts, a.rounds, a.calls, a.baseline_root, a.baseline_artifacts).validate()
    except ValueError as e:
        ap.error(str(e))
    f = run(cfg)
    print(json.dumps(f, indent=1) if a.json else table(f))
    return 0


if __name__ == "__main__":
    sys.exit(main())
