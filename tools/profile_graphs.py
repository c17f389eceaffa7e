"""Where each exported graph's time goes, node by node, as the server's sessions run it (prints; not a test).

    python -m tools.profile_graphs                          # artifacts/reacher, batch 64
    python -m tools.profile_graphs --domain nav2d --batch 1
    python -m tools.profile_graphs --artifacts /tmp/old     # another export, to compare

Runs every graph of the domain ``--runs`` times on a random input of ``--batch`` items with onnxruntime's
profiler on (the server's own session options, ``service.models.session_options``), then prints each
node's median kernel time in microseconds, slowest first, and their sum. The profiler adds its own cost per
node: compare nodes and exports with each other, and time whole calls with ``tools/profile_stages.py``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import onnxruntime as ort

from nudge import manifest as mf
from service.models import session_options


@dataclass
class GraphsConfig:
    # the exported models, one directory per domain
    artifacts: Path = Path("artifacts")
    # which domain's graphs
    domain: str = "reacher"
    # items in each input batch (the decoder gets 2x: Adjust decodes z and z + v together)
    batch: int = 64
    # profiled runs per graph (after 20 unprofiled ones)
    runs: int = 200

    def validate(self) -> "GraphsConfig":
        self.artifacts = Path(self.artifacts)
        if not (self.artifacts / self.domain / mf.MANIFEST).is_file():
            raise ValueError(f"{self.artifacts / self.domain} holds no {mf.MANIFEST}; expected an export")
        if self.batch < 1 or self.runs < 1:
            raise ValueError(f"batch is {self.batch} and runs {self.runs}; expected both >= 1")
        return self


def profile(path: Path, name: str, x: np.ndarray, runs: int) -> dict[str, float]:
    """Node name (op: node) -> median kernel µs over ``runs`` runs of ``x``."""
    so = session_options()
    with tempfile.TemporaryDirectory(prefix="nudge-graphs-") as tmp:
        so.enable_profiling = True
        so.profile_file_prefix = str(Path(tmp) / "profile")
        session = ort.InferenceSession(str(path), so, providers=["CPUExecutionProvider"])
        for _ in range(runs):
            session.run(None, {name: x})
        events = json.loads(Path(session.end_profiling()).read_text())
    times: dict[str, list[float]] = defaultdict(list)
    for e in events:
        if e.get("cat") == "Node" and e["name"].endswith("_kernel_time"):
            times[f"{e['args']['op_name']}: {e['name'].removesuffix('_kernel_time')}"].append(e["dur"])
    return {k: statistics.median(v) for k, v in times.items()}


def run(cfg: GraphsConfig) -> dict[str, dict[str, float]]:
    directory = cfg.artifacts / cfg.domain
    m = mf.load(directory)
    rng = np.random.default_rng(0)
    out = {}
    for graph, spec in m.graphs.items():
        (inp,) = spec.inputs
        batch = 2 * cfg.batch if graph == mf.TRAJECTORY_DECODER else cfg.batch
        shape = tuple(batch if d == mf.BATCH else d for d in inp.shape)
        x = (0.1 * rng.standard_normal(shape)).astype(np.float32)
        out[graph] = profile(directory / spec.file, inp.name, x, cfg.runs)
    return out


def main(argv=None) -> None:
    d = GraphsConfig()
    p = argparse.ArgumentParser(prog="python -m tools.profile_graphs", description=__doc__.splitlines()[0])
    p.add_argument("--artifacts", default=str(d.artifacts), help="exported models (default %(default)s)")
    p.add_argument("--domain", default=d.domain, help="domain (default %(default)s)")
    p.add_argument("--batch", type=int, default=d.batch, help="items per input (default %(default)s)")
    p.add_argument("--runs", type=int, default=d.runs, help="profiled runs per graph (default %(default)s)")
    a = p.parse_args(argv)
    cfg = GraphsConfig(Path(a.artifacts), a.domain, a.batch, a.runs).validate()
    for graph, nodes in run(cfg).items():
        print(f"{graph} ({cfg.domain}, batch {cfg.batch}{' x2' if graph == mf.TRAJECTORY_DECODER else ''})")
        for node, us in sorted(nodes.items(), key=lambda kv: -kv[1]):
            print(f"  {us:7.1f} us  {node}")
        print(f"  {sum(nodes.values()):7.1f} us  sum of {len(nodes)} nodes")


if __name__ == "__main__":
    main()
