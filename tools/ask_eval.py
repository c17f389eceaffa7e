"""Structured asks end to end: how agent-style feedback is read, what its verified Adjust does, and how
often a sized ask is realized within tolerance (prints a table; ``--docs`` writes docs/asks.md and .json).

    python -m tools.ask_eval                               # artifacts/ (with artifacts/text), held-out rows
    python -m tools.ask_eval --split tune --starts 4
    python -m tools.ask_eval --docs docs

Everything goes through the service's own core in process (``service.engine.Engine`` over the exported
models and ``artifacts/text``), as a call would. The rows are ``training/data/phrasings/asks_<domain>.tsv``.

* **Reading**, per category: a row whose expected value is a change is *executed as meant* when its
  reading's ask is that change (sized: each component within 2% or 0.02 units; unsized: the direction's
  signs and the size class) and its verified Adjust from the domain's example trajectory passes; it is
  *misread* when read into another ask (*misread and passed* when that verification passed all the same),
  *refused* when refused. A ``refuse`` row is right when refused, misread when executed.
* **Realization**: every sized row of the split read right, asked from ``--starts`` fresh start behaviours
  per domain (the generalization report's test episodes): met within tolerance where the workspace allows
  it from that start (nav2d: the exact cells), with the loop's iterations and time.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
from collections import Counter, defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from nudge.errors import InvalidInput

REPO = Path(__file__).resolve().parents[1]
ROWS = REPO / "training" / "data" / "phrasings"
DIRECTIONS = {"up": (0, 1), "down": (0, -1), "left": (-1, 0), "right": (1, 0), "up-left": (-1, 1),
              "up-right": (1, 1), "down-left": (-1, -1), "down-right": (1, -1), "stay": (0, 0)}
STEPS = {"small": 0.5, "plain": 1.0, "large": 2.0}


@dataclass(frozen=True)
class Config:
    # the exported models (and artifacts/text, the sentence encoder)
    artifacts: Path = Path("artifacts")
    # which rows to score: "heldout" (the default) or "tune"
    split: str = "heldout"
    # start behaviours per domain for the realization check
    starts: int = 12
    # seed of the start behaviours
    seed: int = 0
    # where to write asks.md and asks.json; None prints only
    docs: Path | None = None

    def __post_init__(self):
        if self.split not in ("heldout", "tune"):
            raise ValueError(f"split must be 'heldout' or 'tune', got {self.split!r}")
        if not 1 <= self.starts <= 200:
            raise ValueError(f"starts must be 1..200, got {self.starts}")


@dataclass(frozen=True)
class Row:
    text: str
    expect: str
    category: str
    split: str


def load(domain: str, split: str) -> list[Row]:
    lines = (ROWS / f"asks_{domain}.tsv").read_text().splitlines()
    rows = [Row(*line.split("\t")) for line in lines if line and not line.startswith("#")][1:]
    return [r for r in rows if r.split == split]


def expected(row: Row):
    """-> ("refuse", kind) | ("sized", (dx, dy)) | ("unsized", signs, steps)."""
    if row.expect.startswith("refuse"):
        return ("refuse", row.expect.split()[1])
    if "," in row.expect:
        dx, dy = (float(v) for v in row.expect.split(","))
        return ("sized", (dx, dy))
    direction, size = row.expect.split()
    return ("unsized", DIRECTIONS[direction], STEPS[size])


def direction_right(fb, want) -> bool:
    """The reading's direction (the signs of its ask) is the expected one."""
    a = fb.ask
    if a is None:
        return False
    if want[0] == "sized":
        dx, dy = want[1]
        return a.signs() == (int(math.copysign(1, dx)) if dx else 0, int(math.copysign(1, dy)) if dy else 0)
    return a.signs() == want[1]


def read_right(s, fb, want) -> bool:
    a = fb.ask
    if a is None:
        return False
    if want[0] == "sized":
        dx, dy = want[1]
        return a.sized and all(abs(g - w) <= max(0.02, 0.02 * abs(w)) for g, w in ((a.dx, dx), (a.dy, dy)))
    signs, steps = want[1], want[2]
    if a.sized or a.signs() != signs:
        return False
    if signs == (0, 0):
        return True
    if s.domain.sized_moves:  # nav2d: the size class of the reading (a bit = 1 cell, a lot = 5)
        size = fb.reading.size
        return size == {0.5: "small", 1.0: "plain", 2.0: "large"}[steps] or (size == "mixed" and steps == 1.0)
    return abs(a.steps - steps) < 1e-9


def score_reading(engine, domain: str, split: str) -> dict:
    s = engine.served_for(domain)
    tau = np.load(REPO / "clients" / "examples" / f"{domain}_before.npy").astype(np.float32)
    per = defaultdict(Counter)
    wrong = []
    for row in load(domain, split):
        want = expected(row)
        c = per[row.category]
        c["rows"] += 1
        try:
            fb = engine.encode_feedback(s, row.text)
        except InvalidInput as e:
            c["refused_right" if want[0] == "refuse" else "refused_clear"] += 1
            if want[0] != "refuse":
                wrong.append({"text": row.text, "expect": row.expect, "got": "refused: " + str(e)[:140]})
            continue
        if want[0] == "refuse":
            c["misread"] += 1
            out = engine.adjust(s, tau, row.text, verify=True)
            c["misread_passed"] += bool(out.verification.passed)
            wrong.append({"text": row.text, "expect": row.expect, "got": _shown(fb.ask)})
            continue
        out = engine.adjust(s, tau, row.text, verify=True)
        passed = bool(out.verification.passed)
        c["direction_right"] += direction_right(fb, want)
        c["direction_rows"] += 1
        if read_right(s, fb, want):
            c["read_right"] += 1
            # read right, and met; or the workspace does not allow it from the example start, and the answer
            # says so (a sized ask beyond the arm's reach or a wall fails, naming the most it allows)
            limited = bool(out.verification.limit) and not passed and want[0] == "sized"
            c["executed_as_meant"] += passed or limited
            c["beyond_from_start"] += limited
        else:
            c["misread"] += 1
            c["misread_passed"] += passed
            wrong.append({"text": row.text, "expect": row.expect, "got": _shown(fb.ask)})
    return {"per_category": {k: dict(v) for k, v in sorted(per.items())}, "wrong": wrong}


def _shown(a) -> str:
    if a is None:
        return "no ask"
    return f"{a.dx:.2f},{a.dy:.2f}" + ("" if a.sized else f" unsized λ {a.steps:g}")


def starts_of(domain: str, n: int, seed: int) -> list[np.ndarray]:
    """``n`` fresh start behaviours: the generalization report's test episodes (reacher: the expert's;
    nav2d: its walks), one per group."""
    from training.evaluate.generalization import test_pairs

    pairs = test_pairs(domain, "expert" if domain == "reacher" else "random", seed, groups=n)
    return [pairs.trajectories[pairs.first[pairs.group == g][0]].astype(np.float32) for g in np.unique(pairs.group)][:n]


def score_realization(engine, domain: str, split: str, starts: int, seed: int) -> dict:
    from nudge.asks import Ask

    s = engine.served_for(domain)
    asks = []
    for row in load(domain, split):
        want = expected(row)
        if want[0] != "sized":
            continue
        try:
            fb = engine.encode_feedback(s, row.text)
        except InvalidInput:
            continue
        if read_right(s, fb, want) and fb.ask.length > 0:
            asks.append(Ask(*want[1], sized=True))
    taus = starts_of(domain, starts, seed)
    n = met = limited = 0
    iterations, millis, misses = [], [], []
    for tau in taus:
        for a in asks:
            out = engine.adjust(s, tau, "", ask=a, verify=True)
            r = out.realization
            if r.limit:
                limited += 1
                continue
            n += 1
            met += bool(r.met)
            iterations.append(r.iterations)
            millis.append(r.seconds * 1e3)
            if not r.met:
                misses.append(r.summary)
    return {"asks": len(asks), "starts": len(taus), "reachable": n, "met": met, "beyond_workspace": limited,
            "rate": round(met / n, 4) if n else None,
            "median_iterations": statistics.median(iterations) if iterations else None,
            "median_loop_ms": round(statistics.median(millis), 2) if millis else None,
            "misses": misses[:20]}


def totals(per: dict) -> Counter:
    t = Counter()
    for c in per.values():
        t.update(c)
    return t


def run(cfg: Config) -> dict:
    from tools.feedback_eval import engine_for

    engine = engine_for(cfg.artifacts)
    if engine.text_encoder is None:
        raise SystemExit(f"no sentence encoder in {cfg.artifacts}/text; run `python -m training text --out "
                         f"{cfg.artifacts}`")
    out = {"split": cfg.split, "encoder": engine.text_encoder.manifest.version, "domains": {}}
    for domain in ("reacher", "nav2d"):
        reading = score_reading(engine, domain, cfg.split)
        out["domains"][domain] = {**reading, "realization": score_realization(engine, domain, cfg.split,
                                                                               cfg.starts, cfg.seed)}
    return out


def _pct(a: int, n: int) -> str:
    return f"{100 * a / n:.1f}% ({a}/{n})" if n else "–"


def markdown(out: dict) -> str:
    lines = ["# Structured asks: reading, execution and realization", "",
             f"Generated by `python -m tools.ask_eval --docs docs` (encoder `{out['encoder']}`); do not edit by hand. "
             f"Rows: `training/data/phrasings/asks_<domain>.tsv`, split `{out['split']}` only. The raw numbers and "
             "every wrong row are in `docs/asks.json`.", "",
             "*Executed as meant*: read into the expected ask and its verified Adjust (from the example trajectory) "
             "passed, or (a sized ask the workspace does not allow from that start) failed saying so, with the most "
             "it allows. *Misread and passed*: read into another ask and verified all the same (verification judges "
             "what was read). *Clear meaning refused*: a row with a meaning, refused. A `refuse` row is right when "
             "refused.", ""]
    for domain, d in out["domains"].items():
        per = d["per_category"]
        lines += [f"## {domain}", "", "| category | rows | executed as meant | of them beyond the start's workspace | "
                  "direction right (read rows) | direction and size right (read rows) | misread | misread and passed | "
                  "clear meaning refused | refusals right |",
                  "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
        for cat, c in per.items():
            lines.append(f"| {cat} | {c.get('rows', 0)} | {c.get('executed_as_meant', 0)} | "
                         f"{c.get('beyond_from_start', 0)} | {_pct(c.get('direction_right', 0), c.get('direction_rows', 0))} | "
                         f"{_pct(c.get('read_right', 0), c.get('direction_rows', 0))} | {c.get('misread', 0)} | "
                         f"{c.get('misread_passed', 0)} | {c.get('refused_clear', 0)} | {c.get('refused_right', 0)} |")
        t = totals(per)
        n = t["rows"]
        lines += [f"| **all** | {n} | {_pct(t['executed_as_meant'] + t['refused_right'], n)} "
                  f"(refusals that are right count as meant) | {t['beyond_from_start']} | "
                  f"{_pct(t['direction_right'], t['direction_rows'])} | {_pct(t['read_right'], t['direction_rows'])} | "
                  f"{_pct(t['misread'], n)} | {_pct(t['misread_passed'], n)} | {_pct(t['refused_clear'], n)} | "
                  f"{t['refused_right']} |", ""]
        r = d["realization"]
        lines += [f"Realization: {r['asks']} sized asks read right x {r['starts']} start behaviours: met within "
                  f"tolerance {_pct(r['met'], r['reachable'])} where the workspace allows the ask "
                  f"({r['beyond_workspace']} beyond it from their start, reported as not met); median "
                  f"{r['median_iterations']} iterations, {r['median_loop_ms']} ms in the loop.", ""]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--artifacts", type=Path, default=Config.artifacts)
    p.add_argument("--split", default=Config.split, choices=("heldout", "tune"))
    p.add_argument("--starts", type=int, default=Config.starts)
    p.add_argument("--seed", type=int, default=Config.seed)
    p.add_argument("--docs", type=Path, default=None)
    a = p.parse_args(argv)
    cfg = Config(a.artifacts, a.split, a.starts, a.seed, a.docs)
    out = run(cfg)
    text = markdown(out)
    print(text)
    for domain, d in out["domains"].items():
        for w in d["wrong"]:
            print(f"  {domain}: {w['text']!r}: expected {w['expect']}, got {w['got']}", file=sys.stderr)
    if cfg.docs is not None:
        cfg.docs.mkdir(parents=True, exist_ok=True)
        (cfg.docs / "asks.md").write_text(text)
        (cfg.docs / "asks.json").write_text(json.dumps(out, indent=1, default=float) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
