"""How the service reads the held-out phrasings, per category, and whether size words order the realized
change on verified reacher Adjusts (writes docs/feedback.md and docs/feedback.json).

    python -m tools.feedback_eval                          # artifacts/ (with artifacts/text) -> docs/
    python -m tools.feedback_eval --out DIR --docs DOCS

Every phrasing goes through the service's own core in process (``service.engine.Engine`` over the
exported models and ``artifacts/text``), exactly as a call would. Scored on ``heldout`` rows only:

* **direction**: the label's signs per axis equal the phrasing's meaning (nav2d: the exact cells); a
  ``reject`` row is right when the text is refused; a refusal of a readable row counts as wrong.
* **size**: the reading's size class equals the row's (rows with a direction and a single size class).
* **magnitude ordering**: for each (direction, start) triple of "a bit X" / "X" / "a lot X" phrasings,
  verified Adjusts from the example starts, the realized change along the requested direction is ordered
  small < plain < large.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

from nudge.domains import get_domain
from nudge.errors import InvalidInput
from training.text import phrasings

MAGNITUDE_DIRECTIONS = ("to the left", "to the right", "higher", "lower", "up and to the right", "down and to the left")
MAGNITUDE_FORMS = ("move a bit {}", "move {}", "move a lot {}")
"""The small / plain / large phrasings of the ordering check (their words are in the tables of
nudge.text.sizes, so this checks λ's effect, not the reading)."""
STARTS = 8
"""Start trajectories per direction for the ordering check: fresh episodes of the reacher's expert."""


def engine_for(artifacts: Path):
    """The served engine in process: the exported models, the sentence encoder when ``artifacts/text`` is
    there, and verification, loaded as the server loads them."""
    from nudge.text.encoder import load_optional
    from service.engine import Engine
    from service.models import load_all, session_options
    from service.verify import verify, verify_many

    return Engine(load_all(artifacts), verify=verify, verify_many=verify_many,
                  text_encoder=load_optional(artifacts, session_options()))


def read_row(engine, domain: str, p: phrasings.Phrasing) -> dict:
    s = engine.served_for(domain)
    d = get_domain(domain)
    try:
        fb = engine.encode_feedback(s, p.text)
    except InvalidInput as e:
        return {"refused": True, "why": str(e)[:160], "direction_ok": p.direction is None, "size_ok": None,
                "path": "refused"}
    r = fb.reading
    got = tuple(int(np.sign(v)) for v in d.direction_of(fb.label))
    if p.direction is None:
        ok = False
    elif p.cells is not None and d.sized_moves:
        ok = tuple(int(round(v)) for v in d.direction_of(fb.label) * d.display_scale) == p.cells
    else:
        ok = got == p.direction
    size_ok = None if p.direction is None or p.size == "mixed" else r.size == p.size
    return {"refused": False, "read_as": fb.text, "lam": round(fb.lam, 3), "size": r.size, "path": r.path,
            "confidence": round(r.confidence, 3), "direction_ok": ok, "size_ok": size_ok}


def score_domain(engine, domain: str, split: str = "heldout") -> dict:
    rows = phrasings.load(domain, split)
    per = defaultdict(lambda: {"n": 0, "direction": 0, "size_n": 0, "size": 0, "refused": 0})
    paths = defaultdict(lambda: [0, 0])
    wrong = []
    for p in rows:
        r = read_row(engine, domain, p)
        for key in (p.category, "all"):
            c = per[key]
            c["n"] += 1
            c["direction"] += r["direction_ok"]
            c["refused"] += r["refused"]
            if r["size_ok"] is not None:
                c["size_n"] += 1
                c["size"] += r["size_ok"]
        paths[r["path"]][0] += 1
        paths[r["path"]][1] += r["direction_ok"]
        if not r["direction_ok"]:
            wrong.append({"text": p.text, "meaning": p.meaning, **{k: r[k] for k in ("read_as", "why") if k in r}})
    return {"rows": len(rows), "categories": dict(per),
            "paths": {k: {"n": n, "right": ok} for k, (n, ok) in paths.items()}, "wrong": wrong}


def magnitude_ordering(engine, seed: int = 0) -> dict:
    """Verified reacher Adjusts of small / plain / large phrasings from several starts."""
    from training.evaluate.generalization import test_pairs

    s = engine.served_for("reacher")
    d = s.domain
    # fresh expert episodes (the generalization report's test seed): one start per group of pairs
    pairs = test_pairs("reacher", "expert", seed, groups=STARTS)
    starts = [pairs.trajectories[pairs.first[pairs.group == g][0]].astype(np.float32) for g in np.unique(pairs.group)]
    from matplotlib.path import Path as Outline

    from nudge.text import sizes as mag

    workspace = Outline(d.workspace())
    triples, ordered, roomy, roomy_ordered, changes = 0, 0, 0, 0, defaultdict(list)
    for direction in MAGNITUDE_DIRECTIONS:
        for tau in starts:
            along = []
            for form in MAGNITUDE_FORMS:
                r = engine.adjust(s, tau, form.format(direction), verify=True)
                v = r.verification
                asked = d.direction_of(r.feedback.label)
                unit = asked / np.linalg.norm(asked)
                along.append(float(v.realized_change @ unit))
                changes[form.split(" {}")[0]].append(along[-1] * d.display_scale)
            ok = along[0] < along[1] < along[2]
            triples += 1
            ordered += ok
            # is there room for the large move at all, inside the arm's reach?
            if workspace.contains_point(d.final_position(tau) + mag.LAMBDA[mag.LARGE] * asked):
                roomy += 1
                roomy_ordered += ok
    return {"triples": triples, "ordered": ordered, "rate": round(ordered / triples, 4),
            "with_room": roomy, "with_room_ordered": roomy_ordered,
            "mean_change_cm": {k: round(float(np.mean(v)), 2) for k, v in changes.items()}}


def run(artifacts: Path, docs: Path) -> dict:
    engine = engine_for(artifacts)
    if engine.text_encoder is None:
        raise SystemExit(f"no sentence encoder in {artifacts}/text; run `python -m training text --out {artifacts}`")
    m = engine.text_encoder.manifest
    out = {"encoder": {"version": m.version, "weights": m.weights, "threshold": m.threshold, "min_score": m.min_score,
                       "temperature": m.temperature, "calibration": m.calibration},
           "domains": {d: score_domain(engine, d) for d in ("reacher", "nav2d")},
           "magnitude": magnitude_ordering(engine),
           "units": {d: units_of(engine, d) for d in ("reacher", "nav2d")}}
    docs = Path(docs)
    docs.mkdir(parents=True, exist_ok=True)
    (docs / "feedback.json").write_text(json.dumps(out, indent=2) + "\n")
    (docs / "feedback.md").write_text(markdown(out))
    return out


def units_of(engine, domain: str) -> dict:
    """The domain's display unit and each direction's one-step size (nominal, and as the served decoder
    makes it: ``service.steps.step_sizes``), as Info states them."""
    s = engine.served_for(domain)
    return {"unit": s.domain.display_unit, "plane_point": s.domain.plane_point,
            "steps": [{"label": t, "nominal": round(n, 3), "decoded_median": round(m, 3)} for t, n, m in s.step_sizes]}


def _pct(a: int, n: int) -> str:
    return f"{100 * a / n:.1f}% ({a}/{n})" if n else "–"


def markdown(out: dict) -> str:
    from nudge.text import sizes as mag

    e = out["encoder"]
    lines = ["# Reading feedback as people and language models write it", "",
             "Generated by `python -m tools.feedback_eval` (after `python -m training all`); do not edit by hand. "
             "Data: `training/data/phrasings/<domain>.tsv`; only `heldout` rows are scored here (calibration read "
             "the `tune` rows). The raw numbers and every misread phrasing are in `docs/feedback.json`.", "",
             f"Encoder: all-MiniLM-L6-v2, {e['weights']} ONNX (`{e['version']}`); a phrase is read when its best "
             f"direction's probability is at least {e['threshold']:.2f} and its similarity at least "
             f"{e['min_score']:.2f} (temperature {e['temperature']:.4f}).", ""]
    for domain, d in out["domains"].items():
        lines += [f"## {domain}: held-out phrasings by category", "",
                  "| category | phrasings | direction right | size class right | refused |",
                  "| --- | --- | --- | --- | --- |"]
        cats = d["categories"]
        for name in sorted(cats, key=lambda k: (k == "all", k)):
            c = cats[name]
            label = "**all**" if name == "all" else name
            lines.append(f"| {label} | {c['n']} | {_pct(c['direction'], c['n'])} | {_pct(c['size'], c['size_n'])} | "
                         f"{c['refused']} |")
        lines += ["", "By path: " + ", ".join(f"{k} {v['right']}/{v['n']}" for k, v in sorted(d["paths"].items())), ""]
    g = out["magnitude"]
    lines += ["## Size words on verified reacher Adjusts", "",
              f"Triples (a bit X, X, a lot X) from {STARTS} starts x {len(MAGNITUDE_DIRECTIONS)} directions, each "
              f"verified (executed on the arm's dynamics): realized change along the request ordered small < "
              f"plain < large in "
              f"**{_pct(g['ordered'], g['triples'])}**; among the triples whose large move stays inside the arm's "
              f"reach (the start's final fingertip plus λ = 2 steps), {_pct(g['with_room_ordered'], g['with_room'])}. "
              "Mean realized change along the request: "
              + ", ".join(f"'{k}' {v} cm" for k, v in g["mean_change_cm"].items()) + ".", "",
              "| size class | λ | words (excerpt) |", "| --- | --- | --- |"]
    for cls in mag.CLASSES:
        ws = [w for w, c in mag.SIZE_WORDS.items() if c == cls][:10]
        lines.append(f"| {cls} | {mag.LAMBDA[cls]:g} | {', '.join(ws)} |")
    lines += ["", "nav2d counts cells exactly instead: no number is one cell, a large size word "
              f"{mag.NAV2D_LARGE_CELLS} cells, \"a bit more than 5\" is 6.", ""]
    from nudge import judging
    lines += ["## Units, one step, and sized asks", "",
              "A text is read into an ask in the domain's display unit (the answer's `reading.ask`): reacher cm of "
              "the final fingertip, nav2d whole cells. An ask that names a size (\"2 cm left\", \"+3 in x\") is "
              "realized in execution to tolerance: reacher within max("
              f"{judging.SIZE_TOLERANCE_FRACTION:.0%} of the ask, {judging.SIZE_TOLERANCE_MIN_DISPLAY:g} cm) in length "
              f"and {judging.DIRECTION_TOLERANCE_DEG:g}° in direction, nav2d the exact cells (`docs/asks.md` has the "
              "figures). An ask without a size keeps the one-step meaning at λ; one step's size differs by direction "
              "(Info's `step_sizes`, from this export):", ""]
    for domain, u in out.get("units", {}).items():
        lines += [f"| {domain} step ({u['unit']}) | nominal | decoded, median over training behaviours |",
                  "| --- | --- | --- |"]
        lines += [f"| {st['label']} | {st['nominal']:g} | {st['decoded_median']:.2f} |" for st in u["steps"]]
        lines.append("")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m tools.feedback_eval", description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=Path("artifacts"), help="the exported models (and text/)")
    p.add_argument("--docs", type=Path, default=Path("docs"), help="where feedback.md and feedback.json go")
    args = p.parse_args(argv)
    out = run(args.out, args.docs)
    print(markdown(out))
    print(f"written to {args.docs / 'feedback.md'} and {args.docs / 'feedback.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
