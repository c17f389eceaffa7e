"""Where one Adjust's server-side time goes, stage by stage, in this process (prints figures; not a test).

    python -m service.stages                    # artifacts/, 20000 calls per stage
    python -m service.stages --artifacts DIR --calls 5000

Each stage is timed alone, call by call (medians, microseconds), then the whole path bytes -> request ->
servicer -> response -> bytes, as the server runs it minus gRPC's own transport. The network stages of the
real server are measured from another process by ``clients/bench.py``. Numbers from a busy machine are
inflated alike; compare them with each other.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from nudge.domains import get_domain
from nudge.v1 import nudge_pb2 as pb
from service import convert, models
from service.core import Core
from service.servicer import NudgeServicer
from service.verify import verify


@dataclass
class StagesConfig:
    artifacts: Path = Path("artifacts")
    # the exported models, one directory per domain
    calls: int = 20000
    # timed calls per stage (after 1000 untimed ones)
    feedback: str = "reach higher"
    # the reacher feedback of every Adjust

    def validate(self) -> "StagesConfig":
        if self.calls < 10:
            raise ValueError(f"calls is {self.calls}; expected at least 10")
        get_domain("reacher").parse(self.feedback)
        self.artifacts = Path(self.artifacts)
        return self


class Alive:
    """Stands in for the gRPC context: the servicer asks it whether the call is still wanted."""

    @staticmethod
    def is_active() -> bool:
        return True


def median_us(fn, calls: int) -> float:
    for _ in range(min(1000, calls)):
        fn()
    times = []
    for _ in range(calls):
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


def run(cfg: StagesConfig) -> dict[str, float]:
    served = models.load_all(cfg.artifacts)
    core = Core(served, verify=verify)
    servicer = NudgeServicer(4 << 20)
    servicer.ready(core)
    s = core.get("reacher")
    x = trajectory(s.domain)
    request = pb.AdjustRequest(trajectory=convert.to_tensor(x), feedback=cfg.feedback)
    wire = request.SerializeToString()
    point = s.model.trajectory_encoder(x[None])
    fb = s.feedback_of(cfg.feedback)
    adjusted = core.adjust("reacher", x, cfg.feedback)
    response = servicer.Adjust(request, Alive())
    n = cfg.calls
    figures = {
        "request bytes -> AdjustRequest": median_us(lambda: pb.AdjustRequest.FromString(wire), n),
        "Tensor -> array (convert.to_array)": median_us(lambda: convert.to_array(request.trajectory, "t", s.domain.layout.shape), n),
        "trajectory check (layout bounds, NaN)": median_us(lambda: s.trajectory(x), n),
        "feedback text -> label + vector (cached)": median_us(lambda: s.feedback_of(cfg.feedback), n),
        "E_tau graph (onnxruntime)": median_us(lambda: s.model.trajectory_encoder(x[None]), n),
        "D_tau graph (onnxruntime)": median_us(lambda: s.model.trajectory_decoder(point + fb.vector), n),
        "core.adjust (all of the above but parsing)": median_us(lambda: core.adjust("reacher", x, cfg.feedback), n),
        "AdjustResponse build": median_us(lambda: servicer.adjust_response(adjusted, False), n),
        "AdjustResponse -> bytes": median_us(response.SerializeToString, n),
        "servicer.Adjust (request object -> response object)": median_us(lambda: servicer.Adjust(request, Alive()), n),
        "whole path bytes -> bytes": median_us(
            lambda: servicer.Adjust(pb.AdjustRequest.FromString(wire), Alive()).SerializeToString(), n),
        "Echo bytes -> bytes, for reference": median_us(
            lambda: servicer.Echo(pb.EchoRequest.FromString(b""), Alive()).SerializeToString(), n),
        "verified core.adjust (MuJoCo tracking)": median_us(
            lambda: core.adjust("reacher", x, cfg.feedback, verify=True), max(10, n // 50)),
    }
    return figures


def main(argv=None) -> None:
    d = StagesConfig()
    p = argparse.ArgumentParser(prog="python -m service.stages", description=__doc__.splitlines()[0])
    p.add_argument("--artifacts", default=str(d.artifacts), help="exported models (default %(default)s)")
    p.add_argument("--calls", type=int, default=d.calls, help="timed calls per stage (default %(default)s)")
    p.add_argument("--feedback", default=d.feedback, help="reacher feedback (default %(default)r)")
    a = p.parse_args(argv)
    cfg = StagesConfig(Path(a.artifacts), a.calls, a.feedback).validate()
    load = os.getloadavg()[0]
    figures = run(cfg)
    width = max(map(len, figures))
    for name, us in figures.items():
        print(f"{name:<{width}}  {us:9.1f} us")
    print(f"medians of {cfg.calls} calls per stage; 1-min load average {load:.2f} before, "
          f"{os.getloadavg()[0]:.2f} after, on {os.cpu_count()} CPUs")


if __name__ == "__main__":
    main()
