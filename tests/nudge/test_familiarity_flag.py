"""The unfamiliarity flag at its boundary: a measure equal to its threshold is familiar, the least float
above is not, each of the three measures flags alone (consistency included), on the one-input path and the
batch path alike. The thresholds are chosen to be exact: the 50th percentile of 1, 4, 9, 16, 25 is 9 and
of 1..5 is 3, and every measured value below is an exact float."""

from __future__ import annotations

import numpy as np
import pytest

from nudge.familiarity import Calibration, percentile_of, percentile_of_one, score

SQUARES = np.array([1.0, 4.0, 9.0, 16.0, 25.0])
ONE_TO_FIVE = np.arange(1.0, 6.0)


def calibration() -> Calibration:
    # reconstruction threshold 9, nearest 3 (one reference point at the origin), consistency 3
    return Calibration(scale=np.ones(1, np.float32), reconstruction=SQUARES, nearest=ONE_TO_FIVE,
                       points=np.zeros((1, 2), np.float32), consistency=ONE_TO_FIVE, threshold_percentile=50.0)


def inputs(rows):
    """rows of (reconstruction diff, nearest distance, consistency) -> score()'s arguments: one state, one
    field, so the reconstruction error is diff², and the point is (distance, 0)."""
    rows = np.asarray(rows, np.float64)
    tau = np.zeros((len(rows), 1, 1))
    rec = rows[:, 0][:, None, None]
    points = np.stack([rows[:, 1], np.zeros(len(rows))], axis=1).astype(np.float32)
    return tau, rec, points, rows[:, 2]


ABOVE_9 = float(np.sqrt(np.nextafter(9.0, 10.0)) + 1e-7)  # a diff whose square is just above 9
ROWS = [
    # diff, distance, consistency -> familiar
    ((3.0, 3.0, 3.0), True),  # every measure exactly at its threshold
    ((ABOVE_9, 1.0, 1.0), False),  # reconstruction alone
    ((1.0, 3.001, 1.0), False),  # nearest alone
    ((1.0, 1.0, np.nextafter(3.0, 4.0)), False),  # consistency alone, by one ulp
    ((1.0, 1.0, 2.999), True),
    ((0.0, 0.0, 0.0), True),
]


def test_the_thresholds_are_the_percentile_values():
    c = calibration()
    assert (c.threshold("reconstruction"), c.threshold("nearest"), c.threshold("consistency")) == (9.0, 3.0, 3.0)
    with pytest.raises(ValueError, match="no familiarity measure 'speed'"):
        c.threshold("speed")


@pytest.mark.parametrize("row, familiar", ROWS)
def test_one_input_is_flagged_exactly_above_a_threshold(row, familiar):
    f = score(calibration(), *inputs([row]))
    assert len(f) == 1 and f[0].familiar is familiar


def test_a_batch_is_flagged_exactly_above_a_threshold():
    f = score(calibration(), *inputs([r for r, _ in ROWS]))
    assert [x.familiar for x in f] == [fam for _, fam in ROWS]


def test_the_numbers_of_one_input():
    f = score(calibration(), *inputs([(3.0, 3.0, 4.0)]))[0]
    assert (f.reconstruction_error, f.nearest_distance, f.consistency_error) == (9.0, 3.0, 4.0)
    # 9 among 1, 4, 9, 16, 25: two below, one tie counted half -> 2.5 / 5; 3 among 1..5 likewise;
    # 4: three below and a half
    assert (f.reconstruction_percentile, f.nearest_percentile, f.consistency_percentile) == (50.0, 50.0, 70.0)
    assert not f.familiar


def test_percentiles_by_hand():
    ref = [1.0, 2.0, 2.0, 3.0]
    # below + half the ties, over 4
    cases = {0.5: 0.0, 1.0: 12.5, 1.5: 25.0, 2.0: 50.0, 2.5: 75.0, 3.0: 87.5, 4.0: 100.0}
    for v, want in cases.items():
        assert percentile_of_one(ref, v) == want
        assert percentile_of(np.array(ref), np.array([v]))[0] == want
    assert percentile_of_one(ref, float("nan")) == 100.0


def test_the_nearest_training_point_by_hand():
    # training points (3, 4), (-1, 0), (10, 10); inputs (0, 0) -> 1 (to (-1, 0)), (3, 0) -> 4 (to (3, 4))
    c = Calibration(scale=np.ones(1, np.float32), reconstruction=SQUARES, nearest=ONE_TO_FIVE,
                    points=np.array([[3, 4], [-1, 0], [10, 10]], np.float32), consistency=ONE_TO_FIVE,
                    threshold_percentile=50.0)
    tau, rec, _, cons = inputs([(0.0, 0.0, 0.0), (0.0, 0.0, 0.0)])
    points = np.array([[0.0, 0.0], [3.0, 0.0]], np.float32)
    batch = score(c, tau, rec, points, cons)
    assert len(batch) == 2  # two inputs, two answers
    assert [f.nearest_distance for f in batch] == pytest.approx([1.0, 4.0], abs=1e-6)
    assert [f.familiar for f in batch] == [True, False]  # 4 > the nearest threshold 3
    one = score(c, tau[1:], rec[1:], points[1:], cons[1:])
    assert len(one) == 1 and one[0].nearest_distance == pytest.approx(4.0, abs=1e-6) and not one[0].familiar


def test_a_calibration_holding_pickled_objects_is_refused(tmp_path):
    from nudge.errors import ArtifactError

    path = tmp_path / "familiarity.npz"
    np.savez(path, scale=np.array([1.0, 1.0, 1.0, 1.0], dtype=object), reconstruction=SQUARES, nearest=ONE_TO_FIVE,
             points=np.zeros((3, 6), np.float32), consistency=ONE_TO_FIVE, threshold_percentile=np.float64(50.0))
    with pytest.raises(ArtifactError, match="not a readable familiarity calibration"):
        Calibration.load(path, state_dim=4, embedding_dim=6)
