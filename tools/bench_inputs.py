"""What bringing a caller's own trajectory into the model's layout costs a call (nudge.inputs.prepare, what
the server runs for a request with an ``input_layout``), in process, no server.

    python tools/bench_inputs.py            # p50 per case, microseconds
    python tools/bench_inputs.py --json

Cases: the reacher example at 100 Hz (101 states -> 51, Hermite), the same already in the model's layout
(51 states at 0.02 s: only the checks), a batch of 64 such 100 Hz trajectories, and a nav2d walk of 40
states in cells (held at its end).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from dataclasses import dataclass
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np


@dataclass(frozen=True)
class BenchConfig:
    """How many times each case runs."""

    # timed repetitions per case (the p50 of them is reported)
    repeats: int = 200

    def validate(self) -> "BenchConfig":
        if self.repeats < 1:
            raise ValueError(f"repeats is {self.repeats}; expected at least 1")
        return self


def cases():
    """{name: (domain, trajectory, InputLayout)}"""
    from clients.examples import example_trajectory
    from nudge.domains import NAV2D, REACHER
    from nudge.inputs import InputLayout
    from nudge.resampling import hermite

    x = example_trajectory("reacher").astype(np.float64)
    fine = hermite(x, 0.02, np.arange(101) * 0.01, REACHER.layout)
    walk = np.array([[3 + min(k, 20), 4] for k in range(40)], np.float64)
    return {
        "reacher 101 states at 0.01 s": (REACHER, fine, InputLayout(dt=0.01)),
        "reacher 51 states at 0.02 s (the model's)": (REACHER, x, InputLayout()),
        "reacher batch of 64 at 0.01 s": (REACHER, np.stack([fine] * 64), InputLayout(dt=0.01)),
        "nav2d 40 states in cells": (NAV2D, walk, InputLayout(unit="cells")),
    }


def run(cfg: BenchConfig) -> dict[str, float]:
    """{case: p50 microseconds}"""
    from nudge.inputs import prepare

    out = {}
    for name, (domain, x, layout) in cases().items():
        prepare(domain, x, layout)  # warm
        times = []
        for _ in range(cfg.repeats):
            t0 = time.perf_counter()
            prepare(domain, x, layout)
            times.append(time.perf_counter() - t0)
        out[name] = statistics.median(times) * 1e6
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=BenchConfig().repeats)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    try:
        cfg = BenchConfig(args.repeats).validate()
    except ValueError as e:
        ap.error(str(e))
    result = run(cfg)
    print(json.dumps(result) if args.json else "\n".join(f"{k:45s} p50 {v:8.0f} µs" for k, v in result.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
