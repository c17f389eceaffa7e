"""What correcting a failed first decoding costs a verified Adjust, in this process (prints figures; not a
test).

    python -m tools.bench_correction                       # artifacts/, three unseen families, 3 rounds
    python -m tools.bench_correction --families waypoint --rounds 5
    python -m tools.bench_correction --correction-seconds 0.05      # a correction's wall clock other than the service's

Every move pair of the evaluation-only families (training/data/reacher_unseen.py) is a verified unsized
Adjust of its first trajectory by its label's words. Each round makes every call once: the calls whose first
decoding passed (no loop), the calls that were corrected (nudge.realization.correct), and those same calls
again with ``open_loop`` (the first decoding alone, failing). Quoted are medians and the 90th percentile in
milliseconds, how many corrections passed, and the corrections found from the reconstruction's point (two
searches).
"""

from __future__ import annotations

import argparse
import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from service import models
from nudge.realization import CORRECTION_SECONDS
from service.engine import Engine, Limits
from service.verify import verify, verify_many

FAMILIES = ("waypoint", "resolved_rate", "near_extension")
"""Unseen families whose first decodings fail most often (docs/unseen.md)."""


@dataclass
class BenchCorrectionConfig:
    # the exported models, one directory per domain
    artifacts: Path = Path("artifacts")
    # unseen reacher families whose move pairs are the calls
    families: tuple[str, ...] = FAMILIES
    # rounds; each round makes every call once
    rounds: int = 3
    # groups drawn per family (nine reaches each)
    groups: int = 9
    # wall-clock seconds of a correction (the service's: nudge.realization.CORRECTION_SECONDS)
    correction_seconds: float = CORRECTION_SECONDS

    def validate(self) -> "BenchCorrectionConfig":
        from training.data.reacher_unseen import UNSEEN

        unknown = [f for f in self.families if f not in UNSEEN]
        if unknown:
            raise ValueError(f"families {unknown} are not unseen families; expected some of {sorted(UNSEEN)}")
        if self.rounds < 1 or self.groups < 1:
            raise ValueError(f"rounds is {self.rounds} and groups {self.groups}; expected at least 1 each")
        if not self.correction_seconds > 0:
            raise ValueError(f"correction_seconds is {self.correction_seconds}; expected > 0")
        self.artifacts = Path(self.artifacts)
        return self


def calls(s, cfg: BenchCorrectionConfig) -> list[tuple[np.ndarray, str]]:
    from training.data.reacher_unseen import unseen_pairs

    stay = s.domain.label_of_displacement(np.zeros(2))
    out = []
    for family in cfg.families:
        p = unseen_pairs(family, cfg.groups, 0)
        for k in range(len(p.first)):
            label = tuple(int(x) for x in p.labels[k])
            if label != stay:
                out.append((p.trajectories[p.first[k]], s.by_label[label].text))
    return out


def run(cfg: BenchCorrectionConfig) -> str:
    engine = Engine(models.load_all(cfg.artifacts), verify=verify, verify_many=verify_many,
                    limits=Limits(correction_seconds=cfg.correction_seconds))
    s = engine.served_for("reacher")
    todo = calls(s, cfg)
    for tau, text in todo[:20]:  # warm caches
        engine.adjust(s, tau, text, verify=True)
    passed, corrected, reprojected, first_only, met = [], [], [], [], 0
    for _ in range(cfg.rounds):
        for tau, text in todo:
            t = time.perf_counter()
            r = engine.adjust(s, tau, text, verify=True)
            seconds = time.perf_counter() - t
            if r.realization is None:
                passed.append(seconds)
                continue
            corrected.append(seconds)
            if r.realization.reprojected:  # searched twice: from the caller's point, then its reconstruction's
                reprojected.append(seconds)
            met += bool(r.verification.passed)
            t = time.perf_counter()
            engine.adjust(s, tau, text, verify=True, open_loop=True)
            first_only.append(time.perf_counter() - t)

    def row(name: str, v: list[float]) -> str:
        if not v:
            return f"| {name} | 0 | – | – |"
        return f"| {name} | {len(v)} | {1e3 * np.median(v):.2f} | {1e3 * np.percentile(v, 90):.2f} |"

    return "\n".join([
        f"{len(todo)} verified unsized Adjusts ({', '.join(cfg.families)}) x {cfg.rounds} rounds, "
        f"{s.model.manifest.model_version}, load {os.getloadavg()[0]:.2f}, correction wall clock "
        f"{1e3 * cfg.correction_seconds:g} ms; corrections that pass: "
        f"{met} of {len(corrected)}",
        "", "| calls | count | p50 ms | p90 ms |", "|---|---|---|---|",
        row("first decoding passed (no loop)", passed),
        row("first decoding failed, corrected", corrected),
        row("of those, found from the reconstruction's point (reprojected)", reprojected),
        row("the same calls, open loop (first decoding only)", first_only)])


def main(argv=None) -> int:
    c = BenchCorrectionConfig()
    ap = argparse.ArgumentParser(prog="python -m tools.bench_correction", description=__doc__.split("\n")[0])
    ap.add_argument("--artifacts", type=Path, default=c.artifacts, help=f"exported models (default {c.artifacts})")
    ap.add_argument("--families", nargs="+", default=list(c.families), help="unseen reacher families")
    ap.add_argument("--rounds", type=int, default=c.rounds, help=f"rounds (default {c.rounds})")
    ap.add_argument("--groups", type=int, default=c.groups, help=f"groups per family (default {c.groups})")
    ap.add_argument("--correction-seconds", type=float, default=c.correction_seconds,
                    help=f"a correction's wall clock (default {c.correction_seconds}, the service's)")
    args = ap.parse_args(argv)
    try:
        cfg = BenchCorrectionConfig(args.artifacts, tuple(args.families), args.rounds, args.groups,
                                    args.correction_seconds).validate()
    except ValueError as e:
        ap.error(str(e))
    print(run(cfg))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
