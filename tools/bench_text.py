"""Speed and cost of the free-text reader (prints figures against the reader's targets).

    python tools/bench_text.py                     # over artifacts/ (needs artifacts/text: python -m training text)
    python tools/bench_text.py --starts 5 --json

1. cold start: seconds from spawning ``python -m service`` to health SERVING with the encoder loaded, and
   beside it (interleaved, same machine, same moment) without it: a copy of the artifacts lacking text/;
   medians of --starts starts each, and the median of the per-pair ratios.
2. new-text parse: the service's own reading (``Served.feedback`` with its cache cleared before each
   text) of every evaluation phrasing, p50 / p90 by path (grammar, rules, encoder); the target is judged
   on the phrasings the encoder read (the slow path), the all-paths figure is shown beside it.
3. cached parse: the same call for a text already read.
4. memory: the RSS a process gains by loading the encoder and reading one phrase.
5. the serving install holds no torch: the serve extra's requirements name neither torch nor
   transformers, and a server process that has loaded the encoder has imported neither.
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np

from tools.server_process import ServerProcess

TARGETS = {"cold_start_s": ("<=", 1.5), "new_parse_p50_ms": ("<=", 5.0), "cached_parse_p50_us": ("<=", 50.0)}
FORBIDDEN = ("torch", "transformers", "sentence_transformers")


@dataclass
class BenchTextConfig:
    # exported models with text/ beside the domains
    artifacts: Path = Path("artifacts")
    # server starts timed per variant (with and without the encoder)
    starts: int = 3
    # times each cached text is read for the cached figure
    cached_calls: int = 2000
    # print the figures as JSON instead of the table
    json: bool = False

    def validate(self) -> "BenchTextConfig":
        self.artifacts = Path(self.artifacts)
        if not (self.artifacts / "text" / "text_manifest.json").is_file():
            raise ValueError(f"artifacts is {str(self.artifacts)!r}, which has no text/text_manifest.json; run "
                             "`python -m training text` first")
        if not 1 <= self.starts <= 20 or not 10 <= self.cached_calls <= 1_000_000:
            raise ValueError(f"starts is {self.starts} (1..20), cached_calls {self.cached_calls} (10..1e6)")
        return self


def cold_starts(cfg: BenchTextConfig, tmp: Path) -> dict:
    without = tmp / "without_text"
    without.mkdir()
    for d in cfg.artifacts.iterdir():
        if d.is_dir() and d.name != "text" and (d / "manifest.json").is_file():
            shutil.copytree(d, without / d.name)
    runs = {"with": [], "without": []}
    for i in range(cfg.starts):
        for name in (("with", "without") if i % 2 == 0 else ("without", "with")):
            server = ServerProcess(cfg.artifacts if name == "with" else without, tmp / f"rec_{name}_{i}")
            try:
                runs[name].append(server.start())  # start() times the cold start (`with` would start it first)
            finally:
                server.close()
    ratios = [a / b for a, b in zip(runs["with"], runs["without"])]
    return {"cold_start_s": statistics.median(runs["with"]),
            "cold_start_without_text_s": statistics.median(runs["without"]),
            "cold_start_ratio": statistics.median(ratios), "cold_start_runs_s": runs}


def parse_times(cfg: BenchTextConfig) -> dict:
    from nudge.text.encoder import load_optional
    from service.engine import Served
    from service.models import load_all, session_options
    from training.text import phrasings

    encoder = load_optional(cfg.artifacts, session_options())
    served = {name: Served(m, encoder) for name, m in load_all(cfg.artifacts).items()}
    by_path: dict[str, list[float]] = {}
    clock = time.perf_counter
    for domain, s in served.items():  # one untimed pass: onnxruntime's first runs allocate
        for p in phrasings.load(domain)[:40]:
            try:
                s.feedback(p.text)
            except Exception:
                pass
    for domain, s in served.items():
        for p in phrasings.load(domain):
            s.feedback.cache_clear()
            t0 = clock()
            try:
                fb = s.feedback(p.text)
                path = fb.reading.path
            except Exception:  # refused texts cost a reading too
                path = "refused"
            by_path.setdefault(path, []).append(clock() - t0)
    everything = np.concatenate([np.asarray(v) for v in by_path.values()])
    s = served["reacher"]
    text = "could you lift it a little"
    s.feedback(text)
    cached = np.empty(cfg.cached_calls)
    for i in range(cfg.cached_calls):
        t0 = clock()
        s.feedback(text)
        cached[i] = clock() - t0
    encoded = np.asarray(by_path.get("encoder", [np.nan]))
    return {"new_parse_p50_ms": float(np.median(encoded)) * 1e3,
            "new_parse_all_p50_ms": float(np.median(everything)) * 1e3,
            "new_parse_all_p90_ms": float(np.percentile(everything, 90)) * 1e3,
            "by_path_ms": {k: {"n": len(v), "p50": float(np.median(v)) * 1e3, "p90": float(np.percentile(v, 90)) * 1e3}
                           for k, v in sorted(by_path.items())},
            "cached_parse_p50_us": float(np.median(cached)) * 1e6}


MEMORY_PROBE = """
import json, sys
def rss():
    for line in open('/proc/self/status'):
        if line.startswith('VmRSS:'):
            return int(line.split()[1]) / 1024
import service.engine, service.models  # the server's own imports, loaded before the first figure
before = rss()
from nudge.text.encoder import load_optional
enc = load_optional(sys.argv[1], service.models.session_options())
enc.read('lift it a little')
after = rss()
forbidden = [m for m in %r if m in sys.modules]
json.dump({'rss_before_mb': before, 'rss_after_mb': after, 'forbidden': forbidden}, sys.stdout)
"""


def memory_and_imports(cfg: BenchTextConfig) -> dict:
    r = subprocess.run([sys.executable, "-c", MEMORY_PROBE % (FORBIDDEN,), str(cfg.artifacts)], capture_output=True,
                       text=True, timeout=120, cwd=Path(__file__).resolve().parents[1])
    if r.returncode:
        raise RuntimeError(f"memory probe failed: {r.stderr[-400:]}")
    m = json.loads(r.stdout)
    from importlib.metadata import requires
    serve = [q for q in (requires("nudge") or []) if 'extra == "serve"' in q]
    named = sorted({q.split(";")[0].split("=")[0].split(">")[0].strip() for q in serve} & {"torch", "transformers",
                                                                                          "sentence-transformers"})
    return {"rss_increase_mb": m["rss_after_mb"] - m["rss_before_mb"], "rss_after_mb": m["rss_after_mb"],
            "imported_in_serving": m["forbidden"], "serve_extra_names": named,
            "encoder_bytes": (cfg.artifacts / "text" / "sentence_encoder.onnx").stat().st_size}


def run(cfg: BenchTextConfig) -> dict:
    with tempfile.TemporaryDirectory(prefix="nudge-bench-text-") as tmp:
        figures = cold_starts(cfg, Path(tmp))
    figures.update(parse_times(cfg))
    figures.update(memory_and_imports(cfg))
    figures["checks"] = {k: _ok(figures[k], *TARGETS[k]) for k in TARGETS}
    figures["checks"]["no_torch_in_serving"] = not figures["imported_in_serving"] and not figures["serve_extra_names"]
    return figures


def _ok(value: float, op: str, bound: float) -> bool:
    return value <= bound if op == "<=" else value >= bound


def table(f: dict) -> str:
    c = f["checks"]

    def v(ok: bool) -> str:
        return "PASS" if ok else "FAIL"

    lines = ["figure | measured | target | verdict", "--- | --- | --- | ---",
             f"cold start to SERVING with the encoder (s, median) | {f['cold_start_s']:.3f} | <= 1.5 | "
             f"{v(c['cold_start_s'])}",
             "  without the encoder (s, median; ratio with/without, median of pairs) | "
             f"{f['cold_start_without_text_s']:.3f} "
             f"(x{f['cold_start_ratio']:.2f}) | | ",
             f"new text parse p50 (ms, phrasings read by the encoder) | {f['new_parse_p50_ms']:.3f} | <= 5 | "
             f"{v(c['new_parse_p50_ms'])}",
             f"  every evaluation phrasing, any path (ms, p50 / p90) | {f['new_parse_all_p50_ms']:.3f} / "
             f"{f['new_parse_all_p90_ms']:.3f} | | ",
             f"cached parse p50 (us) | {f['cached_parse_p50_us']:.2f} | <= 50 | {v(c['cached_parse_p50_us'])}",
             f"RSS increase from loading the encoder (MB) | {f['rss_increase_mb']:.1f} | stated | ",
             f"encoder file (MB) | {f['encoder_bytes'] / 1e6:.1f} | | ",
             f"torch/transformers in serving | imported {f['imported_in_serving'] or 'none'}, serve extra names "
             f"{f['serve_extra_names'] or 'none'} | none | {v(c['no_torch_in_serving'])}"]
    lines += ["", "new text parse by path (ms): " + ", ".join(
        f"{k} p50 {x['p50']:.3f} / p90 {x['p90']:.3f} (n={x['n']})" for k, x in f["by_path_ms"].items())]
    return "\n".join(lines)


def parse_args(argv=None) -> BenchTextConfig:
    d = BenchTextConfig()
    p = argparse.ArgumentParser(prog="tools/bench_text.py", description=__doc__.split("\n")[0])
    p.add_argument("--artifacts", default=str(d.artifacts))
    p.add_argument("--starts", type=int, default=d.starts)
    p.add_argument("--cached-calls", type=int, default=d.cached_calls)
    p.add_argument("--json", action="store_true", help="print the figures as JSON")
    a = p.parse_args(argv)
    try:
        return BenchTextConfig(Path(a.artifacts), a.starts, a.cached_calls, a.json).validate()
    except ValueError as e:
        p.error(str(e))


def main(argv=None) -> int:
    cfg = parse_args(argv)
    f = run(cfg)
    print(json.dumps(f, indent=2) if cfg.json else table(f))
    return 0


if __name__ == "__main__":
    sys.exit(main())
