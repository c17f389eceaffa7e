"""The error predictor's Adjust features (``nudge.error_prediction.adjust_features``) of this checkout
against another checkout's, on the same inputs, calls interleaved (prints medians; not a test).

    python -m tools.bench_features --baseline-root /tmp/main      # e.g. `git archive <commit>` unpacked there
    python -m tools.bench_features --baseline-root /tmp/main --calls 20000 --artifacts artifacts

The inputs are one reacher Adjust as the server computes it (``tools.profile_stages.trajectory``, "reach
higher", the fused graph's outputs when the export has it). Both functions must give the same features;
the tool says so, or stops.
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np


@dataclass(frozen=True)
class Config:
    # another checkout holding nudge/error_prediction.py
    baseline_root: Path
    # the artifact directory the service reads
    artifacts: Path = Path("artifacts")
    # timed calls of each function
    calls: int = 20000

    def validate(self) -> "Config":
        if not (self.baseline_root / "nudge" / "error_prediction.py").is_file():
            raise ValueError(f"baseline_root {self.baseline_root} holds no nudge/error_prediction.py")
        if self.calls < 100:
            raise ValueError(f"calls is {self.calls}; expected at least 100")
        return self


def _baseline_module(root: Path):
    spec = importlib.util.spec_from_file_location("baseline_error_prediction", root / "nudge" / "error_prediction.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def run(cfg: Config) -> dict[str, float]:
    """Median µs per call: {"this": ..., "baseline": ...}."""
    cfg = cfg.validate()
    from nudge import error_prediction as this
    from nudge import familiarity as fam
    from service import models
    from service.engine import Engine
    from service.verify import verify
    from tools.profile_stages import trajectory

    s = Engine(models.load_all(cfg.artifacts), verify=verify).served_for("reacher")
    x = trajectory(s.domain)
    fb = s.feedback("reach higher")
    taus, vectors = x[None], fb.vector[None]
    before, adjusted, _ = s.adjusted(taus, vectors, "anchored", [fb.label], [fb.lam])
    decoded = s.model.trajectory_decoder(before + vectors)
    familiarity = fam.score(s.model.familiarity, taus, s.model.trajectory_decoder(before), before,
                            s.domain.consistency(taus))
    cycle = s.model.trajectory_encoder(np.asarray(adjusted, np.float32))
    args = (s.domain, s.model.familiarity, familiarity, taus, decoded, adjusted, cycle, before, before + vectors,
            [fb.label], [fb.lam])
    functions = {"this": this.adjust_features, "baseline": _baseline_module(cfg.baseline_root).adjust_features}
    if not np.array_equal(functions["this"](*args), functions["baseline"](*args)):
        raise SystemExit("the two checkouts compute different features on the same inputs")
    times = {k: [] for k in functions}
    order = list(functions)
    for i in range(cfg.calls):
        for k in order if i % 2 else order[::-1]:
            t0 = time.perf_counter()
            functions[k](*args)
            times[k].append(time.perf_counter() - t0)
    return {k: 1e6 * statistics.median(v) for k, v in times.items()}


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--baseline-root", type=Path, required=True)
    p.add_argument("--artifacts", type=Path, default=Config.artifacts)
    p.add_argument("--calls", type=int, default=Config.calls)
    a = p.parse_args(argv)
    r = run(Config(a.baseline_root, a.artifacts, a.calls))
    print(f"adjust_features, median of {a.calls} interleaved calls: this {r['this']:.1f} us, "
          f"baseline {r['baseline']:.1f} us ({r['baseline'] / r['this']:.2f}x); the same features")


if __name__ == "__main__":
    main()
