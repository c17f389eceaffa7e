"""Will this answer be wrong? A calibrated probability per Describe and per Adjust, from what the service
has at call time (numpy only, no torch).

Familiarity (:mod:`nudge.familiarity`) says how far an input is from the training data; that is not the
same as whether the answer on it is wrong (an input the model reads fine may still be decoded into a
motion the robot cannot follow, and a typical-looking one into a move too small). The predictor reads the
familiarity measures together with the answer's own warning signs:

- **Describe** (a wrong description): the familiarity of both inputs, the feedback decoder's margin and
  confidence, whether the change of the two reconstructions D_tau(E_tau(.)) names the same words as the
  description (the model's two decoders agreeing), whether the measured change of the inputs sits near
  an edge of its label (20% shorter or longer would change it: people would describe it either way), and
  whether the measured change itself names other words than the description (the answer checked against
  the inputs' own final positions, as a verified Adjust is checked against its execution; the answer keeps
  the model's words and states the measured change beside them).
- **Adjust** (a failed verification): the familiarity of the input, the returned trajectory's consistency
  with the domain's dynamics (rates against positions: what the tracker cannot follow), its fastest rate
  against the layout's bound, the size of the anchoring's correction, the cycle error |E_tau(returned) -
  (z + v)| against |v|, and the judging rule applied to the returned trajectory's own final position
  (does the plan itself move as asked?).

Each kind is a logistic regression on standardised features, fitted at export on held-out answers (the
validation pairs, never the training pairs: ``training.evaluate.error_prediction``), with a threshold set
so that :data:`FALSE_ALARM_RATE` of the held-out right answers are flagged. The arrays live in
:data:`ERROR_PREDICTOR` beside the manifest, which hashes it; the calibration's figures are in the
manifest's ``error_prediction`` entry (inside ``familiarity``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from nudge.errors import ArtifactError
from nudge.familiarity import MEASURES
from nudge.judging import judge, judge_rows

ERROR_PREDICTOR = "error_predictor.npz"
"""The predictor's arrays, beside a domain's manifest."""
FALSE_ALARM_RATE = 0.02
"""Share of held-out right answers the flag is allowed to fire on; the threshold is set to it."""
KINDS = ("describe", "adjust")
DESCRIBE_FEATURES = ("reconstruction", "nearest", "consistency", "margin", "log_confidence",
                     "decoders_disagree", "near_label_edge", "measured_disagrees")
"""Describe's features, in order: the familiarity measures (the worse of the two inputs, each as
log(1 + value / threshold)), the smallest top-1 minus top-2 probability of any word group, the log of
the answer's confidence, 1 when the reconstructions' change names other words, 1 when the measured change
is near an edge of its label (20% shorter or longer would change it: people would describe it either way),
1 when the measured change names other words than the answer."""
ADJUST_FEATURES = ("reconstruction", "nearest", "consistency", "returned_consistency", "fastest_rate",
                   "anchoring", "cycle", "plan_fails", "plan_angle", "plan_along")
"""Adjust's features, in order: the input's familiarity measures (log(1 + value / threshold)), the returned
trajectory's dynamics consistency (the same scale), its largest |rate| over the layout's bound, the RMS
standardised anchoring correction, the cycle error over |v|, 1 when the judging rule fails the returned
trajectory's own final change, that change's angle to the asked direction over 45°, and its component
along the asked direction over the least that passes (clipped to [-3, 3])."""
FEATURES = {"describe": DESCRIBE_FEATURES, "adjust": ADJUST_FEATURES}
CLIP = 8.0
"""Standardised features are clipped to ±CLIP: an input far outside the calibration's range reads as
very far, not as an overflow."""


@dataclass(frozen=True, eq=False)
class Logistic:
    """P(wrong) = sigmoid(bias + weights . clip((x - mean) / scale))."""
    # (k,) feature means of the fitting set
    mean: np.ndarray
    # (k,) their standard deviations (1 where a feature was constant)
    scale: np.ndarray
    # (k,) weights on the standardised features
    weights: np.ndarray
    bias: float

    def probability(self, x: np.ndarray) -> np.ndarray:
        """(n, k) features -> (n,) probabilities."""
        z = np.clip((np.asarray(x, np.float64) - self.mean) / self.scale, -CLIP, CLIP)
        return 1.0 / (1.0 + np.exp(-(z @ self.weights + self.bias)))


def fit_logistic(x: np.ndarray, wrong: np.ndarray, l2: float = 1.0, iterations: int = 50) -> Logistic:
    """Newton's method on the summed log-loss plus ``l2``/2 |w|^2 on the standardised weights, and a
    1000 times lighter term on the bias (so that with no wrong answer at all, or only wrong ones, the bias
    stays finite). ``x`` (n, k), ``wrong`` (n,) bool."""
    x = np.asarray(x, np.float64)
    y = np.asarray(wrong, np.float64)
    n, k = x.shape
    if n == 0:
        raise ValueError("no answers to fit the error predictor on")
    mean = x.mean(0)
    scale = x.std(0)
    scale[scale < 1e-9] = 1.0
    z = np.hstack([np.clip((x - mean) / scale, -CLIP, CLIP), np.ones((n, 1))])  # (n, k + 1)
    penalty = np.full(k + 1, l2)
    penalty[-1] = 1e-3 * l2
    theta = np.zeros(k + 1)
    for _ in range(iterations):
        p = 1.0 / (1.0 + np.exp(-(z @ theta)))
        grad = z.T @ (p - y) + penalty * theta
        hess = (z * (p * (1 - p))[:, None]).T @ z + np.diag(penalty)
        step = np.linalg.solve(hess, grad)
        theta -= step
        if np.abs(step).max() < 1e-8:
            break
    return Logistic(mean, scale, theta[:-1].copy(), float(theta[-1]))


def auroc(scores: np.ndarray, wrong: np.ndarray) -> float:
    """P(a wrong answer's score > a right one's), ties counted half (Mann-Whitney); NaN without both."""
    s = np.asarray(scores, np.float64)
    w = np.asarray(wrong, bool)
    pos, neg = s[w], np.sort(s[~w])
    if len(pos) == 0 or len(neg) == 0:
        return float("nan")
    below = np.searchsorted(neg, pos, side="left")
    at_or_below = np.searchsorted(neg, pos, side="right")
    return float((below + at_or_below).sum() / (2.0 * len(pos) * len(neg)))


def threshold_for(scores_of_right: np.ndarray, rate: float = FALSE_ALARM_RATE) -> float:
    """The least threshold that flags (score > threshold) at most ``rate`` of the right answers' scores."""
    s = np.sort(np.asarray(scores_of_right, np.float64))
    if len(s) == 0:
        return 0.5
    allowed = int(math.floor(rate * len(s)))  # right answers the flag may fire on
    return float(s[len(s) - 1 - allowed])


@dataclass(frozen=True, eq=False)
class ErrorPredictor:
    """Both kinds' models and flag thresholds, loaded from :data:`ERROR_PREDICTOR`."""
    describe: Logistic
    describe_threshold: float
    adjust: Logistic
    adjust_threshold: float

    def predict(self, kind: str, features: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(n, k) features of ``kind`` -> (n,) P(wrong) and (n,) flagged (P above the threshold)."""
        p = getattr(self, kind).probability(features)
        return p, p > getattr(self, f"{kind}_threshold")

    def save(self, path: Path) -> None:
        arrays = {}
        for kind in KINDS:
            m = getattr(self, kind)
            arrays.update({f"{kind}_mean": m.mean, f"{kind}_scale": m.scale, f"{kind}_weights": m.weights,
                           f"{kind}_bias": np.float64(m.bias),
                           f"{kind}_threshold": np.float64(getattr(self, f"{kind}_threshold")),
                           f"{kind}_features": np.array(FEATURES[kind])})
        np.savez(path, **arrays)

    @classmethod
    def load(cls, path: Path) -> "ErrorPredictor":
        """Raises ArtifactError naming the problem: unreadable, another build's features, not finite."""
        try:
            with np.load(path, allow_pickle=False) as f:
                parts = {}
                for kind in KINDS:
                    names = tuple(str(n) for n in f[f"{kind}_features"])
                    if names != FEATURES[kind]:
                        raise ArtifactError(f"{path}: {kind} features are {names}; this build computes "
                                            f"{FEATURES[kind]}; re-export the model")
                    m = Logistic(f[f"{kind}_mean"].astype(np.float64), f[f"{kind}_scale"].astype(np.float64),
                                 f[f"{kind}_weights"].astype(np.float64), float(f[f"{kind}_bias"]))
                    k = len(names)
                    if m.mean.shape != (k,) or m.scale.shape != (k,) or m.weights.shape != (k,):
                        raise ArtifactError(f"{path}: {kind} arrays have shapes {m.mean.shape}, {m.scale.shape}, "
                                            f"{m.weights.shape}; expected ({k},) each")
                    t = float(f[f"{kind}_threshold"])
                    values = np.concatenate([m.mean, m.scale, m.weights, [m.bias, t]])
                    if not np.isfinite(values).all() or not (m.scale > 0).all():
                        raise ArtifactError(f"{path}: {kind} holds non-finite values or a scale <= 0")
                    parts[kind], parts[f"{kind}_threshold"] = m, t
        except ArtifactError:
            raise
        except Exception as e:  # missing, truncated, a missing key, not an npz at all
            raise ArtifactError(f"{path} is not a readable error predictor: {e}") from None
        return cls(**parts)


# --- the features, shared by the service and the fit -----------------------------------------------


def _ratio(values, threshold) -> np.ndarray:
    """log(1 + value / threshold): 0 for nothing, log 2 at the familiarity threshold; a NaN or an infinite
    value counts as 1e6 (very far), a negative one as 0. ``threshold``: a float, or one per column."""
    v = np.maximum(np.asarray(values, np.float64), 0.0)  # NaN stays NaN, -inf becomes 0
    v = np.where(np.isfinite(v), v, 1e6)
    return np.log1p(v / np.maximum(np.asarray(threshold, np.float64), 1e-9))


def _measures(familiarities) -> list[tuple[float, float, float]]:
    """Each Familiarity's three measures, in the order of MEASURES."""
    return [(f.reconstruction_error, f.nearest_distance, f.consistency_error) for f in familiarities]


def _thresholds(calibration) -> list[float]:
    """The calibration's threshold of each of MEASURES."""
    return [calibration.threshold(k) for k in MEASURES]


def familiarity_features(calibration, familiarities) -> np.ndarray:
    """(n, 3): each Familiarity's three measures as log(1 + value / threshold)."""
    return _ratio(np.array(_measures(familiarities), np.float64).reshape(-1, 3), _thresholds(calibration))


def describe_features(domain, calibration, familiarity_before, familiarity_after, probabilities: np.ndarray,
                      before: np.ndarray, after: np.ndarray, recon_before: np.ndarray, recon_after: np.ndarray
                      ) -> np.ndarray:
    """(n, len(DESCRIBE_FEATURES)) for n pairs: Familiarity lists, D_l's (n, V) probabilities, the (n, T, S)
    inputs and their reconstructions."""
    fam = np.maximum(familiarity_features(calibration, familiarity_before),
                     familiarity_features(calibration, familiarity_after))
    probs = np.asarray(probabilities, np.float64).reshape(len(fam), -1)
    vocab = domain.vocab
    margins, confidences = [], []
    for sl in vocab.slices:
        top = np.sort(probs[:, sl], axis=1)
        margins.append(top[:, -1] - top[:, -2])
        confidences.append(np.log(np.maximum(top[:, -1], 1e-12)))
    named = vocab.argmax(probs)  # (n, groups)
    measured = domain.final_position(after) - domain.final_position(before)  # (n, 2)
    recon_change = domain.final_position(recon_after) - domain.final_position(recon_before)
    disagree, edge, measured_disagrees = [], [], []
    for i in range(len(fam)):
        said = tuple(int(k) for k in named[i])
        disagree.append(float(domain.label_of_displacement(recon_change[i]) != said))
        own = domain.label_of_displacement(measured[i])
        edge.append(float(domain.label_of_displacement(0.8 * measured[i]) != own
                          or domain.label_of_displacement(1.2 * measured[i]) != own))
        measured_disagrees.append(float(own != said))
    return np.column_stack([fam, np.min(margins, axis=0), np.sum(confidences, axis=0), disagree, edge,
                            measured_disagrees])


def adjust_features(domain, calibration, familiarity, tau: np.ndarray, decoded_to: np.ndarray,
                    returned: np.ndarray, cycle_point: np.ndarray, point_before: np.ndarray,
                    point_after: np.ndarray, labels, scales, returned_consistency: np.ndarray | None = None
                    ) -> np.ndarray:
    """(n, len(ADJUST_FEATURES)) for n Adjusts: Familiarity list, (n, T, S) inputs, D_tau(z + v), the
    returned trajectories, E_tau(returned) (n, D), z and z + v (n, D), each one's label and λ;
    ``returned_consistency``: ``domain.consistency(returned)`` when the caller has it (computed here if not)."""
    tau, returned = np.asarray(tau, np.float64), np.asarray(returned, np.float64)
    n = len(tau)
    out = np.empty((n, len(ADJUST_FEATURES)))
    if returned_consistency is None:
        returned_consistency = domain.consistency(returned)
    # the input's three measures and the answer's consistency, each over its threshold, in one call
    measured = np.empty((n, 4))
    measured[:, :3] = _measures(familiarity)
    measured[:, 3] = returned_consistency
    out[:, :4] = _ratio(measured, [*_thresholds(calibration), calibration.threshold("consistency")])
    rates, bound = domain.layout.rate_bounds
    out[:, 4] = (np.abs(returned[..., rates]) / bound).max(axis=(-2, -1)) if bound is not None else 0.0
    # one answer's T x S standardised corrections as one row: the same mean whatever the batch around it
    anchoring = ((returned - np.asarray(decoded_to, np.float64)) / calibration.scale).reshape(n, -1)
    out[:, 5] = np.log1p(np.sqrt(np.add.reduce(anchoring * anchoring, axis=-1) / anchoring.shape[-1]))
    moved = np.asarray(point_after, np.float64) - np.asarray(point_before, np.float64)
    missed = np.asarray(cycle_point, np.float64) - np.asarray(point_after, np.float64)
    out[:, 6] = np.log1p(np.sqrt((missed * missed).sum(-1)) / np.maximum(np.sqrt((moved * moved).sum(-1)), 1e-9))
    if n == 1:  # one Adjust: plain floats (the rule on whole rows costs more for one)
        j = judge(domain, domain.final_position(returned[0]) - domain.reference_final(tau[0]), tuple(labels[0]),
                  float(scales[0]))
        out[0, 7] = float(not j.ok)
        out[0, 8] = (j.angle_deg if j.angle_deg is not None else 0.0) / 45.0
        out[0, 9] = min(max(j.along / j.least, -3.0), 3.0) if j.least > 0 else 0.0
        return out
    # a batch: its final positions and the rule on whole rows (the same values as one by one: a test checks)
    j = judge_rows(domain, domain.final_position(returned) - domain.reference_final(tau), labels, scales)
    out[:, 7] = ~j.ok
    out[:, 8] = np.where(np.isnan(j.angle_deg), 0.0, j.angle_deg) / 45.0
    with np.errstate(divide="ignore", invalid="ignore"):
        out[:, 9] = np.where(j.least > 0, np.clip(j.along / j.least, -3.0, 3.0), 0.0)
    return out


def attach(familiarities, probabilities: np.ndarray, flagged: np.ndarray, kind: str) -> list:
    """Each Familiarity with its answer's prediction (``kind``: one of KINDS)."""
    # the constructor with the fields as they are (dataclasses.replace costs twice as much, per item of a batch)
    return [type(f)(**{**vars(f), "error_probability": p, "error_flagged": g, "error_kind": kind})
            for f, p, g in zip(familiarities, np.asarray(probabilities, np.float64).tolist(),
                               np.asarray(flagged, bool).tolist())]
