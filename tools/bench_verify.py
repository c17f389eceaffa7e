"""Verification speed in this process: one reacher trajectory tracked by MuJoCo and by the C loop, and one
verified Adjust, side by side (prints figures; not a test).

    python -m tools.bench_verify                      # artifacts/, 400 rounds
    python -m tools.bench_verify --artifacts DIR --rounds 50

The trajectory is the model's Adjust of the reacher example (what a verified Adjust executes). Every call
is timed once a round, interleaved (:func:`tools.timing.sequential`); quoted are the medians in
microseconds and the median over rounds of each ratio. "MuJoCo" rows run with the pooled tracker's C loop
switched off: ``nudge.domains.reacher.sim.track`` as before the loop existed. First, the agreement: the largest
difference between the C loop and ``track`` over the decoded trajectories of every reacher feedback and
the test set of tools/reacher_trajectories.py, and how many of them went to MuJoCo.
"""

from __future__ import annotations

import argparse
import itertools
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from clients.examples import example_trajectory
from nudge.domains import REACHER
from nudge.domains.reacher import sim as rs
from nudge.domains.reacher import single
from nudge.domains.reacher.single import SingleTracker
from service import models
from service.engine import Engine
from service.verify import verify
from tools import timing
from tools.reacher_trajectories import desired_set


@dataclass
class BenchVerifyConfig:
    # the exported models, one directory per domain (they decode the trajectories that are tracked)
    artifacts: Path = Path("artifacts")
    # timed rounds; each round times every call once
    rounds: int = 400
    # the reacher feedback of every timed Adjust
    feedback: str = "reach higher"

    def validate(self) -> "BenchVerifyConfig":
        if self.rounds < 10:
            raise ValueError(f"rounds is {self.rounds}; expected at least 10")
        REACHER.parse(self.feedback)
        self.artifacts = Path(self.artifacts)
        return self


def pooled_tracker_compiled(compiled: bool) -> None:
    """Switch the C loop of the trackers Reacher.execute borrows on or off (one at least is pooled; more
    where threads executed at once before, as in the test suite)."""
    with single.pooled_tracker():
        pass
    with single._pool_lock:
        for tracker in single._pool:
            tracker.compiled = compiled


def agreement(trajectories: np.ndarray) -> dict[str, float]:
    """Largest |C loop - track| of each output over ``trajectories``, and how many went to MuJoCo."""
    tracker, sim = SingleTracker(), rs.ReacherSim()
    worst = dict(states=0.0, actions=0.0, rmse=0.0, final_fingertip=0.0, to_mujoco=0)
    for x in trajectories:
        got = tracker.track_compiled(x)
        if got is None:
            worst["to_mujoco"] += 1
            continue
        ref = rs.track(sim, x)
        for key in ("states", "actions", "rmse", "final_fingertip"):
            worst[key] = max(worst[key], float(np.abs(np.asarray(getattr(got, key)) - getattr(ref, key)).max()))
    return worst


def run(cfg: BenchVerifyConfig) -> tuple[dict[str, float], dict[str, float], dict[str, float]]:
    """-> (agreement, median µs per call, median ratio per round)."""
    if not SingleTracker().compiled:
        raise SystemExit("the C loop is not built (no C compiler at install?): nothing to compare")
    engine = Engine(models.load_all(cfg.artifacts), verify=verify)
    s = engine.served_for("reacher")
    x = example_trajectory("reacher")
    texts = [s.domain.render(label) for label in itertools.product(*(range(len(g.words)) for g in s.domain.vocab.groups))]
    decoded = np.stack([engine.adjust(s, x, text).trajectory for text in texts])
    agree = agreement(np.concatenate([decoded, desired_set(64)]))
    adjusted = engine.adjust(s, x, cfg.feedback)
    label = adjusted.feedback.label
    tracker, sim = SingleTracker(), rs.ReacherSim()

    def with_c_loop(compiled: bool, fn):
        def call():
            pooled_tracker_compiled(compiled)
            return fn()
        return call

    def verified():
        return verify(s.domain, x, adjusted.trajectory, label)

    def verified_adjust():
        return engine.adjust(s, x, cfg.feedback, verify=True)

    calls = {
        "track (MuJoCo)": lambda: rs.track(sim, adjusted.trajectory),
        "SingleTracker.track (C loop)": lambda: tracker.track(adjusted.trajectory),
        "service.verify.verify, MuJoCo": with_c_loop(False, verified),
        "service.verify.verify, C loop": with_c_loop(True, verified),
        "verified engine.adjust, MuJoCo": with_c_loop(False, verified_adjust),
        "verified engine.adjust, C loop": with_c_loop(True, verified_adjust),
    }
    t = timing.sequential(calls, cfg.rounds, warmup=min(50, cfg.rounds))
    pooled_tracker_compiled(True)
    medians = {name: float(np.median(v)) * 1e6 for name, v in t.items()}
    ratios = {
        "track / C loop": float(np.median(t["track (MuJoCo)"] / t["SingleTracker.track (C loop)"])),
        "verify MuJoCo / verify C loop": float(np.median(t["service.verify.verify, MuJoCo"]
                                                         / t["service.verify.verify, C loop"])),
        "verified Adjust MuJoCo / C loop": float(np.median(t["verified engine.adjust, MuJoCo"]
                                                           / t["verified engine.adjust, C loop"])),
    }
    return agree, medians, ratios


def main(argv=None) -> None:
    d = BenchVerifyConfig()
    p = argparse.ArgumentParser(prog="python -m tools.bench_verify", description=__doc__.splitlines()[0])
    p.add_argument("--artifacts", default=str(d.artifacts), help="exported models (default %(default)s)")
    p.add_argument("--rounds", type=int, default=d.rounds, help="timed rounds (default %(default)s)")
    p.add_argument("--feedback", default=d.feedback, help="reacher feedback (default %(default)r)")
    a = p.parse_args(argv)
    cfg = BenchVerifyConfig(Path(a.artifacts), a.rounds, a.feedback).validate()
    load = os.getloadavg()[0]
    agree, medians, ratios = run(cfg)
    print("agreement, C loop vs track (largest |difference|): " + ", ".join(
        f"{k} {v:.1e}" for k, v in agree.items() if k != "to_mujoco") + f"; {agree['to_mujoco']} went to MuJoCo")
    width = max(map(len, [*medians, *ratios]))
    for name, us in medians.items():
        print(f"{name:<{width}}  {us:9.1f} us")
    for name, r in ratios.items():
        print(f"{name:<{width}}  {r:9.1f} x")
    print(f"medians of {cfg.rounds} interleaved rounds; 1-min load average {load:.2f} before, "
          f"{os.getloadavg()[0]:.2f} after, on {os.cpu_count()} CPUs")


if __name__ == "__main__":
    main()
