"""How familiar an input is to the served model: the measures an answer carries per trajectory
(:class:`nudge.familiarity.Familiarity`, the type the server scores with) and the calibration a domain's
Info reports, which says where "unfamiliar" begins.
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


def familiarity_of(msg, field: str) -> Familiarity | None:
    """``msg``'s Familiarity field ``field``; None from a server that does not say."""
    if not msg.HasField(field):
        return None
    f = getattr(msg, field)
    return Familiarity(f.reconstruction_error, f.reconstruction_percentile, f.nearest_distance,
                       f.nearest_percentile, f.familiar, f.consistency_error, f.consistency_percentile)


def calibration_of(d: pb.DomainInfo) -> FamiliarityCalibration | None:
    """A domain's calibration; None from a server that does not say."""
    if not d.HasField("familiarity"):
        return None
    f = d.familiarity
    return FamiliarityCalibration(f.threshold_percentile, f.reconstruction_threshold, f.nearest_threshold,
                                  f.validation_flag_rate, f.random_actions_flag_rate, f.wrong_layout_flag_rate,
                                  f.consistency_threshold)
