"""Fitting and scoring the error predictor (:mod:`nudge.error_prediction`) on answers the model gave.

An *answer* is what the service returns for one pair (tau_1, tau_2, f), as it serves it:

- **Describe** of (tau_1, tau_2) is wrong when D_l(E_tau(tau_2) - E_tau(tau_1)) misses f in any word group;
- **Adjust** of tau_1 by f (anchored decoding, λ 1) fails when its execution fails the service's check
  (:func:`nudge.judging.judge` and the domain's tracking bound), as in :mod:`training.evaluate.behaviour`.
  "stay" is not an Adjust here (nothing to move).

At export the predictor is fitted on the validation pairs' answers (never the training pairs): a 5-fold
cross-fit gives every calibration answer a probability from a model that did not see it, which sets the
2% false-alarm threshold and measures the AUROC and flag rate Info states; the served model is then
fitted on all of them. The leave-one-family-out job does the same without the held-out family and scores
that family's answers with it.

Before/after: ``baseline`` is the familiarity flag the service had before (any measure past its
threshold; for Describe, either input), its score the largest of the measures' percentiles.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from nudge.anchoring import anchor
from nudge.domains import get_domain
from nudge.error_prediction import (FALSE_ALARM_RATE, KINDS, ErrorPredictor, adjust_features, auroc,
                                    describe_features, fit_logistic, threshold_for)
from nudge.familiarity import Calibration, score as familiarity_score
from nudge.judging import judge
from training.data.pairs import Pairs

FOLDS = 5
"""Folds of the cross-fit that measures the calibration."""
CALIBRATION_LIMIT = 1500
"""Most validation pairs answered at export (each Adjust is an execution: the pipeline's time)."""


@dataclass(frozen=True, eq=False)
class Answers:
    """One kind's answers: features, outcome, family, and the old familiarity flag for comparison."""
    # (n, k) the predictor's features
    features: np.ndarray
    # (n,) bool: the answer was wrong (Describe) or failed verification (Adjust)
    wrong: np.ndarray
    # (n,) the behaviour (family, walk style) of each answer's pair
    family: np.ndarray
    # (n,) bool: the familiarity flag fired (any measure past its threshold)
    baseline_flag: np.ndarray
    # (n,) the largest familiarity percentile: the old flag as a score
    baseline_score: np.ndarray

    def __len__(self) -> int:
        return len(self.wrong)

    def subset(self, mask: np.ndarray) -> "Answers":
        return Answers(self.features[mask], self.wrong[mask], self.family[mask], self.baseline_flag[mask],
                       self.baseline_score[mask])

    @staticmethod
    def join(parts: list["Answers"]) -> "Answers":
        return Answers(*(np.concatenate([getattr(p, k) for p in parts]) for k in
                         ("features", "wrong", "family", "baseline_flag", "baseline_score")))


def _np(module, x: np.ndarray) -> np.ndarray:
    return module(torch.from_numpy(np.ascontiguousarray(x, np.float32))).numpy()


def _percentile(f) -> float:
    return max(f.reconstruction_percentile, f.nearest_percentile, f.consistency_percentile)


@torch.no_grad()
def answers(model, domain_name: str, calibration: Calibration, pairs: Pairs, *, limit: int = CALIBRATION_LIMIT,
            seed: int = 0) -> dict[str, Answers]:
    """The model's Describe and Adjust answers on up to ``limit`` of ``pairs``, with their features."""
    if hasattr(model, "eval"):  # a torch JointModel; an exported one (ServedModel) has nothing to switch
        model.eval()
    domain = get_domain(domain_name)
    vocab = domain.vocab
    rng = np.random.default_rng([seed, 19])
    idx = np.sort(rng.choice(len(pairs), size=min(limit, len(pairs)), replace=False))
    p = pairs.subset(idx)
    tau1, tau2 = p.trajectories[p.first], p.trajectories[p.second]
    family = np.array(p.kinds)[p.kind]
    z1, z2 = _np(model.trajectory_encoder, tau1), _np(model.trajectory_encoder, tau2)
    r1, r2 = _np(model.trajectory_decoder, z1), _np(model.trajectory_decoder, z2)
    f1 = familiarity_score(calibration, tau1, r1, z1, domain.consistency(tau1))
    f2 = familiarity_score(calibration, tau2, r2, z2, domain.consistency(tau2))
    probs = _np(model.feedback_decoder, z2 - z1)
    named = vocab.argmax(probs)
    describe = Answers(
        describe_features(domain, calibration, f1, f2, probs, tau1, tau2, r1, r2),
        ~(named == p.labels).all(axis=1), family,
        np.array([not (a.familiar and b.familiar) for a, b in zip(f1, f2)]),
        np.array([max(_percentile(a), _percentile(b)) for a, b in zip(f1, f2)]))
    # Adjust: every pair whose feedback is a move
    stay = domain.label_of_displacement(np.zeros(2))
    move = np.array([tuple(int(x) for x in lab) != stay for lab in p.labels])
    labels = p.labels[move]
    t, z, r = tau1[move], z1[move], r1[move]
    after = z + _np(model.feedback_encoder, vocab.bag_of_words(labels))
    decoded_to = _np(model.trajectory_decoder, after)
    returned = np.stack([anchor(domain.layout, t[i], r[i], decoded_to[i]) for i in range(len(t))]).reshape(t.shape)
    fam = [f for f, m in zip(f1, move) if m]
    executions = domain.execute_many(returned) if len(returned) else []
    failed = np.array([not (judge(domain, ex.final - domain.reference_final(t[i]), tuple(labels[i]), 1.0).ok
                            and domain.tracked(ex)) for i, ex in enumerate(executions)], bool)
    adjust = Answers(
        adjust_features(domain, calibration, fam, t, decoded_to, returned,
                        _np(model.trajectory_encoder, returned) if len(returned) else z, z, after,
                        [tuple(lab) for lab in labels], np.ones(len(t))).reshape(len(t), -1),
        failed, family[move], np.array([not f.familiar for f in fam], bool),
        np.array([_percentile(f) for f in fam]))
    return {"describe": describe, "adjust": adjust}


def cross_fit(a: Answers, folds: int = FOLDS, seed: int = 0) -> np.ndarray:
    """(n,) each answer's P(wrong) from a model fitted on the other folds."""
    out = np.zeros(len(a))
    fold = np.random.default_rng([seed, 23]).permutation(len(a)) % max(1, min(folds, len(a)))
    for k in np.unique(fold):
        rest = fold != k
        if rest.sum() == 0:
            rest = np.ones(len(a), bool)
        out[fold == k] = fit_logistic(a.features[rest], a.wrong[rest]).probability(a.features[fold == k])
    return out


def _finite(v: float) -> float | None:
    return None if v != v else float(v)


def calibrate(answers_by_kind: dict[str, Answers], seed: int = 0) -> tuple[ErrorPredictor, dict]:
    """-> the served predictor (fitted on all the answers) and the manifest's ``error_prediction`` entry:
    per kind the cross-fitted AUROC, the threshold, the false-alarm and flag rates at it, counts."""
    parts, entry = {}, {"false_alarm_target": FALSE_ALARM_RATE, "folds": FOLDS}
    for kind in KINDS:
        a = answers_by_kind[kind]
        held = cross_fit(a, seed=seed)
        threshold = threshold_for(held[~a.wrong])
        flagged = held > threshold
        parts[kind] = fit_logistic(a.features, a.wrong)
        parts[f"{kind}_threshold"] = threshold
        entry[kind] = {"answers": len(a), "wrong": int(a.wrong.sum()), "auroc": _finite(auroc(held, a.wrong)),
                       "threshold": threshold,
                       "false_alarm_rate": _finite(flagged[~a.wrong].mean()) if (~a.wrong).any() else None,
                       "flag_rate": _finite(flagged.mean()) if len(a) else None,
                       "wrong_flagged": _finite(flagged[a.wrong].mean()) if a.wrong.any() else None}
    return ErrorPredictor(**parts), entry


def rates(wrong: np.ndarray, flagged: np.ndarray, score: np.ndarray) -> dict:
    """A set of answers: count, wrong share, AUROC of ``score``, flag rate, false alarms (right answers
    flagged), wrong answers flagged, and wrong-and-not-flagged (as a share of all the answers)."""
    wrong, flagged = np.asarray(wrong, bool), np.asarray(flagged, bool)
    n = len(wrong)
    share = (lambda m: float(m.mean()) if len(m) else None)
    return {"n": n, "wrong": share(wrong), "auroc": _finite(auroc(score, wrong)), "flagged": share(flagged),
            "false_alarm": share(flagged[~wrong]), "wrong_flagged": share(flagged[wrong]),
            "wrong_not_flagged": share(wrong & ~flagged)}


def evaluate(predictor: ErrorPredictor, answers_by_kind: dict[str, Answers]) -> dict:
    """Per kind, overall and per family: the predictor's rates and the old familiarity flag's."""
    out = {}
    for kind in KINDS:
        a = answers_by_kind[kind]
        p, flagged = predictor.predict(kind, a.features) if len(a) else (np.zeros(0), np.zeros(0, bool))
        groups = {"all": np.ones(len(a), bool), **{str(f): a.family == f for f in np.unique(a.family)}}
        out[kind] = {g: {"predictor": rates(a.wrong[m], flagged[m], p[m]),
                         "familiarity_flag": rates(a.wrong[m], a.baseline_flag[m], a.baseline_score[m])}
                     for g, m in groups.items()}
    # both kinds together: every answer counted once
    p_all, f_all, w_all, bf_all, bs_all = [], [], [], [], []
    for kind in KINDS:
        a = answers_by_kind[kind]
        if len(a):
            p, flagged = predictor.predict(kind, a.features)
            p_all.append(p), f_all.append(flagged), w_all.append(a.wrong)
            bf_all.append(a.baseline_flag), bs_all.append(a.baseline_score)
    if w_all:
        w = np.concatenate(w_all)
        out["answers"] = {"predictor": rates(w, np.concatenate(f_all), np.concatenate(p_all)),
                          "familiarity_flag": rates(w, np.concatenate(bf_all), np.concatenate(bs_all))}
    return out


def _pct(v) -> str:
    return "–" if v is None else f"{100 * v:.1f}%"


def _num(v) -> str:
    return "–" if v is None else f"{v:.3f}"


def _cells(a: dict, b: dict) -> str:
    """A predictor's rates beside the familiarity flag's, ``a | b`` per column."""
    return (f"{a['n']} | {_pct(a['wrong'])} | {_num(a.get('auroc'))} / {_num(b.get('auroc'))} | "
            f"{_pct(a['flagged'])} / {_pct(b['flagged'])} | {_pct(a['false_alarm'])} / {_pct(b['false_alarm'])} | "
            f"{_pct(a['wrong_flagged'])} / {_pct(b['wrong_flagged'])} | "
            f"{_pct(a['wrong_not_flagged'])} / {_pct(b['wrong_not_flagged'])} |")


HEAD = ("| {what} | answers | wrong | AUROC | flagged | false alarms | wrong flagged | wrong and not flagged |\n"
        "|---|---|---|---|---|---|---|---|\n")


def markdown(rows: dict[str, dict], what: str = "held out") -> str:
    """``rows``: name -> :func:`evaluate`'s result. A table per kind, and one of all answers, each cell
    ``predictor / familiarity flag``, with the rows pooled at the end."""
    out = []
    evaluations = list(rows.values())
    for kind, title in (("describe", "a wrong Describe"), ("adjust", "a failed Adjust"), ("answers", "any wrong answer")):
        out += [f"\n**Predicting {title}** (each cell: the error predictor / the familiarity flag before it)\n\n",
                HEAD.format(what=what)]
        for name, ev in rows.items():
            if kind in ev:
                r = ev[kind]["all"] if kind in KINDS else ev[kind]
                out.append(f"| {name} | " + _cells(r["predictor"], r["familiarity_flag"]) + "\n")
        if len(evaluations) > 1:
            a, b = pooled(evaluations)[kind], pooled(evaluations, "familiarity_flag")[kind]
            out.append("| **all pooled** | " + _cells(a, b) + "\n")
    return "".join(out)


def held_out_markdown(rows: list[dict]) -> str:
    """The leave-one-family-out rows' error prediction: each family's answers scored by the predictor its
    run calibrated on its own validation answers (families seen, starts unseen)."""
    return ("\n### Error prediction, leave one family out (reacher)\n\n"
            "Each row: the run trained without the family calibrates the error predictor on its validation "
            "answers (`training/evaluate/error_prediction.py`: 5-fold cross-fit, the threshold at a 2% false-alarm "
            "rate on right answers) and scores the held-out family's answers with it. *Wrong and not flagged* is "
            "a share of all that row's answers. Beside each figure, the familiarity flag the service had before "
            "(any measure past its threshold; its AUROC ranks by the largest percentile).\n"
            + markdown({r["family"]: r["error_prediction"]["held_out"] for r in rows}))


def held_out(model, domain_name: str, train_pairs: Pairs, val_pairs: Pairs, test: Pairs, *, limit: int,
             seed: int = 0) -> dict:
    """A run's predictor calibrated as export does (familiarity, then the validation answers), scored on
    the answers to ``test`` (behaviour the run never saw): ``{"calibration": ..., "held_out": evaluate(...)}``."""
    from training.evaluate.familiarity import calibrate as calibrate_familiarity

    c, _ = calibrate_familiarity(model, domain_name, train_pairs.trajectories[train_pairs.used_trajectories()],
                                 val_pairs.trajectories[val_pairs.used_trajectories()], seed)
    predictor, entry = calibrate(answers(model, domain_name, c, val_pairs, seed=seed), seed)
    return {"calibration": entry, "held_out": evaluate(predictor, answers(model, domain_name, c, test, limit=limit,
                                                                          seed=seed))}


def pooled(evaluations: list[dict], who: str = "predictor") -> dict:
    """Several :func:`evaluate` results (e.g. every held-out family's) as one: each kind's and all answers'
    counts added up; AUROC is not poolable across predictors and is left out."""
    out = {}
    for key in (*KINDS, "answers"):
        parts = [(e[key]["all"] if key in KINDS else e[key])[who] for e in evaluations if key in e]
        n = sum(p["n"] for p in parts)

        def total(name: str, of: str | None = None) -> float | None:
            # a share of all answers, or of the wrong (``of="wrong"``) or right answers
            num = sum((p[name] or 0.0) * p["n"] * (1.0 if of is None else (p["wrong"] or 0.0) if of == "wrong"
                                                   else 1.0 - (p["wrong"] or 0.0)) for p in parts)
            den = sum(p["n"] * (1.0 if of is None else (p["wrong"] or 0.0) if of == "wrong"
                                else 1.0 - (p["wrong"] or 0.0)) for p in parts)
            return num / den if den else None

        out[key] = {"n": n, "wrong": total("wrong"), "flagged": total("flagged"),
                    "false_alarm": total("false_alarm", "right"), "wrong_flagged": total("wrong_flagged", "wrong"),
                    "wrong_not_flagged": total("wrong_not_flagged")}
    return out


def calibration_markdown(entries: dict[str, dict]) -> str:
    """``entries``: model -> its manifest's ``error_prediction`` entry. What Info states, per kind."""
    if not entries:
        return ""
    out = ["Every Adjust and Describe answer also carries P(the answer is wrong) from the error predictor "
           "(`nudge/error_prediction.py`), flagged past a threshold set for a 2% false-alarm rate on held-out "
           "right answers. Fitted at export on the validation pairs' answers; the figures are 5-fold cross-fitted "
           "(each answer scored by a model that did not see it), as Info states them. On behaviour no training run "
           "saw, per family: [error_prediction.md](error_prediction.md) (`python -m tools.error_eval`).\n\n",
           "| model | answer | answers | wrong | AUROC | threshold | false alarms | flagged | wrong flagged |\n"
           "|---|---|---|---|---|---|---|---|---|\n"]
    for model, e in entries.items():
        for kind in KINDS:
            k = e[kind]
            out.append(f"| {model} | {kind} | {k['answers']} | {k['wrong']} | {_num(k['auroc'])} | "
                       f"{k['threshold']:.3f} | {_pct(k['false_alarm_rate'])} | {_pct(k['flag_rate'])} | "
                       f"{_pct(k['wrong_flagged'])} |\n")
    return "".join(out)
