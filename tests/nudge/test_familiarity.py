"""nudge.familiarity in pure numpy: each measure against a brute-force definition, the flag's boundary, and
the calibration file's round trip and refusals."""

from __future__ import annotations

import numpy as np
import pytest

from nudge.errors import ArtifactError
from nudge.familiarity import (THRESHOLD_PERCENTILE, Calibration, nearest_distances, percentile_of,
                               percentile_of_one, reconstruction_errors, score)


def test_percentile_of_is_the_share_below_with_ties_halved_by_brute_force():
    rng = np.random.default_rng(0)
    ref = np.sort(np.concatenate([rng.normal(size=37), [0.5, 0.5, 0.5]]))  # ties included
    values = np.concatenate([rng.normal(size=50), [0.5, ref[0], ref[-1], ref[0] - 1, ref[-1] + 1]])
    expected = np.array([100.0 * (np.count_nonzero(ref < v) + 0.5 * np.count_nonzero(ref == v)) / len(ref)
                         for v in values])
    np.testing.assert_allclose(percentile_of(ref, values), expected, rtol=0, atol=1e-12)
    assert percentile_of(ref, np.array([ref[-1] + 1]))[0] == 100.0
    assert percentile_of(ref, np.array([ref[0] - 1]))[0] == 0.0
    assert percentile_of(np.zeros(8), np.zeros(1))[0] == 50.0


def test_nearest_distances_match_brute_force():
    rng = np.random.default_rng(1)
    ref = rng.normal(size=(40, 8)).astype(np.float32)
    pts = rng.normal(size=(25, 8)).astype(np.float32)
    pts[:3] = ref[[4, 9, 17]]  # exactly on a reference point: distance 0
    brute = np.array([min(np.linalg.norm(p.astype(np.float64) - r) for r in ref) for p in pts])
    got = nearest_distances(pts, ref)
    assert got.shape == (25,)
    np.testing.assert_allclose(got, brute, atol=2e-3)
    assert (got[:3] < 2e-3).all()


def test_reconstruction_errors_are_mean_squared_standardised():
    rng = np.random.default_rng(2)
    x = rng.normal(size=(5, 7, 3))
    r = x + rng.normal(size=x.shape) * 0.1
    scale = np.array([0.5, 2.0, 1.0])
    expected = np.array([np.mean([((r[n, t, s] - x[n, t, s]) / scale[s]) ** 2
                                  for t in range(7) for s in range(3)]) for n in range(5)])
    np.testing.assert_allclose(reconstruction_errors(x, r, scale), expected, rtol=1e-12)
    assert (reconstruction_errors(x, x, scale) == 0).all()


def _calibration(n=40, threshold=97.5) -> Calibration:
    ref = np.arange(1, n + 1, dtype=np.float64)
    return Calibration(scale=np.ones(1, np.float32), reconstruction=ref, nearest=ref.copy(),
                       points=np.zeros((1, 2), np.float32), consistency=ref.copy(), threshold_percentile=threshold)


def test_score_flags_exactly_above_the_threshold_value():
    c = _calibration()  # reference 1..40; its 97.5th percentile is 39.025
    assert c.threshold("reconstruction") == pytest.approx(39.025)
    T = 4
    tau = np.zeros((5, T, 1))
    # reconstruction errors 38.6 (familiar), 39.5 (above 39.025), 41 (beyond all), 0.5, 0.5; no exact ties
    rec = np.sqrt(np.array([38.6, 39.5, 41.0, 0.5, 0.5]))[:, None, None] * np.ones((5, T, 1))
    points = np.array([[0.5, 0]] * 3 + [[40.5, 0], [0.5, 0]], np.float32)  # nearest 0.5 (0th) or 40.5 (100th)
    consistency = np.array([0.5, 0.5, 0.5, 0.5, 39.5])
    f = score(c, tau, rec, points, consistency)
    assert [x.reconstruction_percentile for x in f] == pytest.approx([95.0, 97.5, 100.0, 0.0, 0.0])
    assert [x.nearest_percentile for x in f] == pytest.approx([0.0, 0.0, 0.0, 100.0, 0.0])
    assert [x.consistency_percentile for x in f] == pytest.approx([0.0, 0.0, 0.0, 0.0, 97.5])
    assert [x.familiar for x in f] == [True, False, False, False, False]
    assert f[0].reconstruction_error == pytest.approx(38.6)
    assert f[3].nearest_distance == pytest.approx(40.5)
    assert f[4].consistency_error == pytest.approx(39.5)
    assert THRESHOLD_PERCENTILE == 98.5  # three measures at 1.5% each: at most 4.5% of validation flagged


def test_one_input_scores_exactly_as_a_batch_does():
    """score() takes a plain-float path for one input (every Adjust); it must give the very floats and flags
    of the array path, ties, both ends, infinities and NaN included."""
    rng = np.random.default_rng(3)
    ref = np.sort(np.concatenate([rng.normal(size=60), [0.25] * 5]))
    values = np.concatenate([rng.normal(size=40), [0.25, ref[0], ref[-1], -np.inf, np.inf, np.nan]])
    batch = percentile_of(ref, values)
    one = [percentile_of_one(ref.tolist(), float(v)) for v in values]
    assert one == batch.tolist()  # bit-equal, not approximately
    c = _calibration()
    T = 4
    errors = np.array([38.6, 39.5, 41.0, 0.5, np.nan])
    rec = np.sqrt(errors)[:, None, None] * np.ones((5, T, 1))
    points = np.array([[0.5, 0], [40.5, 0], [3.0, 0], [np.inf, 0], [0.5, 0]], np.float32)
    consistency = np.array([0.5, 39.5, 2.0, 0.5, 0.5])
    tau = np.zeros((5, T, 1))
    with np.errstate(invalid="ignore"):  # the infinite point's distance is inf - inf: NaN on both paths
        together = score(c, tau, rec, points, consistency)
        alone = [score(c, tau[i:i + 1], rec[i:i + 1], points[i:i + 1], consistency[i:i + 1])[0] for i in range(5)]
    # the same floats (NaN where both have NaN: an infinite point, a NaN reconstruction) and flags
    np.testing.assert_equal([vars(a) for a in alone], [vars(t) for t in together])
    assert [a.familiar for a in alone] == [True, False, False, False, False]


def test_calibration_save_load_round_trip(tmp_path):
    rng = np.random.default_rng(3)
    c = Calibration(rng.uniform(0.1, 2, size=4).astype(np.float32), rng.uniform(size=30),
                    rng.uniform(size=30), rng.normal(size=(12, 6)).astype(np.float32), rng.uniform(size=30), 90.0)
    path = tmp_path / "f.npz"
    c.save(path)
    d = Calibration.load(path, state_dim=4, embedding_dim=6)
    np.testing.assert_array_equal(d.scale, c.scale)
    np.testing.assert_array_equal(d.points, c.points)
    np.testing.assert_array_equal(d.reconstruction, np.sort(c.reconstruction))  # sorted on load
    np.testing.assert_array_equal(d.nearest, np.sort(c.nearest))
    assert d.threshold_percentile == 90.0
    assert d.threshold("reconstruction") == pytest.approx(np.percentile(c.reconstruction, 90.0))


def _save(path, **over):
    base = dict(scale=np.ones(4, np.float32), reconstruction=np.arange(5.0), nearest=np.arange(5.0),
                points=np.zeros((3, 6), np.float32), consistency=np.arange(5.0),
                threshold_percentile=np.float64(97.5))
    np.savez(path, **{**base, **over})


@pytest.mark.parametrize("what,make,words", [
    ("corrupt", lambda p: p.write_bytes(b"PK\x03\x04 not really a zip"), "not a readable"),
    ("missing key", lambda p: np.savez(p, scale=np.ones(4)), "not a readable"),
    ("scale shape", lambda p: _save(p, scale=np.ones(3, np.float32)), "scale has shape"),
    ("scale zero", lambda p: _save(p, scale=np.array([1, 0, 1, 1], np.float32)), "scale"),
    ("points dim", lambda p: _save(p, points=np.zeros((3, 5), np.float32)), "points have shape"),
    ("no points", lambda p: _save(p, points=np.zeros((0, 6), np.float32)), "points have shape"),
    ("empty reference", lambda p: _save(p, reconstruction=np.zeros(0)), "reference is empty"),
    ("empty nearest", lambda p: _save(p, nearest=np.zeros(0)), "reference is empty"),
    ("empty consistency", lambda p: _save(p, consistency=np.zeros(0)), "reference is empty"),
])
def test_load_refuses_bad_files_naming_the_problem(tmp_path, what, make, words):
    path = tmp_path / "familiarity.npz"
    make(path)
    with pytest.raises(ArtifactError) as e:
        Calibration.load(path, state_dim=4, embedding_dim=6)
    assert words in str(e.value) and str(path) in str(e.value)


def test_load_of_a_missing_file_is_an_artifact_error(tmp_path):
    with pytest.raises(ArtifactError):
        Calibration.load(tmp_path / "absent.npz", state_dim=4, embedding_dim=6)
