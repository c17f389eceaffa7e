"""Familiarity as the client reports it: per input, and the calibration a domain's Info carries."""

from __future__ import annotations

import math

from clients.results.familiarity import FamiliarityCalibration, calibration_of, familiarity_of
from nudge.familiarity import Familiarity
from nudge.v1 import nudge_pb2 as pb


def test_familiarity_reads_every_measure():
    r = pb.AdjustResponse(familiarity=pb.Familiarity(
        reconstruction_error=0.1, reconstruction_percentile=40.0, nearest_distance=0.2, nearest_percentile=50.0,
        familiar=True, consistency_error=0.3, consistency_percentile=60.0))
    f = familiarity_of(r, "familiarity")
    assert isinstance(f, Familiarity)
    assert (f.reconstruction_error, f.reconstruction_percentile, f.nearest_distance, f.nearest_percentile,
            f.familiar, f.consistency_error, f.consistency_percentile) == (0.1, 40.0, 0.2, 50.0, True, 0.3, 60.0)


def test_a_server_that_does_not_say_gives_none():
    assert familiarity_of(pb.DescribeResponse(), "familiarity_before") is None
    assert calibration_of(pb.DomainInfo()) is None


def test_calibration():
    d = pb.DomainInfo(familiarity=pb.FamiliarityCalibration(
        threshold_percentile=99.0, reconstruction_threshold=1.5, nearest_threshold=2.5, validation_flag_rate=0.01,
        random_actions_flag_rate=0.98, wrong_layout_flag_rate=1.0, consistency_threshold=0.25))
    c = calibration_of(d)
    assert isinstance(c, FamiliarityCalibration)
    assert (c.threshold_percentile, c.reconstruction_threshold, c.nearest_threshold, c.validation_flag_rate,
            c.random_actions_flag_rate, c.wrong_layout_flag_rate, c.consistency_threshold) == \
        (99.0, 1.5, 2.5, 0.01, 0.98, 1.0, 0.25)
    assert math.isnan(FamiliarityCalibration(99.0, 1.0, 1.0, 0.0, 1.0, 1.0).consistency_threshold)
