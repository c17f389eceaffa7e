"""How familiar an input is to the served model: the measures an answer carries per trajectory
(:class:`nudge.familiarity.Familiarity`, the type the server scores with, with the predicted probability
that the answer is wrong) and the calibration a domain's Info reports, which says where "unfamiliar"
begins and how well the error prediction did on held-out answers.
"""

from __future__ import annotations

from dataclasses import dataclass

from nudge.familiarity import Familiarity
from nudge.v1 import nudge_pb2 as pb


@dataclass(frozen=True, eq=False)
class FamiliarityCalibration:
    # an input is unfamiliar past its value at this percentile of the validation behaviour, in any measure
    threshold_percentile: float
    # the reconstruction error at that percentile
    reconstruction_threshold: float
    # the nearest-training-point distance at that percentile
    nearest_threshold: float
    # share flagged at calibration: held-out validation behaviour (should be small)
    validation_flag_rate: float
    # ... behaviour under random actions (should be near 1)
    random_actions_flag_rate: float
    # ... trajectories in the wrong layout with the right shape (should be near 1)
    wrong_layout_flag_rate: float
    # the distance from the domain's dynamics at that percentile
    consistency_threshold: float = float("nan")
    # the error predictor (Familiarity.error_probability), per kind, on held-out answers: AUROC of P(wrong)
    # for wrong answers, the probability past which an answer is flagged, the shares of right answers
    # (false alarms) and of all answers flagged there; NaN from a server that does not say
    describe_error_auroc: float = float("nan")
    describe_error_threshold: float = float("nan")
    describe_false_alarm_rate: float = float("nan")
    describe_flag_rate: float = float("nan")
    adjust_error_auroc: float = float("nan")
    adjust_error_threshold: float = float("nan")
    adjust_false_alarm_rate: float = float("nan")
    adjust_flag_rate: float = float("nan")
    # the false-alarm rate the thresholds were set for
    target_false_alarm_rate: float = float("nan")


def familiarity_of(msg, field: str) -> Familiarity | None:
    """``msg``'s Familiarity field ``field``; None from a server that does not say."""
    if not msg.HasField(field):
        return None
    f = getattr(msg, field)
    # no error_kind: no prediction was made (Encode, Extrapolate, an older server), NaN says so
    return Familiarity(f.reconstruction_error, f.reconstruction_percentile, f.nearest_distance,
                       f.nearest_percentile, f.familiar, f.consistency_error, f.consistency_percentile,
                       f.error_probability if f.error_kind else float("nan"), f.error_flagged, f.error_kind)


def calibration_of(d: pb.DomainInfo) -> FamiliarityCalibration | None:
    """A domain's calibration; None from a server that does not say."""
    if not d.HasField("familiarity"):
        return None
    f = d.familiarity
    return FamiliarityCalibration(f.threshold_percentile, f.reconstruction_threshold, f.nearest_threshold,
                                  f.validation_flag_rate, f.random_actions_flag_rate, f.wrong_layout_flag_rate,
                                  f.consistency_threshold, *(getattr(f, k) for k in _PREDICTOR_FIELDS))


_PREDICTOR_FIELDS = ("describe_error_auroc", "describe_error_threshold", "describe_false_alarm_rate",
                     "describe_flag_rate", "adjust_error_auroc", "adjust_error_threshold", "adjust_false_alarm_rate",
                     "adjust_flag_rate", "target_false_alarm_rate")
