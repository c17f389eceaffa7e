"""A model on the reacher's unseen behaviour families (:mod:`training.data.reacher_unseen`), pair by pair.

For each pair (tau_1, tau_2, f) the service's two answers are scored as :mod:`training.evaluate.behaviour`
scores them (anchored decoding, as served):

- **Describe** is right when D_l(E_tau(tau_2) - E_tau(tau_1)) names f in every word group;
- **Adjust** (f other than "stay") passes when the anchored tau_1 + A(D_tau(z + E_l(f)) - D_tau(z)),
  executed on the arm's dynamics (:meth:`nudge.domains.base.Domain.execute`), moves the final fingertip as
  f asks (:func:`nudge.judging.judge`) and was tracked within the domain's bound.

Every pair keeps its inputs and its outcome (:class:`PairRecords`), so a predictor of wrong answers can be
trained and scored on them; per family the shares come with the decoded behaviour's own health: how far the
rates of the change it makes disagree with its angles (``Domain.consistency``), its peak joint speed, and
how often the tracker failed to follow it.

``python -m training unseen --models artifacts`` prints the table for an exported model (:func:`run`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import torch

from nudge.anchoring import anchor
from nudge.domains import get_domain
from nudge.judging import judge
from training.data.pairs import Pairs
from training.data.reacher_unseen import UNSEEN, unseen_pairs
from training.evaluate.correction import Networks, corrected_pass

GROUPS = 9
"""Fresh groups per family (17 pairs each)."""
LIMIT = 150
"""Most pairs scored per family."""


@dataclass(frozen=True)
class PairRecords:
    """One row per scored pair, in family order."""
    # (n,) the family of each pair
    family: np.ndarray
    # (n, 51, 4) tau_1, physical units
    first: np.ndarray
    # (n, 51, 4) tau_2
    second: np.ndarray
    # (n, groups) the feedback f that takes tau_1 to tau_2 (word indices)
    label: np.ndarray
    # (n, groups) what Describe named
    described: np.ndarray
    # (n,) Describe named f in every group
    describe_ok: np.ndarray
    # (n,) f is "stay" (no Adjust is scored for it)
    stay: np.ndarray
    # (n,) the executed Adjust passed the service's check (False where stay)
    adjust_ok: np.ndarray
    # (n, 51, 4) the anchored Adjust the service returns
    adjusted: np.ndarray
    # (n,) the tracker's joint RMSE (rad) executing it
    tracking_rmse: np.ndarray
    # (n,) the Adjust passed as a verified call answers it: the first decoding, or its correction in
    # execution where it failed (training.evaluate.correction; False where stay)
    corrected_ok: np.ndarray

    def of(self, family: str) -> "PairRecords":
        m = self.family == family
        return PairRecords(**{k: v[m] for k, v in asdict(self).items()})


@dataclass(frozen=True)
class FamilyScores:
    # pairs scored
    pairs: int
    # share of pairs Describe names right
    describe_accuracy: float
    # share of Adjusts that pass the service's check
    adjust_pass: float
    # share of Adjusts the tracker did not follow within the domain's bound
    tracking_failures: float
    # median RMS (rad/s) of the change's rates against its angles' change (Domain.consistency of the
    # returned trajectory minus tau_1: what the model adds, tau_1 being the caller's own)
    median_inconsistency: float
    # largest joint speed (rad/s) of any returned trajectory
    peak_speed: float
    # share of Adjusts that pass as a verified call answers them (a failed first decoding corrected in
    # execution); NaN in results written before it
    adjust_pass_corrected: float = float("nan")

    def to_json(self) -> dict:
        return asdict(self)


@torch.no_grad()
def score_pairs(model, pairs: Pairs, family: str, limit: int = LIMIT, seed: int = 0) -> PairRecords:
    """Describe and the anchored, executed Adjust of up to ``limit`` pairs of one family."""
    domain = get_domain("reacher")
    vocab = domain.vocab
    rng = np.random.default_rng(seed)
    p = pairs.subset(np.sort(rng.choice(len(pairs), size=min(limit, len(pairs)), replace=False)))
    tau1, tau2 = p.trajectories[p.first], p.trajectories[p.second]
    z1 = model.trajectory_encoder(torch.from_numpy(tau1))
    z2 = model.trajectory_encoder(torch.from_numpy(tau2))
    described = vocab.argmax(model.feedback_decoder(z2 - z1).numpy())
    v = model.feedback_encoder(torch.from_numpy(vocab.bag_of_words(p.labels)))
    recon, moved = model.trajectory_decoder(z1).numpy(), model.trajectory_decoder(z1 + v).numpy()
    adjusted = anchor(domain.layout, tau1, recon, moved)
    stay_label = domain.label_of_displacement(np.zeros(2))
    stay = np.array([tuple(int(x) for x in lab) == stay_label for lab in p.labels])
    executed = domain.execute_many(adjusted)
    adjust_ok, corrected_ok = np.zeros(len(p), bool), np.zeros(len(p), bool)
    networks = Networks(model, domain)
    for k, ex in enumerate(executed):
        if not stay[k]:
            label = tuple(int(x) for x in p.labels[k])
            j = judge(domain, ex.final - domain.reference_final(tau1[k]), label, 1.0)
            adjust_ok[k] = j.ok and domain.tracked(ex)
            corrected_ok[k] = adjust_ok[k] or corrected_pass(networks, tau1[k], z1[k].numpy(), label)
    return PairRecords(np.array([family] * len(p)), tau1, tau2, p.labels.copy(), described,
                       (described == p.labels).all(axis=1), stay, adjust_ok, adjusted,
                       np.array([ex.rmse for ex in executed]), corrected_ok)


def summarize(records: PairRecords) -> FamilyScores:
    domain = get_domain("reacher")
    moves = ~records.stay
    rates = [domain.layout.column(f.name) for f in domain.layout.fields if f.rate_of]
    return FamilyScores(
        pairs=len(records.family), describe_accuracy=float(records.describe_ok.mean()),
        adjust_pass=float(records.adjust_ok[moves].mean()) if moves.any() else float("nan"),
        tracking_failures=float((records.tracking_rmse[moves] > domain.tracking_rmse_max).mean())
        if moves.any() else float("nan"),
        median_inconsistency=float(np.median(domain.consistency(records.adjusted - records.first))),
        peak_speed=float(np.abs(records.adjusted[..., rates]).max()),
        adjust_pass_corrected=float(records.corrected_ok[moves].mean()) if moves.any() else float("nan"))


def score_unseen(model, families: tuple[str, ...] = tuple(UNSEEN), groups: int = GROUPS, limit: int = LIMIT,
                 seed: int = 0) -> tuple[dict[str, FamilyScores], PairRecords]:
    """Per-family scores and every pair's record of ``model`` on fresh groups of the unseen families."""
    per = [score_pairs(model, unseen_pairs(f, groups, seed), f, limit, seed) for f in families]
    records = PairRecords(**{k: np.concatenate([asdict(r)[k] for r in per]) for k in asdict(per[0])})
    return {f: summarize(r) for f, r in zip(families, per)}, records


def overall(records: PairRecords) -> FamilyScores:
    """The scores of all pairs together."""
    return summarize(records)


def markdown(scores: dict[str, FamilyScores], total: FamilyScores | None = None) -> str:
    out = ["| unseen family | pairs | Describe acc. | Adjust pass | verified Adjust, corrected | tracking failures | "
           "median rate inconsistency rad/s | peak speed rad/s |\n|---|---|---|---|---|---|---|---|\n"]
    rows = list(scores.items()) + ([("all", total)] if total is not None else [])
    for name, s in rows:
        out.append(f"| {name} | {s.pairs} | {s.describe_accuracy:.3f} | {s.adjust_pass:.3f} | "
                   f"{s.adjust_pass_corrected:.3f} | "
                   f"{s.tracking_failures:.3f} | {s.median_inconsistency:.3f} | {s.peak_speed:.1f} |\n")
    return "".join(out)


def run(directory, json_path=None, before=None, docs=None) -> str:
    """``python -m training unseen``: the exported model in ``directory`` (and the one in ``before``, when
    given) on every unseen family; returns the tables, writes the scores to ``json_path`` and the page
    ``docs/unseen.md`` when given."""
    import json
    from pathlib import Path

    from training.evaluate.served_model import ServedModel

    runs = {}
    for name, d in (("now", directory), ("before", before)):
        if d is None:
            continue
        model = ServedModel(Path(d))
        scores, records = score_unseen(model)
        runs[name] = {"model_version": model.manifest.model_version, "directory": str(d), "groups": GROUPS,
                      "limit": LIMIT, "families": {f: s.to_json() for f, s in scores.items()},
                      "all": overall(records).to_json()}
    if json_path is not None:
        Path(json_path).write_text(json.dumps(runs, indent=2) + "\n")
    text = page(runs, before is not None)
    if docs is not None:
        Path(docs).mkdir(parents=True, exist_ok=True)
        (Path(docs) / "unseen.md").write_text(text)
    return text


def page(runs: dict, with_before: bool) -> str:
    """docs/unseen.md: the tables of each scored export."""
    cmd = "python -m training unseen --models MODELS" + (" --before-models BEFORE" if with_before else "") + \
        " --docs docs"
    out = ["# Reacher behaviour no training run sees\n\n",
           f"Generated by `{cmd}` (do not edit by hand). The eleven evaluation-only families of "
           "`training/data/reacher_unseen.py` (none is a training family; `TrainConfig` rejects their names), "
           f"{GROUPS} fresh groups each, at most {LIMIT} pairs scored per family, answers as served (anchored "
           "decoding) and Adjust executed on the arm's dynamics and judged by the service's rule. Rate "
           "inconsistency: `Domain.consistency` of the change the answer makes (its rates against its "
           "angles). Tracking failures: Adjusts the tracker did not follow within 0.05 rad RMSE. Verified "
           "Adjust, corrected: as a verified call answers, a first decoding that fails corrected in execution "
           "by the service's loop (`nudge.realization.correct`); the columns beside it are the first decoding's.\n"]
    for name, r in runs.items():
        title = "The exported model" if name == "now" else "Before: the earlier export"
        out.append(f"\n## {title} ({r['model_version']})\n\n")
        out.append(markdown({f: FamilyScores(**s) for f, s in r["families"].items()}, FamilyScores(**r["all"])))
    return "".join(out)
