"""``python -m training [all|train|ablation|show]``: parses arguments and calls :mod:`training.pipeline`.

    python -m training                       # = all: the whole pipeline into artifacts/ (report in artifacts/report/)
    python -m training report --docs docs    # publish that run's results.md and figures into docs/
    python -m training all --preset tiny --out /tmp/a --docs /tmp/d    # smoke run, published to /tmp/d
    python -m training train --domain reacher --protocol grouped --lr 3e-3
    python -m training ablation              # Table 1 alone
    python -m training ablation --preset long --docs docs   # Table 1 with 10x the steps (~4 min)
    python -m training generalization        # leave-one-family-out matrix (7 reacher runs)
    python -m training show                  # metrics of the exported models
    python -m training text                  # the sentence encoder alone, into artifacts/text/ (~15 s)

The free-text reading on the held-out phrasings (docs/feedback.md) runs the served engine end to end:
``python -m tools.feedback_eval``.
"""

import argparse
import json
import sys
from pathlib import Path

from nudge.domains import DOMAINS
from training import pipeline, presets
from training.config import PROTOCOLS, TrainConfig
from training.report.results import printed

FLOAT_OVERRIDES = ("lr", "lambda1", "lambda2", "weight_decay")
INT_OVERRIDES = ("epochs", "batch_size", "group_size", "trajectories")
"""TrainConfig fields ``train`` may set from the command line, over its preset."""


def parse(argv: list[str]) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="python -m training", description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="command")
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--out", type=Path, default=Path("artifacts"), help="artifact directory (default: artifacts)")
    common.add_argument("--preset", choices=presets.PRESETS, default="full")
    common.add_argument("--seed", type=int, default=0)
    common.add_argument("--workers", type=int, default=2, help="processes for independent jobs")
    common.add_argument("--no-progress", action="store_true", help="hide progress bars")
    a = sub.add_parser("all", parents=[common], help="the whole pipeline (default)")
    a.add_argument("--docs", type=Path, help="also publish results.md and figures/ there (default: only OUT/report/)")
    r = sub.add_parser("report", help="publish OUT's results.md, figures and generalization.json into DOCS")
    r.add_argument("--out", type=Path, default=Path("artifacts"), help="the run's artifact directory")
    r.add_argument("--docs", type=Path, required=True, help="where they go (the repository's: docs)")
    ab = sub.add_parser("ablation", parents=[common], help="Table 1 alone")
    ab.add_argument("--docs", type=Path, help="also write DOCS/ablation_<preset>.md")
    t = sub.add_parser("train", parents=[common], help="one training run, exported to OUT/<domain>/")
    t.add_argument("--domain", choices=sorted(DOMAINS), default="nav2d")
    t.add_argument("--protocol", choices=PROTOCOLS, default="grouped")
    for field in FLOAT_OVERRIDES:
        t.add_argument(f"--{field.replace('_', '-')}", type=float)
    for field in INT_OVERRIDES:
        t.add_argument(f"--{field.replace('_', '-')}", type=int)
    g = sub.add_parser("generalization", parents=[common], help="leave-one-family-out matrix (reacher)")
    g.add_argument("--docs", type=Path, help="also publish generalization.json and results.md there")
    g.add_argument("--before-models", type=Path,
                   help="an earlier artifact directory whose reacher model is scored on the unseen families too")
    tx = sub.add_parser("text", help="export the sentence encoder into OUT/text/")
    tx.add_argument("--out", type=Path, default=Path("artifacts"))
    tx.add_argument("--no-quantize", dest="quantize", action="store_false", help="keep float32 weights (90 MB)")
    u = sub.add_parser("unseen", help="an exported reacher model on the unseen behaviour families")
    u.add_argument("--models", type=Path, default=Path("artifacts"), help="artifact directory holding reacher/")
    u.add_argument("--json", type=Path, help="also write the per-family scores there")
    u.add_argument("--before-models", type=Path, help="an earlier artifact directory, scored beside it")
    u.add_argument("--docs", type=Path, help="also write DOCS/unseen.md")
    sh = sub.add_parser("show", help="metrics of the exported models")
    sh.add_argument("--out", type=Path, default=Path("artifacts"))
    args = p.parse_args(argv)
    if args.command is None:
        args = p.parse_args(["all", *argv])
    return args


def main(argv: list[str]) -> int:
    args = parse(argv)
    if args.command == "show":
        print(pipeline.show(args.out))
        return 0
    if args.command == "unseen":
        from training.evaluate.unseen import run
        before = None if args.before_models is None else args.before_models / "reacher"
        print(run(args.models / "reacher", args.json, before, args.docs))
        return 0
    if args.command == "report":
        try:
            written = pipeline.publish(args.out, args.docs)
        except FileNotFoundError as e:
            print(f"python -m training report: {e}", file=sys.stderr)
            return 2
        print("\n".join(f"wrote {p}" for p in written))
        return 0
    if args.command == "text":
        from training.text.export import export_text
        directory = export_text(args.out, quantize=args.quantize)
        print(f"sentence encoder exported to {directory}")
        return 0
    progress = not args.no_progress
    if args.command == "all":
        summary = pipeline.run_all(args.out, args.docs, args.preset, args.seed, args.workers, progress)
        print(printed(summary))
        where = args.out / pipeline.REPORT if args.docs is None else args.docs
        print(f"total {summary['total_seconds']:.1f} s; results in {where / 'results.md'}, models in {args.out}/"
              + ("" if args.docs else f"; `python -m training report --out {args.out} --docs docs` publishes them"))
    elif args.command == "generalization":
        from training.evaluate.generalization import markdown
        summary = pipeline.run_generalization(args.out, args.docs, args.preset, args.seed, args.workers, progress,
                                              args.before_models)
        print(markdown(summary))
        print(f"{summary['seconds']:.1f} s; written to {args.out / pipeline.GENERALIZATION}")
    elif args.command == "ablation":
        print(pipeline.run_ablation(args.out, args.preset, args.seed, args.workers, progress, args.docs))
    else:
        overrides = {k: getattr(args, k) for k in FLOAT_OVERRIDES + INT_OVERRIDES if getattr(args, k) is not None}
        try:
            cfg: TrainConfig = presets.config(args.preset, args.domain, args.protocol, seed=args.seed,
                                              progress=progress, **overrides)
        except ValueError as e:
            print(f"python -m training train: {e}", file=sys.stderr)
            return 2
        result, directory = pipeline.run_one(cfg, args.out)
        print(json.dumps({"exported": str(directory), "best_step": result.best_step, **result.metrics}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
