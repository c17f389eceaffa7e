"""Benchmark of the nudge service, side by side in one run (prints figures; not a test).

    python tools/bench.py                       # artifacts/, 2000 calls, 8 in flight (~20 s)
    python tools/bench.py --calls 200 --starts 1 --json
    python tools/bench.py --server-arg=--threads --server-arg=4

Starts its own server (``python -m service``, default flags) on a free loopback port, then measures from
this process over loopback:

1. cold start: seconds from spawning the server process to health SERVING (median of --starts starts);
2. Echo (empty payload) vs Adjust (reacher, no verification, no recording): p50/p90/p99 of sequential
   calls, interleaved call by call, and throughput with --in-flight calls outstanding (median of
   --rounds interleaved rounds), each as a ratio to Echo;
3. verified Adjust p50 (reacher tracking, no recording);
4. server-side compute + (de)serialization of one Adjust, in this process with the service's own modules:
   bytes -> AdjustRequest -> servicer (engine: parse, E_tau, D_tau) -> AdjustResponse -> bytes;
5. the tensor wire encodings: raw little-endian float32 ``data`` vs packed ``repeated float values``,
   encode+decode time and message size, for one trajectory and for a full Extrapolate's worth.

Latencies are medians of many calls on a noisy 2-core machine: compare the ratios, measured side by side.
"""

from __future__ import annotations

import sys
from pathlib import Path

if __package__ in (None, ""):  # run as a script: find the repository, and its .venv if this python lacks deps
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from clients.bootstrap import prepare
    prepare(__file__)

import argparse
import itertools
import json
import os
import re
import statistics
import tempfile
import time
from dataclasses import dataclass, fields

import grpc
import numpy as np

from clients.arrays import from_tensor, to_tensor
from clients.client import NudgeClient
from clients.examples import example_trajectory
from nudge.manifest import MANIFEST
from nudge.v1 import nudge_pb2 as pb
from nudge.v1 import nudge_pb2_grpc
from tools import timing
from tools.server_process import ServerProcess

TARGETS = {
    "adjust_echo_p50_ratio": ("<=", 1.15),
    "adjust_echo_throughput_ratio": (">=", 0.90),
    "server_adjust_us": ("<=", 50.0),
    "verified_adjust_p50_ms": ("<=", 2.0),
    "sized_adjust_p50_ms": ("<=", 3.0),
    "cold_start_s": ("<=", 1.0),
}
"""Figure -> (comparison, bound): the service's speed targets."""
FEEDBACK = "reach higher"
DOMAIN = "reacher"
SIZED_ASKS = ((2.0, 0.0), (0.0, -3.0), (-1.5, 1.0), (1.0, 2.5), (-3.0, 0.0), (0.0, 1.0), (2.0, 2.0), (-1.0, -2.0))
"""Sized asks (cm) of the closed-loop figure, cycled: every direction sector, 1 to 3 cm (within the arm's reach
from the example start)."""


@dataclass
class BenchConfig:
    # the exported models the server loads (the training pipeline's --out)
    artifacts: Path = Path("artifacts")
    # sequential calls per method, and calls per throughput round; verified and in-process counts scale from it
    calls: int = 2000
    # calls outstanding at once in the throughput runs
    in_flight: int = 8
    # throughput rounds per method, interleaved Echo/Adjust; the median is quoted
    rounds: int = 3
    # server starts timed for the cold start; the median is quoted
    starts: int = 3
    # extra flags for `python -m service` (e.g. --threads 4); none = the server's defaults
    server_args: tuple[str, ...] = ()
    # print the figures as one JSON object instead of the table
    json: bool = False

    def validate(self) -> "BenchConfig":
        problems = []
        if self.calls < 10:
            problems.append(f"calls is {self.calls}; expected >= 10")
        if not 1 <= self.in_flight <= 256:
            problems.append(f"in_flight is {self.in_flight}; expected 1..256")
        if self.rounds < 1:
            problems.append(f"rounds is {self.rounds}; expected >= 1")
        if self.starts < 1:
            problems.append(f"starts is {self.starts}; expected >= 1")
        if not (Path(self.artifacts) / DOMAIN / MANIFEST).is_file():
            problems.append(f"artifacts is {str(self.artifacts)!r}, which has no {DOMAIN}/{MANIFEST}; "
                            f"train first (bash deploy/up.sh or python -m training all --out DIR)")
        if problems:
            raise ValueError("; ".join(problems))
        self.artifacts = Path(self.artifacts)
        return self

    @property
    def verified_calls(self) -> int:
        return max(10, self.calls // 10)


# ---- phases ----------------------------------------------------------------------------------------------

def cold_starts(cfg: BenchConfig, recordings: Path) -> tuple[list[float], ServerProcess]:
    """Start the server ``starts`` times; all but the last are stopped, the last one is returned running."""
    seconds = []
    for i in range(cfg.starts):
        server = ServerProcess(cfg.artifacts, recordings, extra_args=cfg.server_args)
        seconds.append(server.start())
        if i < cfg.starts - 1:
            server.close()
    return seconds, server


CALL_LOG_LINE = rb"\b%s domain=\S+ code=OK ([0-9.]+) ms"
"""The server's per-call log line of a successful call, with its handler time (service/transport/call_log.py)."""
IDLE_GAP_S = 0.0005
"""Pause before each call of the in-process "after idle" figure: about the time between two RPCs."""


def handler_times(server: ServerProcess, since: int, method: str) -> np.ndarray:
    """Seconds the server's ``method`` handler took per call, read from its call log after byte ``since``."""
    line = re.compile(CALL_LOG_LINE % method.encode())
    with open(server.log, "rb") as f:
        f.seek(since)
        return np.array([float(m.group(1)) * 1e-3 for m in line.finditer(f.read())])


def grpc_phase(cfg: BenchConfig, server: ServerProcess) -> dict:
    target = server.target
    traj = example_trajectory(DOMAIN)
    echo_req = pb.EchoRequest()
    adjust_req = pb.AdjustRequest(domain=DOMAIN, trajectory=to_tensor(traj), feedback=FEEDBACK)
    verified_req = pb.AdjustRequest(domain=DOMAIN, trajectory=to_tensor(traj), feedback=FEEDBACK, verify=True)
    out = {}
    with grpc.insecure_channel(target) as channel:
        stub = nudge_pb2_grpc.NudgeStub(channel)
        calls = {"echo": lambda: stub.Echo(echo_req, timeout=10),
                 "adjust": lambda: stub.Adjust(adjust_req, timeout=10)}
        timing.sequential(calls, min(200, cfg.calls))  # warm-up
        log_start = server.log.stat().st_size
        lat = timing.sequential(calls, cfg.calls)
        for name, samples in lat.items():
            out[f"{name}_latency_s"] = timing.percentiles(samples)
        # the same calls as the server saw them: handler time in situ, between real RPCs
        for name, method in (("adjust", "Adjust"), ("echo", "Echo")):
            in_situ = handler_times(server, log_start, method)
            out[f"{name}_handler_in_situ_s"] = timing.percentiles(in_situ) if len(in_situ) else None
        futures = {"echo": lambda: stub.Echo.future(echo_req, timeout=10),
                   "adjust": lambda: stub.Adjust.future(adjust_req, timeout=10)}
        rates = {name: [] for name in futures}
        for _ in range(cfg.rounds):
            for name, start in futures.items():
                rates[name].append(timing.throughput(start, cfg.calls, cfg.in_flight))
        for name, r in rates.items():
            out[f"{name}_throughput"] = statistics.median(r)
            out[f"{name}_throughput_rounds"] = r
        verified = timing.per_call(lambda: stub.Adjust(verified_req, timeout=10), cfg.verified_calls, warmup=5)
        out["verified_adjust_latency_s"] = timing.percentiles(verified)
        # sized asks met in execution (the closed loop), verified: latency and the loop's iterations
        sized = [pb.AdjustRequest(domain=DOMAIN, trajectory=to_tensor(traj), ask=pb.Ask(dx=dx, dy=dy, sized=True),
                                  verify=True) for dx, dy in SIZED_ASKS]
        answers, requests = [], itertools.cycle(sized)

        def one():
            answers.append(stub.Adjust(next(requests), timeout=10))
        out["sized_adjust_latency_s"] = timing.percentiles(timing.per_call(one, cfg.verified_calls, warmup=5))
        out["sized_adjust_iterations_median"] = statistics.median(a.realization.iterations for a in answers)
        out["sized_adjust_met_rate"] = sum(a.realization.met for a in answers) / len(answers)
    # the typed client on top (numpy in, dataclasses out): what a Python caller sees, for information
    with NudgeClient(target) as client:
        typed = timing.per_call(lambda: client.adjust(traj, FEEDBACK), cfg.verified_calls, warmup=5)
    out["typed_client_adjust_latency_s"] = timing.percentiles(typed)
    return out


def in_process_adjust(cfg: BenchConfig) -> tuple[np.ndarray, np.ndarray]:
    """Seconds per Adjust through the service's own servicer, without gRPC: (de)serialization + engine.

    Twice: back to back (the figure the target is about), and each call after an idle pause of
    IDLE_GAP_S, as calls arrive in a server (caches and CPU have cooled a little by then)."""
    from service import models
    from service.engine import Engine
    from service.transport.servicer import NudgeServicer

    servicer = NudgeServicer(max_message_bytes=4 * 1024 * 1024)
    servicer.ready(Engine(models.load_all(cfg.artifacts)))
    one = timing.in_process_adjust(servicer, pb.AdjustRequest(
        domain=DOMAIN, trajectory=to_tensor(example_trajectory(DOMAIN)), feedback=FEEDBACK))

    hot = timing.per_call(one, cfg.calls, warmup=min(200, cfg.calls))
    idle = timing.per_call(one, cfg.calls, gap=IDLE_GAP_S)
    return hot, idle


def wire_encodings(cfg: BenchConfig) -> dict:
    """Per encoding and shape: encode (array -> Tensor -> bytes) and decode (bytes -> Tensor -> array) time,
    medians of many calls, and the serialized size."""
    rng = np.random.default_rng(0)
    traj = example_trajectory(DOMAIN)
    shapes = {"trajectory": traj, "64_trajectories": rng.normal(size=(64,) + traj.shape).astype(np.float32)}
    n = max(50, cfg.calls // 4)
    out = {}
    for what, arr in shapes.items():
        for enc in ("data", "values"):
            raw = to_tensor(arr, enc).SerializeToString()
            assert np.array_equal(from_tensor(pb.Tensor.FromString(raw)), arr)
            t_enc = timing.per_call(lambda: to_tensor(arr, enc).SerializeToString(), n, warmup=10)
            t_dec = timing.per_call(lambda: from_tensor(pb.Tensor.FromString(raw)), n, warmup=10)
            out[f"{what}/{enc}"] = {"shape": list(arr.shape), "bytes": len(raw),
                                    "encode_s": float(np.median(t_enc)), "decode_s": float(np.median(t_dec))}
    return out


def run(cfg: BenchConfig) -> dict:
    t0 = time.monotonic()
    # other work on the machine skews every figure; the load average says how busy it was
    load_before = os.getloadavg()[0]
    with tempfile.TemporaryDirectory(prefix="nudge-bench-") as tmp:
        starts, server = cold_starts(cfg, Path(tmp))
        try:
            figures = {"cold_start_runs_s": starts, "cold_start_s": statistics.median(starts)}
            figures.update(grpc_phase(cfg, server))
        finally:
            server.close()
    hot, idle = in_process_adjust(cfg)
    figures["server_adjust_latency_s"] = timing.percentiles(hot)
    figures["server_adjust_after_idle_s"] = timing.percentiles(idle)
    # the service must serve without torch; the in-process phase just loaded everything Adjust needs
    figures["torch_imported"] = "torch" in sys.modules
    figures["wire"] = wire_encodings(cfg)
    e, a = figures["echo_latency_s"], figures["adjust_latency_s"]
    figures["adjust_echo_p50_ratio"] = a["p50"] / e["p50"]
    figures["adjust_echo_throughput_ratio"] = figures["adjust_throughput"] / figures["echo_throughput"]
    figures["server_adjust_us"] = figures["server_adjust_latency_s"]["p50"] * 1e6
    figures["verified_adjust_p50_ms"] = figures["verified_adjust_latency_s"]["p50"] * 1e3
    figures["sized_adjust_p50_ms"] = figures["sized_adjust_latency_s"]["p50"] * 1e3
    figures["checks"] = {k: verdict(figures[k], *TARGETS[k]) for k in TARGETS}
    figures["config"] = {f.name: str(getattr(cfg, f.name)) for f in fields(cfg)}
    figures["wall_s"] = time.monotonic() - t0
    figures["load_average_1min"] = [load_before, os.getloadavg()[0]]
    return figures


def verdict(value: float, op: str, bound: float) -> bool:
    return value <= bound if op == "<=" else value >= bound


# ---- report ----------------------------------------------------------------------------------------------

def table(f: dict, cfg: BenchConfig) -> str:
    def us(p: dict | None) -> str:
        if p is None:  # e.g. the server's call log is off or its format changed
            return "n/a"
        return f"{p['p50'] * 1e6:7.0f} / {p['p90'] * 1e6:7.0f} / {p['p99'] * 1e6:7.0f}"

    def check(key: str, shown: str) -> tuple[str, str, str, str]:
        op, bound = TARGETS[key]
        return (shown, f"{f[key]:.3g}", f"{op} {bound:g}", "PASS" if f["checks"][key] else "FAIL")

    rows = [
        ("Echo latency p50/p90/p99 (us)", us(f["echo_latency_s"]), "", ""),
        ("Adjust latency p50/p90/p99 (us)", us(f["adjust_latency_s"]), "", ""),
        check("adjust_echo_p50_ratio", "Adjust / Echo p50 (x)"),
        (f"Echo throughput, {cfg.in_flight} in flight (calls/s)", f"{f['echo_throughput']:.0f}", "", ""),
        (f"Adjust throughput, {cfg.in_flight} in flight (calls/s)", f"{f['adjust_throughput']:.0f}", "", ""),
        check("adjust_echo_throughput_ratio", "Adjust / Echo throughput (x)"),
        check("server_adjust_us", "server compute + (de)serialization per Adjust (us, p50)"),
        ("  same, each call after a 0.5 ms idle pause p50/p90/p99 (us)", us(f["server_adjust_after_idle_s"]), "", ""),
        ("  Adjust handler in the server, from its call log p50/p90/p99 (us)", us(f["adjust_handler_in_situ_s"]), "", ""),
        ("  Echo handler in the server, from its call log p50/p90/p99 (us)", us(f["echo_handler_in_situ_s"]), "", ""),
        check("verified_adjust_p50_ms", "verified Adjust p50 (ms)"),
        check("sized_adjust_p50_ms", "verified sized Adjust p50, closed loop (ms)"),
        ("  its loop: median iterations, asks met", f"{f['sized_adjust_iterations_median']:g}, "
         f"{100 * f['sized_adjust_met_rate']:.0f}%", "", ""),
        check("cold_start_s", f"cold start to SERVING (s, median of {cfg.starts})"),
        ("typed client Adjust p50/p90/p99 (us), for information", us(f["typed_client_adjust_latency_s"]), "", ""),
    ]
    w = max(len(r[0]) for r in rows)
    lines = [f"{'figure'.ljust(w)}  {'value':>27}  {'target':>8}  result", "-" * (w + 49)]
    lines += [f"{a.ljust(w)}  {b:>27}  {c:>8}  {d}" for a, b, c, d in rows]
    lines += ["", f"cold starts (s): {', '.join(f'{s:.3f}' for s in f['cold_start_runs_s'])}; throughput rounds "
              f"echo {', '.join(f'{r:.0f}' for r in f['echo_throughput_rounds'])}, adjust "
              f"{', '.join(f'{r:.0f}' for r in f['adjust_throughput_rounds'])} calls/s", "",
              "tensor wire encoding (medians)      bytes   encode us   decode us"]
    for key, v in f["wire"].items():
        lines.append(f"  {key:<32} {v['bytes']:>7}   {v['encode_s'] * 1e6:9.1f}   {v['decode_s'] * 1e6:9.1f}")
    speedups = ", ".join(f"{what} {wire_speedup(f['wire'], what):.1f}x" for what in ("trajectory", "64_trajectories"))
    lines.append(f"  raw `data` bytes are the default: same size, encode+decode faster by {speedups}")
    lines.append(f"  torch imported by the in-process service modules: {'YES' if f['torch_imported'] else 'no'}")
    lines += ["", f"{sum(f['checks'].values())}/{len(f['checks'])} targets met; {cfg.calls} calls per figure; "
              f"wall {f['wall_s']:.1f} s; 1-min load average {f['load_average_1min'][0]:.2f} before, "
              f"{f['load_average_1min'][1]:.2f} after, on {os.cpu_count()} CPUs"]
    return "\n".join(lines)


def wire_speedup(wire: dict, what: str) -> float:
    """(encode + decode time of `values`) / (that of `data`) for one shape."""
    cost = {enc: wire[f"{what}/{enc}"]["encode_s"] + wire[f"{what}/{enc}"]["decode_s"] for enc in ("data", "values")}
    return cost["values"] / cost["data"]


def parse_args(argv=None) -> BenchConfig:
    d = BenchConfig()
    ap = argparse.ArgumentParser(prog="bench.py", description=__doc__.split("\n\n")[0],
                                 epilog=__doc__.split("\n\n", 1)[1], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--artifacts", default=str(d.artifacts), help="exported models (default %(default)s)")
    ap.add_argument("--calls", type=int, default=d.calls, help="calls per figure (default %(default)s)")
    ap.add_argument("--in-flight", type=int, default=d.in_flight, help="calls outstanding (default %(default)s)")
    ap.add_argument("--rounds", type=int, default=d.rounds, help="throughput rounds (default %(default)s)")
    ap.add_argument("--starts", type=int, default=d.starts, help="timed server starts (default %(default)s)")
    ap.add_argument("--server-arg", action="append", default=[], dest="server_args", metavar="FLAG",
                    help="pass FLAG to `python -m service` (repeat it; e.g. --server-arg=--no-call-log)")
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    a = ap.parse_args(argv)
    a.server_args = tuple(a.server_args)
    try:
        return BenchConfig(**{f.name: getattr(a, f.name) for f in fields(BenchConfig)}).validate()
    except ValueError as e:
        ap.error(str(e))


def main(argv=None) -> int:
    cfg = parse_args(argv)
    figures = run(cfg)
    print(json.dumps(figures, indent=2) if cfg.json else table(figures, cfg))
    return 0


if __name__ == "__main__":
    sys.exit(main())
