"""Where one Adjust's server-side time goes, stage by stage, in this process (prints figures; not a test).

    python -m tools.profile_stages                    # artifacts/, 20000 calls per stage
    python -m tools.profile_stages --artifacts DIR --calls 5000

Each stage is timed alone, call by call (medians, microseconds), then the whole path bytes -> request ->
servicer -> response -> bytes, as the server runs it minus gRPC's own transport, and the whole path after a
cache sweep. Every stage gets two columns: called back to back, and after a 2 ms idle gap before each call
(what a server's call meets between calls; on this project's 2-vCPU VM each numpy or onnxruntime call
costs 10-20x its back-to-back time there). The network stages of the real server are measured from
another process by ``tools/bench_scale.py``. Numbers from a busy machine are inflated alike; compare them
with each other.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from nudge import wire
from nudge.anchoring import anchor
from nudge.domains import get_domain
from nudge.v1 import nudge_pb2 as pb
from service import models
from service.engine import Engine
from service.ops.memory import MMAP_THRESHOLD_BYTES, fix_malloc_thresholds
from service.transport import messages
from service.transport.servicer import NudgeServicer
from service.verify import verify
from tools.timing import InProcessContext, in_process_adjust


@dataclass
class StagesConfig:
    # the exported models, one directory per domain
    artifacts: Path = Path("artifacts")
    # timed calls per stage (after 1000 untimed ones)
    calls: int = 20000
    # the reacher feedback of every Adjust
    feedback: str = "reach higher"
    # glibc's mmap threshold, fixed as the server fixes it at start (service.ops.memory); 0 = glibc's default
    mmap_threshold: int = MMAP_THRESHOLD_BYTES

    def validate(self) -> "StagesConfig":
        if self.calls < 10:
            raise ValueError(f"calls is {self.calls}; expected at least 10")
        if self.mmap_threshold < 0:
            raise ValueError(f"mmap_threshold is {self.mmap_threshold}; expected bytes >= 0 (0: glibc's default)")
        get_domain("reacher").parse(self.feedback)
        self.artifacts = Path(self.artifacts)
        return self


BATCH = 64
"""Trajectories in the batched stages (the server's default --max-batch)."""
IDLE_S = 0.002
"""The idle gap before each call of the "after an idle gap" figure (a server waits for its next call)."""
SWEEP_BYTES = 32 << 20
"""Memory read before each call of the "after a cache sweep" figure: more than this machine's caches, as
gRPC's own work and the client's evict between two calls of a real server."""


def median_us(fn, calls: int, before=None) -> float:
    """Median µs of ``fn``; ``before`` (untimed) runs ahead of each timed call."""
    for _ in range(min(1000, calls)):
        fn()
    times = []
    for _ in range(calls):
        if before is not None:
            before()
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e6


def trajectory(domain) -> np.ndarray:
    """An in-range trajectory of the domain's layout (the values do not change the timing)."""
    fields = domain.layout.fields
    rng = np.random.default_rng(0)
    lo = np.array([max(f.low, -1.0) for f in fields], np.float32)
    hi = np.array([min(f.high, 1.0) for f in fields], np.float32)
    return (lo + (hi - lo) * rng.random(domain.layout.shape)).astype(np.float32)


def run(cfg: StagesConfig) -> dict[str, tuple[float, float]]:
    """Stage -> (median µs called back to back, median µs after an idle gap of IDLE_S)."""
    served = models.load_all(cfg.artifacts)
    engine = Engine(served, verify=verify)
    servicer = NudgeServicer(4 << 20)
    servicer.ready(engine)
    s = engine.served_for("reacher")
    x = trajectory(s.domain)
    request = pb.AdjustRequest(trajectory=wire.to_tensor(x), feedback=cfg.feedback)
    wire_bytes = request.SerializeToString()
    point = s.model.trajectory_encoder(x[None])
    recon = s.model.trajectory_decoder(np.concatenate([point, point + s.feedback(cfg.feedback).vector]))
    fb = s.feedback(cfg.feedback)
    adjusted = engine.adjust(s, x, cfg.feedback)
    ctx = InProcessContext()
    response = servicer.Adjust(request, ctx)
    n = cfg.calls
    batch = np.repeat(x[None], BATCH, 0)
    batch_results = engine.adjust_batch(s, batch, [cfg.feedback])
    sweep = (lambda junk: lambda: junk.sum())(np.ones(SWEEP_BYTES // 8))
    # name -> (function, timed calls, untimed work before each call)
    stages = {
        "request bytes -> AdjustRequest": (lambda: pb.AdjustRequest.FromString(wire_bytes), n, None),
        "Tensor -> array (nudge.wire.to_array)": (
            lambda: wire.to_array(request.trajectory, "t", s.domain.layout.shape), n, None),
        "trajectory check (layout bounds, NaN)": (lambda: s.trajectory(x), n, None),
        "feedback text -> label + vector (cached)": (lambda: s.feedback(cfg.feedback), n, None),
        "anchoring (nudge.anchoring.anchor)": (
            lambda: anchor(s.domain.layout, x, recon[0], recon[1:]), n, None),
        "E_tau graph (onnxruntime)": (lambda: s.model.trajectory_encoder(x[None]), n, None),
        "D_tau graph (onnxruntime)": (lambda: s.model.trajectory_decoder(point + fb.vector), n, None),
        **({"fused Adjust graph, one run (onnxruntime)": (
            lambda: s.model.adjust(x[None], fb.vector[None], "anchored"), n, None),
            f"fused Adjust graph, {BATCH} trajectories": (
            lambda: s.model.adjust(batch, np.repeat(fb.vector[None], BATCH, 0), "anchored"), max(10, n // 50), None)}
           if s.model.adjust is not None else {}),
        "engine.adjust (all of the above but parsing)": (lambda: engine.adjust(s, x, cfg.feedback), n, None),
        "AdjustResponse build": (lambda: messages.adjust_response(adjusted, False), n, None),
        "AdjustResponse -> bytes": (response.SerializeToString, n, None),
        "servicer.Adjust (request object -> response object)": (lambda: servicer.Adjust(request, ctx), n, None),
        "whole path bytes -> bytes": (in_process_adjust(servicer, request), n, None),
        # the same path after other work evicted the caches (gRPC's own, the client's)
        f"whole path, after a {SWEEP_BYTES >> 20} MB cache sweep": (
            in_process_adjust(servicer, request), max(10, n // 20), sweep),
        "Echo bytes -> bytes, for reference": (
            lambda: servicer.Echo(pb.EchoRequest.FromString(b""), ctx).SerializeToString(), n, None),
        f"engine.adjust_batch, {BATCH} trajectories": (
            lambda: engine.adjust_batch(s, batch, [cfg.feedback]), max(10, n // 50), None),
        f"AdjustResponse build, {BATCH} items": (
            lambda: messages.batch(pb.AdjustResponse(), batch_results, messages.adjust_response, False),
            max(10, n // 50), None),
        "verification alone (track + judge, service.verify)": (
            lambda: verify(s.domain, x, adjusted.trajectory, adjusted.feedback.label), max(10, n // 50), None),
        "verified engine.adjust (reacher tracking)": (
            lambda: engine.adjust(s, x, cfg.feedback, verify=True), max(10, n // 50), None),
    }
    figures = {}
    for name, (fn, calls, before) in stages.items():
        # what a server's call meets between two calls: the CPU idled (a 2 ms sleep before each call)
        idle = (lambda b: lambda: (b(), time.sleep(IDLE_S)))(before) if before else (lambda: time.sleep(IDLE_S))
        figures[name] = (median_us(fn, calls, before), median_us(fn, max(10, calls // 20), idle))
    return figures


def main(argv=None) -> None:
    d = StagesConfig()
    p = argparse.ArgumentParser(prog="python -m tools.profile_stages", description=__doc__.splitlines()[0])
    p.add_argument("--artifacts", default=str(d.artifacts), help="exported models (default %(default)s)")
    p.add_argument("--calls", type=int, default=d.calls, help="timed calls per stage (default %(default)s)")
    p.add_argument("--feedback", default=d.feedback, help="reacher feedback (default %(default)r)")
    p.add_argument("--mmap-threshold", type=int, default=d.mmap_threshold,
                   help="glibc's fixed mmap threshold in bytes, as the server sets it (default %(default)s; "
                        "0: glibc's own moving threshold)")
    a = p.parse_args(argv)
    cfg = StagesConfig(Path(a.artifacts), a.calls, a.feedback, a.mmap_threshold).validate()
    if cfg.mmap_threshold:
        fix_malloc_thresholds(cfg.mmap_threshold)
    load = os.getloadavg()[0]
    figures = run(cfg)
    width = max(map(len, figures))
    print(f"{'stage':<{width}}  {'back to back':>12}  {f'after {IDLE_S * 1e3:g} ms idle':>16}")
    for name, (hot, idle) in figures.items():
        print(f"{name:<{width}}  {hot:9.1f} us  {idle:13.1f} us")
    print(f"medians of {cfg.calls} calls per stage; mmap threshold {cfg.mmap_threshold or 'glibc default'}; "
          f"1-min load average {load:.2f} before, "
          f"{os.getloadavg()[0]:.2f} after, on {os.cpu_count()} CPUs")


if __name__ == "__main__":
    main()
