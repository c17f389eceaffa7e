"""Generalization to behaviour the model never saw (``python -m training generalization``).

- **Leave one family out** (reacher): for each controller family k of
  :mod:`training.data.reacher_families`, train the exported model's config on every family but k, then
  score (:mod:`training.evaluate.behaviour`) on fresh groups of family k alone, and on the run's own
  validation pairs (the families it saw, starts it did not). Plus the model trained on all families,
  scored on fresh groups of each family.
- **Gymnasium** (reacher): pairs recorded through ``gymnasium.make("Reacher-v5")`` by a controller none of
  the families is (:mod:`training.evaluate.gymnasium_episodes`), scored with the all-family model.
- **Walk styles** (nav2d): the nav2d model, trained on the paper's random walk only, scored on fresh groups
  of every walk style of :mod:`training.data.nav2d`.
- **Unseen families** (reacher): the exported model (and, given, an earlier export: the "before") on the
  evaluation-only families of :mod:`training.data.reacher_unseen`, which no run trains or is tuned on
  (:mod:`training.evaluate.unseen`).

Every test set is drawn from seeds no training run uses.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nudge.domains import get_domain
from nudge.domains.reacher.spec import DIRECTIONS
from training import presets
from training.config import TrainConfig
from training.data.pairs import Pairs, make_pairs
from training.evaluate.behaviour import Scores, score

TEST_SEED = 1_000_003
"""Seeds of the test sets: far from any training seed."""


@dataclass(frozen=True)
class Budget:
    """How much each evaluation scores (the pipeline's 3-minute budget holds the smaller one)."""
    # fresh groups per held-out family or walk style
    test_groups: int
    # most pairs scored per test set
    limit: int
    # Gymnasium pairs attempted (those not reaching within 5 mm are dropped)
    gym_pairs: int


BUDGETS = {"tiny": Budget(4, 24, 12), "pipeline": Budget(40, 150, 120), "matrix": Budget(60, 600, 200)}
"""``tiny`` for smoke runs, ``pipeline`` for ``python -m training all``, ``matrix`` for the leave-one-out."""


def test_pairs(domain: str, behaviour: str, seed: int, groups: int = 60, group_size: int = 10) -> Pairs:
    per_group = DIRECTIONS + 1 if domain == "reacher" else group_size
    rng = np.random.default_rng([TEST_SEED, seed, sum(map(ord, behaviour))])
    return make_pairs(domain, "grouped", groups * per_group, rng, group_size=group_size,
                      behaviours=(behaviour,), progress=False)


BEFORE = dict(trajectories=2000, epochs=100, batch_size=64, lr=3e-3, lr_schedule="cosine", evals=80, hidden=0,
              plane_features=False, final_point=False, lambda2=1.0, losses=("align", "pred", "tau", "desc"),
              behaviours=("expert",))
"""The reacher's exported config before the families (main at 982add4): the fixed expert's data only, the
paper's network sizes and losses. Trained and scored beside the matrix, so its row says what the families,
the wider networks and the anchored decoding changed."""


def before_config(preset: str, seed: int, progress: bool) -> TrainConfig:
    """BEFORE; a tiny run keeps the tiny sizes and takes only BEFORE's data and losses."""
    over = BEFORE if preset != "tiny" else {k: BEFORE[k] for k in ("behaviours", "losses")}
    return presets.config(preset, "reacher", "grouped", seed=seed, progress=progress, **over)


def before_job(cfg: TrainConfig, budget: Budget) -> dict:
    """The single-expert model on fresh groups of every family and on the Gymnasium episodes."""
    from training.pipeline import data_for
    from training.train import train

    result = train(cfg, *data_for(cfg))
    return {"families": all_family_scores(result.model, cfg.seed, budget),
            "gymnasium": gymnasium_scores(result.model, cfg.seed, budget)}


def held_out_config(preset: str, family: str, seed: int, progress: bool) -> TrainConfig:
    """The exported reacher config, trained without ``family``."""
    from training.data.reacher import DEFAULT
    return presets.config(preset, "reacher", "grouped", seed=seed, progress=progress,
                          behaviours=tuple(f for f in DEFAULT if f != family))


def without(pairs: Pairs, family: str) -> Pairs:
    """``pairs`` less every pair of ``family``: the data of a run that never sees it."""
    return pairs.subset(pairs.kind != pairs.kinds.index(family))


def leave_one_out_job(cfg: TrainConfig, family: str, budget: Budget, data: tuple[Pairs, Pairs] | None = None
                      ) -> dict:
    """One row of the matrix: train ``cfg`` (without ``family``), score held out and in distribution.
    ``data``: the all-family train and validation pairs, of which the run keeps the other families' (the
    matrix generates them once); None: the run generates its own from ``cfg``."""
    from training.evaluate import error_prediction
    from training.pipeline import data_for
    from training.train import train

    if data is None:
        train_pairs, val_pairs = data_for(cfg)
    else:
        train_pairs, val_pairs = (without(p, family) for p in data)
    result = train(cfg, train_pairs, val_pairs)
    held = test_pairs("reacher", family, cfg.seed, budget.test_groups)
    return {"family": family,
            "held_out": _scores(result.model, "reacher", held, budget),
            "validation": _scores(result.model, "reacher", val_pairs, budget),
            "val_desc_accuracy": result.metrics["val_desc_accuracy"], "seconds": round(result.seconds, 1),
            # the family's answers scored by a predictor calibrated on the run's validation answers (without it)
            "error_prediction": error_prediction.held_out(result.model, "reacher", train_pairs, val_pairs, held,
                                                          limit=budget.limit, seed=cfg.seed)}


def gymnasium_scores(model, seed: int, budget: Budget) -> dict:
    """The all-family reacher model on Reacher-v5 episodes recorded through Gymnasium."""
    from training.data.pairs import label_pairs
    from training.evaluate.gymnasium_episodes import record

    g = record(budget.gym_pairs, seed=TEST_SEED + seed)
    domain = get_domain("reacher")
    n = len(g.first)
    trajectories = np.concatenate([g.first, g.second])  # (2n, T, S)
    first, second = np.arange(n), np.arange(n, 2 * n)
    labels = label_pairs(domain, trajectories, first, second)
    pairs = Pairs(trajectories, first, second, labels, first.copy(), np.zeros(n, np.int64), ("gymnasium",))
    return {"recorded": g.attempted, "kept": n,
            **{k: v.to_json() for k, v in score(model, "reacher", pairs, limit=n).items()}}


def unseen_scores(directory) -> dict:
    """The exported reacher model in ``directory`` on every unseen family (:func:`training.evaluate.unseen.score_unseen`)."""
    from training.evaluate.served_model import ServedModel
    from training.evaluate.unseen import GROUPS, LIMIT, overall, score_unseen

    model = ServedModel(directory)
    scores, records = score_unseen(model)
    return {"model_version": model.manifest.model_version, "groups": GROUPS, "limit": LIMIT,
            "families": {f: s.to_json() for f, s in scores.items()}, "all": overall(records).to_json()}


def walk_style_scores(model, seed: int, budget: Budget) -> dict[str, dict]:
    from training.data.nav2d import WALKS
    return {style: _scores(model, "nav2d", test_pairs("nav2d", style, seed, budget.test_groups), budget)
            for style in WALKS}


def all_family_scores(model, seed: int, budget: Budget) -> dict[str, dict]:
    from training.data.reacher import DEFAULT
    return {f: _scores(model, "reacher", test_pairs("reacher", f, seed, budget.test_groups), budget)
            for f in DEFAULT}


def _scores(model, domain: str, pairs: Pairs, budget: Budget) -> dict:
    return {k: v.to_json() for k, v in score(model, domain, pairs, limit=budget.limit).items()}


def _row(name: str, s: dict, extra: str = "") -> str:
    sc = Scores(**s)
    return (f"| {name} | {sc.describe_accuracy:.3f} | {sc.describe_accuracy_clear:.3f} ({sc.clear_share:.0%}) "
            f"| {sc.adjust_pass:.3f} | {sc.adjust_pass_corrected:.3f} | {sc.median_angle_deg:.1f} "
            f"| {sc.median_change_ratio:.2f} | {sc.stay_median_error * 1e3:.1f} | "
            f"{sc.reconstruction_median_error * 1e3:.1f} |{extra}")


HEAD = ("| {what} | Describe acc. | on clear pairs (their share) | Adjust pass | verified Adjust, corrected | "
        "median angle ° | median change / STEP | stay error mm | D(E(τ)) final error mm |{extra}\n"
        "|---|---|---|---|---|---|---|---|---|{extra_sep}\n")


def markdown(summary: dict) -> str:
    """The report's section: the matrix, the all-family model per family, Gymnasium, nav2d styles."""
    mode = "anchored"
    out = ["### Leave one family out (reacher)\n",
           "Each row: trained on every family but this one, scored on fresh groups of it (held out), "
           "and on its own validation pairs (families seen, starts unseen). Anchored decoding, as served. "
           "Adjust pass: the first decoding; verified Adjust, corrected: as a verified call answers, a first "
           "decoding that fails corrected in execution by the service's loop (`nudge.realization.correct`).\n",
           HEAD.format(what="held-out family", extra=" validation: Describe / Adjust pass / corrected |",
                       extra_sep="---|")]
    for row in summary.get("leave_one_out", []):
        v = Scores(**row["validation"][mode])
        out.append(_row(row["family"], row["held_out"][mode],
                        f" {v.describe_accuracy:.3f} / {v.adjust_pass:.3f} / {v.adjust_pass_corrected:.3f} |")
                   + "\n")
    rows = [r for r in summary.get("leave_one_out", []) if "error_prediction" in r]
    if rows:
        from training.evaluate import error_prediction as ep
        out.append(ep.held_out_markdown(rows))
    if "before" in summary:
        out += ["\n### Before: the single-expert model (main's reacher config at 982add4), same test sets\n\n",
                HEAD.format(what="family", extra="", extra_sep="")]
        b = summary["before"]
        out += [_row(f"{f} ({m})", s[m]) + "\n" for f, s in b["families"].items() for m in ("anchored", "plain")]
        out += [_row(f"Gymnasium episodes ({m})", b["gymnasium"][m]) + "\n" for m in ("anchored", "plain")]
    if "all_families" in summary:
        out += ["\n### The exported model (all families) on fresh groups of each family\n\n",
                "First decodings not tracked: Adjusts whose first decoding the tracker did not follow within "
                f"{get_domain('reacher').tracking_rmse_max:g} rad RMSE (the verification fails them; a verified "
                "call corrects them).\n\n",
                HEAD.format(what="family", extra=" first decodings not tracked |", extra_sep="---|")]
        out += [_row(f, s[mode], f" {Scores(**s[mode]).tracking_failures:.3f} |") + "\n"
                for f, s in summary["all_families"].items()]
    if "gymnasium" in summary:
        g = summary["gymnasium"]
        out += [f"\n### Reacher-v5 episodes recorded through Gymnasium ({g['kept']} clean pairs of "
                f"{g['recorded']} recorded)\n\n", HEAD.format(what="decoding", extra="", extra_sep="")]
        out += [_row(m, g[m]) + "\n" for m in ("anchored", "plain")]
    for key, title in (("unseen", "the exported model"), ("unseen_before", "before: the earlier export")):
        if key in summary:
            from training.evaluate.unseen import FamilyScores, markdown as unseen_markdown
            u = summary[key]
            out += [f"\n### Unseen reacher families, {title} ({u['model_version']})\n\n",
                    "Evaluation-only behaviour (`training/data/reacher_unseen.py`), no run trains on it; "
                    f"{u['groups']} groups per family, at most {u['limit']} pairs. Rate inconsistency: of the change "
                    "the answer makes (Domain.consistency). Tracking failures: Adjusts the tracker did not follow "
                    "within 0.05 rad.\n\n",
                    unseen_markdown({f: FamilyScores(**s) for f, s in u["families"].items()},
                                    FamilyScores(**u["all"]))]
    if "walk_styles" in summary:
        out += ["\n### nav2d walk styles (trained on `random` only)\n\n",
                "| style | Describe acc. | Describe within one cell | Adjust pass (grid-executed) | "
                "stay error cells |\n|---|---|---|---|---|\n"]
        from nudge.domains.nav2d.spec import CELL
        for style, s in summary["walk_styles"].items():
            sc = Scores(**s[mode])
            out.append(f"| {style} | {sc.describe_accuracy:.3f} | {sc.describe_within_one:.3f} | "
                       f"{sc.adjust_pass:.3f} | {sc.stay_median_error / CELL:.2f} |\n")
    return "".join(out)
