"""How familiar a behaviour is to a model: is it like anything the model was trained on?

Three measures, each read against the model's own validation behaviour (never trained on):

- **reconstruction**: the mean over states and fields of ((D_tau(E_tau(tau)) - tau) / scale)^2, with
  ``scale`` the validation trajectories' per-field standard deviation. A behaviour the autoencoder cannot
  reproduce is one it has no words for.
- **nearest**: the distance from E_tau(tau) to the nearest point of a sample of training behaviour.
- **consistency**: how far tau is from obeying the domain's own dynamics
  (:meth:`nudge.domains.base.Domain.consistency`: the reacher's velocities against its angles' changes,
  nav2d's one-cell moves), which no network output can vouch for.

Each is reported as a percentile of the *reference* half of the validation set; an input is flagged
unfamiliar when any measure exceeds its value at ``threshold_percentile`` of the reference. Export splits the validation
behaviour in two: the reference half defines the percentiles, the other half (and behaviour that is
clearly foreign: random actions, a trajectory in the wrong layout) measures how often the flag fires; the
threshold and those rates are written into the manifest (``familiarity``), the arrays into
``FAMILIARITY`` beside it. Training computes the numbers, the service reads them; both call :func:`score`.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from nudge.errors import ArtifactError

FAMILIARITY = "familiarity.npz"
"""The arrays of a domain's calibration, beside its manifest."""
THRESHOLD_PERCENTILE = 98.5
"""Any measure above this percentile of the validation reference flags an input: three measures at 1.5%
each flag at most about 4.5% of validation behaviour."""
MEASURES = ("reconstruction", "nearest", "consistency")


@dataclass(frozen=True, eq=False)
class Familiarity:
    """One input's familiarity."""
    # mean squared standardised reconstruction error
    reconstruction_error: float
    # its percentile among the validation reference (0..100; 100 = beyond all of them)
    reconstruction_percentile: float
    # distance from the input's point to the nearest training point
    nearest_distance: float
    # its percentile among the validation reference
    nearest_percentile: float
    # every measure within its threshold
    familiar: bool
    # how far the input is from the domain's dynamics (Domain.consistency)
    consistency_error: float = 0.0
    # its percentile among the validation reference
    consistency_percentile: float = 0.0
    # P(the answer on this input is wrong), nudge.error_prediction; NaN where none is predicted
    error_probability: float = float("nan")
    # error_probability is past the predictor's threshold (a 2% false-alarm rate on held-out right answers)
    error_flagged: bool = False
    # what was predicted: "describe", "adjust", or "" for nothing
    error_kind: str = ""


@dataclass(frozen=True, eq=False)
class Calibration:
    """What scoring needs, loaded from ``FAMILIARITY``."""
    # (S,) per-field scale of the reconstruction error
    scale: np.ndarray
    # (n,) sorted reconstruction errors of the validation reference
    reconstruction: np.ndarray
    # (n,) sorted nearest-training-point distances of the validation reference
    nearest: np.ndarray
    # (m, D) training points the nearest distance is measured to
    points: np.ndarray
    # (n,) sorted Domain.consistency of the validation reference
    consistency: np.ndarray
    # percentile above which an input is unfamiliar
    threshold_percentile: float = THRESHOLD_PERCENTILE

    def __post_init__(self):
        # per-call work done once: each measure's threshold and |r|^2 of the reference points (a server scores
        # every request; recomputing these took ~80% of an Adjust's compute)
        # (an empty reference gets NaN here; Calibration.load refuses it, naming the problem)
        object.__setattr__(self, "_thresholds", {
            k: float(np.percentile(a, self.threshold_percentile)) if len(a := np.asarray(getattr(self, k))) else
            float("nan") for k in MEASURES})
        r = np.asarray(self.points, np.float32)
        object.__setattr__(self, "_points_sq", (r * r).sum(1)[None, :])
        # -2 r^T, contiguous: one matrix product per call with no transposed operand to stride through
        object.__setattr__(self, "_points_t2", np.ascontiguousarray(-2.0 * r.T, np.float32))
        # the sorted references as Python floats: one input's percentiles by bisect, without numpy's per-call cost
        object.__setattr__(self, "_sorted_lists", {k: np.asarray(getattr(self, k), np.float64).tolist()
                                                   for k in MEASURES})

    def save(self, path: Path) -> None:
        np.savez(path, scale=self.scale, reconstruction=self.reconstruction, nearest=self.nearest,
                 points=self.points, consistency=self.consistency,
                 threshold_percentile=np.float64(self.threshold_percentile))

    @classmethod
    def load(cls, path: Path, *, state_dim: int, embedding_dim: int) -> "Calibration":
        try:
            with np.load(path, allow_pickle=False) as f:
                c = cls(f["scale"].astype(np.float32), np.sort(f["reconstruction"]).astype(np.float64),
                        np.sort(f["nearest"]).astype(np.float64), f["points"].astype(np.float32),
                        np.sort(f["consistency"]).astype(np.float64), float(f["threshold_percentile"]))
        except Exception as e:  # a missing key, a truncated file, not an npz at all
            raise ArtifactError(f"{path} is not a readable familiarity calibration: {e}") from None
        if c.scale.shape != (state_dim,) or not (c.scale > 0).all():
            raise ArtifactError(f"{path}: scale has shape {c.scale.shape}; expected ({state_dim},), all > 0")
        if c.points.ndim != 2 or c.points.shape[1] != embedding_dim or len(c.points) == 0:
            raise ArtifactError(f"{path}: points have shape {c.points.shape}; expected (m, {embedding_dim})")
        if len(c.reconstruction) == 0 or len(c.nearest) == 0 or len(c.consistency) == 0:
            raise ArtifactError(f"{path}: the validation reference is empty")
        return c

    def threshold(self, which: str) -> float:
        """The raw value of a measure (one of MEASURES) at the threshold percentile: above it, unfamiliar."""
        if which not in MEASURES:
            raise ValueError(f"no familiarity measure {which!r}; measures are {MEASURES}")
        return self._thresholds[which]


def reconstruction_errors(trajectories: np.ndarray, reconstructed: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """(n, T, S) inputs and D_tau(E_tau(.)) of them -> (n,) mean squared standardised error."""
    d = (np.asarray(reconstructed, np.float64) - np.asarray(trajectories, np.float64)) / scale
    return (d ** 2).mean(axis=(-2, -1))


def nearest_distances(points: np.ndarray, reference: np.ndarray, reference_sq: np.ndarray | None = None
                      ) -> np.ndarray:
    """(n, D) points -> (n,) distance to the nearest of (m, D) reference points (``reference_sq``: their
    (1, m) squared norms, when the caller keeps them)."""
    p = np.asarray(points, np.float32)
    r = np.asarray(reference, np.float32)
    if reference_sq is None:
        reference_sq = (r * r).sum(1)[None, :]
    # |p - r|^2 = |p|^2 - 2 p.r + |r|^2, one matrix product instead of an (n, m, D) difference
    d2 = (p * p).sum(1)[:, None] - 2 * p @ r.T + reference_sq  # (n, m)
    return np.sqrt(np.maximum(d2.min(axis=1), 0.0)).astype(np.float64)


def _nearest(points: np.ndarray, c: Calibration) -> np.ndarray:
    """:func:`nearest_distances` to ``c.points`` with the calibration's precomputed terms: the row's |p|^2
    is added after the minimum (it is the same for every reference point)."""
    p = np.asarray(points, np.float32)
    d2 = p @ c._points_t2
    d2 += c._points_sq
    return np.sqrt(np.maximum(d2.min(axis=1) + (p * p).sum(1), 0.0)).astype(np.float64)


def percentile_of(sorted_reference: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Share (0..100) of the reference below each value, ties counted half (a value equal to every reference
    value, e.g. a walk's consistency 0 against walks' 0, is at the 50th percentile, not the 100th)."""
    below = np.searchsorted(sorted_reference, values, side="left")
    at_or_below = np.searchsorted(sorted_reference, values, side="right")
    return 100.0 * (below + at_or_below) / (2 * len(sorted_reference))


def percentile_of_one(sorted_reference: list[float], value: float) -> float:
    """:func:`percentile_of` of one value, on the reference as a list: the same float (NaN sorts last, as
    numpy's searchsorted puts it)."""
    n = len(sorted_reference)
    if value != value:
        return 100.0 * (n + n) / (2 * n)
    return 100.0 * (bisect.bisect_left(sorted_reference, value) + bisect.bisect_right(sorted_reference, value)) / (2 * n)


def score(c: Calibration, trajectories: np.ndarray, reconstructed: np.ndarray, points: np.ndarray,
          consistency: np.ndarray) -> list[Familiarity]:
    """(n, T, S) inputs, their reconstructions, their points (n, D) and Domain.consistency of them (n,)
    -> one Familiarity each."""
    return score_errors(c, reconstruction_errors(trajectories, reconstructed, c.scale), points, consistency)


def score_errors(c: Calibration, errors: np.ndarray, points: np.ndarray, consistency: np.ndarray
                 ) -> list[Familiarity]:
    """:func:`score` from the inputs' reconstruction errors (n,) (:func:`reconstruction_errors`, or the fused
    Adjust graph's, which computes them in the same run as the points)."""
    if len(errors) == 1:  # one input, every Adjust: plain floats, the same values as the arrays below
        return [_score_one(c, float(errors[0]), float(_nearest(points, c)[0]),
                           float(np.asarray(consistency, np.float64)[0]))]
    measured = {"reconstruction": np.asarray(errors, np.float64),
                "nearest": _nearest(points, c),
                "consistency": np.asarray(consistency, np.float64)}
    pct = {k: percentile_of(getattr(c, k), v) for k, v in measured.items()}
    familiar = np.all([measured[k] <= c.threshold(k) for k in MEASURES], axis=0)
    # whole columns to Python floats at once (indexing an array per item costs more, per item of a batch)
    columns = [measured["reconstruction"], pct["reconstruction"], measured["nearest"], pct["nearest"], familiar,
               measured["consistency"], pct["consistency"]]
    return [Familiarity(*row) for row in zip(*(np.asarray(col).tolist() for col in columns))]


def _score_one(c: Calibration, reconstruction: float, nearest: float, consistency: float) -> Familiarity:
    lists, t = c._sorted_lists, c._thresholds
    familiar = (reconstruction <= t["reconstruction"] and nearest <= t["nearest"]
                and consistency <= t["consistency"])
    return Familiarity(reconstruction, percentile_of_one(lists["reconstruction"], reconstruction), nearest,
                       percentile_of_one(lists["nearest"], nearest), familiar, consistency,
                       percentile_of_one(lists["consistency"], consistency))
