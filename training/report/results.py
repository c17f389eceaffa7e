"""docs/results.md and the printed results table, both written from the pipeline's summary."""

from __future__ import annotations

import math
from pathlib import Path

from nudge.domains.reacher.spec import STEP
from training import presets
from training.ablation import GROUPS, PAPER_TABLE1, UNIFORM_CE, AblationRow, markdown
from training.metrics import __doc__ as METRICS_DOC

PAPER_MSE, PAPER_CE = PAPER_TABLE1["Full model"][:2]
"""What the paper reports for the full model on nav2d (§4.1, §4.3, Table 1)."""

COLUMNS = ("nav2d/paper", "nav2d/grouped", "reacher/paper", "reacher/grouped")


def _fmt(v) -> str:
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.5f}" if abs(v) < 0.1 else f"{v:.3f}"
    if isinstance(v, list):
        return "[" + ", ".join(f"{x:.3f}" for x in v) + "]"
    return "–" if v is None else str(v)


def protocol_table(summary: dict) -> str:
    runs = summary["runs"]
    rows = [
        ("val_pred_mse (layout units)", lambda r: r["metrics"]["val_pred_mse"]),
        ("val_pred_mse_std (standardised)", lambda r: r["metrics"]["val_pred_mse_std"]),
        ("val_desc_ce (nats, sum over groups)", lambda r: r["metrics"]["val_desc_ce"]),
        ("val_desc_accuracy", lambda r: r["metrics"]["val_desc_accuracy"]),
        ("nav2d irreducible MSE (mean path)", lambda r: r["metrics"].get("val_mean_path_mse")),
        ("\"move right\" final x, λ = 0..4", lambda r: r["metrics"].get("extrapolation_right_final_x")),
        ("… monotonic", lambda r: r["metrics"].get("extrapolation_right_monotonic")),
        ("train / val pairs", lambda r: f"{r['train_pairs']} / {r['val_pairs']}"),
        ("train / val trajectories", lambda r: f"{r['train_trajectories']} / {r['val_trajectories']}"),
        ("best step (by val loss)", lambda r: r["best_step"]),
        ("training seconds", lambda r: r["seconds"]),
    ]
    head = "| metric | " + " | ".join(COLUMNS) + " | paper (nav2d) |\n|---|" + "---|" * (len(COLUMNS) + 1) + "\n"
    paper = {"val_pred_mse (layout units)": PAPER_MSE,
             "val_desc_ce (nats, sum over groups)": f"{PAPER_CE} (per group?)"}
    body = []
    for name, get in rows:
        cells = [_fmt(get(runs[c])) if c in runs else "–" for c in COLUMNS]
        body.append(f"| {name} | " + " | ".join(cells) + f" | {_fmt(paper.get(name))} |")
    return head + "\n".join(body) + "\n"


def stage_table(summary: dict) -> str:
    lines = ["| stage | seconds |", "|---|---|"]
    lines += [f"| {k} | {v:.1f} |" for k, v in summary["stages"].items()]
    lines.append(f"| total | {sum(summary['stages'].values()):.1f} |")
    lines += ["", "Inside the first stage, per job (on its worker):", "", "| job | data s | train s |", "|---|---|---|"]
    lines += [f"| {k} | {v['data']:.1f} | {v['train']:.1f} |" for k, v in summary.get("jobs", {}).items()]
    if "text_encoder_seconds" in summary:  # the last job: the sentence encoder's export
        lines.append(f"| text encoder (export) | – | {summary['text_encoder_seconds']:.1f} |")
    return "\n".join(lines) + "\n"


def config_table(summary: dict) -> str:
    keys = ("protocol", "trajectories", "group_size", "losses", "lambda1", "lambda2", "lr", "lr_schedule",
            "weight_decay", "epochs", "batch_size", "seed")
    lines = ["| run | " + " | ".join(keys) + " |", "|---|" + "---|" * len(keys)]
    for name in COLUMNS:
        c = summary["runs"][name]["config"]
        lines.append(f"| {name} | " + " | ".join(
            "+".join(c[k]) if k == "losses" else str(c[k]) for k in keys) + " |")
    return "\n".join(lines) + "\n"


def generalization_section(summary: dict) -> str:
    """Behaviour the models were not trained on: the leave-one-family-out matrix (when its file exists),
    the exported models per family, on Gymnasium episodes and on nav2d walk styles."""
    from training.evaluate.generalization import markdown as behaviour_markdown

    b = summary.get("behaviour", {})
    lofo = b.get("leave_one_out_file")
    head = ["Scores of anchored decoding (what the service returns; `plain` is the paper's D_tau(E_tau(tau)+E_l(f)),"
            " in `artifacts/summary.json`). Describe: all word groups right. Adjust pass: executed (reacher: tracked on "
            "the arm's dynamics (identified from MuJoCo; MuJoCo near the elbow's limit) from the caller's start; "
            "nav2d: the grid follower) and judged by the service's rule "
            "(`nudge/judging.py`). stay error: final position moved by Adjust \"stay\". D(E(τ)) final error: the "
            "bare reconstruction's. Clear pairs: those whose label a 20% shorter or longer change would keep "
            "(\"nan (0%)\": not measured in that run). Test sets are fresh groups from seeds no training run uses; below the matrix, "
            f"{b.get('budget', {}).get('test_groups', '?')} groups per family or style, at most "
            f"{b.get('budget', {}).get('limit', '?')} pairs scored each.\n"]
    if lofo is None:
        head.append("\nThe leave-one-family-out matrix is made by `python -m training generalization` (writes "
                    "`generalization.json`, which this report embeds); it has not been run for this file.\n\n")
    else:
        head.append(f"\nThe leave-one-family-out matrix comes from `python -m training generalization --preset "
                    f"{lofo['preset']} --seed {lofo['seed']}` ({lofo['seconds']:.0f} s with {lofo['workers']} "
                    f"workers), embedded from [generalization.json](generalization.json).\n\n")
    from_matrix = {k: lofo[k] for k in ("leave_one_out", "before", "unseen", "unseen_before") if lofo and k in lofo}
    return "".join(head) + behaviour_markdown({**from_matrix,
                                               **{k: v for k, v in b.items() if k != "leave_one_out_file"}})


def familiarity_section(summary: dict) -> str:
    lines = ["| model | threshold percentile | flagged: validation (held-out half) | random actions | wrong layout |",
             "|---|---|---|---|---|"]
    for key, f in summary.get("familiarity", {}).items():
        r = f["flag_rates"]
        cell = lambda k: "–" if r[k]["flagged"] is None else f"{r[k]['flagged']:.3f} (n={r[k]['n']})"
        lines.append(f"| {key} | {f['threshold_percentile']} | {cell('validation_held_out')} | "
                     f"{cell('random_actions')} | {cell('wrong_layout')} |")
    return "\n".join(lines) + "\n"


def error_prediction_section(summary: dict) -> str:
    """Each exported model's error predictor, as calibrated at export (``familiarity.error_prediction``)."""
    from training.evaluate.error_prediction import calibration_markdown

    return calibration_markdown({k: f["error_prediction"] for k, f in summary.get("familiarity", {}).items()
                                 if "error_prediction" in f})


def printed(summary: dict) -> str:
    """The plain-text results the CLI prints."""
    out = ["Results (validation sets):", protocol_table(summary),
           "Ablation (nav2d, paper protocol):", markdown([AblationRow(**r) for r in summary["ablation"]]),
           "Stage times:", stage_table(summary)]
    return "\n".join(out)


def write(path: Path, summary: dict) -> Path:
    groups = len(GROUPS)  # nav2d's word groups x and y: CE per group = CE / 2
    ex = summary["extrapolation"]
    paper_run = summary["runs"]["nav2d/paper"]
    steps_per_epoch = math.ceil(paper_run["train_pairs"] / paper_run["config"]["batch_size"])
    paper_steps = paper_run["config"]["epochs"] * steps_per_epoch
    long_steps = presets.LONG_PAPER_EPOCHS * steps_per_epoch
    text = f"""# Results

Generated by `python -m training all --preset {summary['preset']} --seed {summary['seed']}` and published by
`python -m training report --docs docs` (this file and `docs/figures/` are their output; do not edit by hand).
Every number below is measured by that run on
the machine that ran it; the paper's numbers are quoted beside ours.

## Protocols

- **paper**: the paper's protocol. 1000 pairs per domain from 2000 trajectories, 750 train / 250 validation
  pairs. nav2d pairs share a random start and go to independent random targets; a reacher pair shares its
  start and tau_2 reaches tau_1's target moved `STEP` = {STEP} m along one of 8 directions. Adam, lr 1e-4,
  lambda1 = lambda2 = 1, as in the paper. The paper gives no step count; these runs take the epochs in the
  config table (the pipeline's time budget), and where "best step" equals the run's last step below, the
  validation loss was still falling when the run stopped.
- **grouped** (the exported models): the same budget of 2000 trajectories, grouped by a shared start. nav2d:
  groups of `group_size` trajectories from one start, every ordered pair of two of them is a labelled pair.
  reacher: a start, a centre target and its 8 STEP-moved neighbours (9 episodes), giving 16 fixed-step pairs
  (centre to neighbour and back). The split is BY START GROUP, so validation behaviours start where no
  training behaviour does. Tuned: learning rate, schedule, loss weights, epochs and batch size (table below).

Labels always come from the trajectories' actual final positions on the plane.

## Metrics
{METRICS_DOC.split(chr(10), 1)[1]}
nav2d's x/y interleaving is random, so part of val_pred_mse is irreducible: the row "nav2d irreducible
MSE" is the MSE of predicting every tau_2 by the expected walk between its true start and end
(`training.evaluate.paper.nav2d_mean_path_mse`). A model that knows nothing of the interleaving cannot beat it.

## Both protocols, side by side

{protocol_table(summary)}
The paper reports val MSE {PAPER_MSE} and CE {PAPER_CE} for nav2d (no reacher numbers). The paper's CE is most
likely the mean over the two word groups: its "Without L_desc" CE is 4.09 = ln 60, the CE of a uniform
guess over one group's 60 words; our val_desc_ce sums the groups (uniform: {UNIFORM_CE:.2f}), so compare the
paper's CE with our CE / {groups}.

Extrapolation ("move right", paper Fig. 6): from the validation behaviour whose final fingertip is nearest
(-0.1, 0.1) m (grouped: {_fmt(ex['reacher/grouped']['start_final'])}, paper:
{_fmt(ex['reacher/paper']['start_final'])}), the decoded final fingertip x for lambda = 0..4 is
grouped {_fmt(ex['reacher/grouped']['final_x'])} (monotonic: {_fmt(ex['reacher/grouped']['monotonic'])}),
paper {_fmt(ex['reacher/paper']['final_x'])} (monotonic: {_fmt(ex['reacher/paper']['monotonic'])}).

## Ablation (paper Table 1), nav2d, paper protocol

Reproduced by `python -m training ablation` (and as part of `all`). Each row is one run on the same data and
seed; "Best MSE" is the lowest val_pred_mse over the run's evaluations and "CE" the val_desc_ce at that
evaluation; "Best CE" the lowest val_desc_ce and "MSE" the val_pred_mse there.

{markdown([AblationRow(**r) for r in summary['ablation']])}
![ablation curves](figures/ablation_curves.png)

The pipeline's 3-minute budget holds {paper_steps} steps per paper-protocol run, and at lr 1e-4 the runs are
still improving when they stop. The same table with {long_steps} steps (about 4 minutes with 2 workers):
`python -m training ablation --preset long --docs docs` writes [ablation_long.md](ablation_long.md).

## Behaviour the models never saw

{generalization_section(summary)}
## Familiarity

Every response says how familiar its input is (`nudge/familiarity.py`): the reconstruction error of
D_tau(E_tau(tau)), the distance to the nearest training point and the distance from the domain's own dynamics
(`Domain.consistency`), each as a percentile of half the validation behaviour; past its value at the threshold
percentile in any of them, the input is flagged. The other half of the validation behaviour, and clearly
foreign behaviour (random actions; a trajectory written in the wrong layout with the right shape, those the
layout check lets through), measure the flag at export (`training/evaluate/familiarity.py`):

{familiarity_section(summary)}
{error_prediction_section(summary)}
## Free-text feedback

How the service reads feedback as people and language models write it (the grammar, the rules for sizes,
corrections and clauses, the sentence encoder), per category of phrasing on held-out phrasings of both
domains, and whether size words order the realized change on verified reacher Adjusts: `docs/feedback.md`,
written by `python -m tools.feedback_eval`.

## Figures

- Fig. 3 equivalent, predicted vs true trajectories on validation pairs (top: grouped, bottom: paper):
  ![fig3](figures/fig3_nav2d_predictions.png)
- Fig. 4 equivalent, predicted vs true word distributions (grouped, then paper):
  ![fig4 grouped](figures/fig4_nav2d_descriptions_grouped.png)
  ![fig4 paper](figures/fig4_nav2d_descriptions_paper.png)
- Fig. 5 equivalent, one validation behaviour (unseen start) adjusted by several feedbacks:
  ![fig5](figures/fig5_nav2d_generalization.png)
- Fig. 6 equivalent, reacher extrapolation with "move right": decoded final fingertip x against lambda:
  ![fig6](figures/fig6_reacher_extrapolation.png)

## Configs

{config_table(summary)}
## Time

`python -m training all` on this machine ({summary['workers']} worker processes, one torch thread each; 1-minute
load average when it started: {summary.get('load_at_start', '?')}, on 2 cores):

{stage_table(summary)}"""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path
