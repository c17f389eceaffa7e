"""What a recording costs a call: verified Adjust p50 with recording off and on, side by side (prints
figures; not a test).

    python -m tools.bench_recording                       # artifacts/, 100 calls each
    python -m tools.bench_recording --calls 40 --json
    python -m tools.bench_recording --root ../main      # the same against another checkout's service

Starts its own server (``python -m service``, default flags, a temporary recordings directory) on a free
loopback port, then calls Adjust on the reacher's example with ``verify`` and with ``verify`` + ``record``,
interleaved call by call (``tools.timing.sequential``), after a warm-up that imports rerun and MuJoCo's
model in the server. A call without ``record`` never touches the recorder (``Engine._recording`` returns
before it): its p50 is the hot path's, whatever the recordings hold. A call with ``record`` writes its
file before it answers; the difference of the two p50s is what a recording adds, per kind of content
(the series, the arm from the MJCF, the axes) included.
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
from dataclasses import dataclass

import grpc

from clients.arrays import to_tensor
from clients.examples import example_trajectory
from nudge.v1 import nudge_pb2 as pb
from nudge.v1 import nudge_pb2_grpc
from tools import timing
from tools.server_process import ROOT, ServerProcess


@dataclass(frozen=True)
class BenchRecordingConfig:
    # the models the server serves
    artifacts: Path = ROOT / "artifacts"
    # verified Adjust calls of each kind (recording off, on), interleaved
    calls: int = 100
    # calls of each kind before timing (the first recording imports rerun and loads the MJCF)
    warmup: int = 5
    # feedback of every call
    feedback: str = "reach higher"
    # print JSON instead of the table
    json: bool = False
    # the checkout whose service runs (another one, such as the main branch's, for a baseline)
    root: Path = ROOT

    def validate(self) -> "BenchRecordingConfig":
        if self.calls < 1 or self.warmup < 0:
            raise ValueError(f"calls is {self.calls} and warmup {self.warmup}; expected calls >= 1, warmup >= 0")
        if not (Path(self.root) / "service" / "__main__.py").is_file():
            raise ValueError(f"root {self.root} holds no service/__main__.py; expected a checkout of this repository")
        if not (Path(self.artifacts) / "reacher" / "manifest.json").is_file():
            raise ValueError(f"{self.artifacts} holds no reacher model (reacher/manifest.json); train or pass "
                             "--artifacts")
        return self


def run(cfg: BenchRecordingConfig) -> dict:
    tensor = to_tensor(example_trajectory("reacher"))
    off = pb.AdjustRequest(domain="reacher", trajectory=tensor, feedback=cfg.feedback, verify=True)
    on = pb.AdjustRequest(domain="reacher", trajectory=tensor, feedback=cfg.feedback, verify=True, record=True)
    with ServerProcess(cfg.artifacts, root=cfg.root) as server, grpc.insecure_channel(server.target) as channel:
        stub = nudge_pb2_grpc.NudgeStub(channel)
        calls = {"recording_off": lambda: stub.Adjust(off, timeout=30),
                 "recording_on": lambda: stub.Adjust(on, timeout=30)}
        lat = timing.sequential(calls, cfg.calls, warmup=cfg.warmup)
        size = sum(f.stat().st_size for f in server.recordings.glob("*.rrd")) / max(
            1, len(list(server.recordings.glob("*.rrd"))))
    out = {name: timing.percentiles(samples) for name, samples in lat.items()}
    out["calls"] = cfg.calls
    out["mean_recording_bytes"] = int(size)
    out["added_p50_ms"] = (out["recording_on"]["p50"] - out["recording_off"]["p50"]) * 1e3
    return out


def table(f: dict) -> str:
    def row(name: str) -> str:
        p = f[name]
        return f"{name:15s} {p['p50'] * 1e3:8.2f} {p['p90'] * 1e3:8.2f} {p['p99'] * 1e3:8.2f}"

    return "\n".join([f"verified Adjust (reacher), {f['calls']} calls each, interleaved; ms",
                      f"{'':15s} {'p50':>8s} {'p90':>8s} {'p99':>8s}", row("recording_off"), row("recording_on"),
                      f"a recording adds {f['added_p50_ms']:.1f} ms at p50 ({f['mean_recording_bytes'] / 1e3:.0f} kB a file)"])


def parse_args(argv=None) -> BenchRecordingConfig:
    d = BenchRecordingConfig()
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--artifacts", type=Path, default=d.artifacts, help="the models to serve")
    p.add_argument("--calls", type=int, default=d.calls, help=f"calls of each kind (default {d.calls})")
    p.add_argument("--warmup", type=int, default=d.warmup, help=f"warm-up calls of each kind (default {d.warmup})")
    p.add_argument("--feedback", default=d.feedback, help=f"feedback of every call (default {d.feedback!r})")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--root", type=Path, default=d.root, help="the checkout whose service runs (default: this one)")
    a = p.parse_args(argv)
    return BenchRecordingConfig(a.artifacts, a.calls, a.warmup, a.feedback, a.json, a.root).validate()


def main(argv=None) -> int:
    cfg = parse_args(argv)
    figures = run(cfg)
    print(json.dumps(figures, indent=2) if cfg.json else table(figures))
    return 0


if __name__ == "__main__":
    sys.exit(main())
