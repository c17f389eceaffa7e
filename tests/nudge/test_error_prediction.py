"""The error predictor's math against values worked out by hand, and its file's refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nudge import error_prediction as ep
from nudge.errors import ArtifactError


def test_a_logistic_model_on_three_points_gives_the_hand_computed_probabilities():
    # x = 1, 2, 3: mean 2, population std sqrt(2/3); weight ln 3 per standard deviation, bias 0
    sd = math.sqrt(2 / 3)
    m = ep.Logistic(np.array([2.0]), np.array([sd]), np.array([math.log(3) * sd]), 0.0)
    # z = (x - 2) / sd; w z = ln 3 * (x - 2): sigmoid(-ln 3) = 1/4, sigmoid(0) = 1/2, sigmoid(ln 3) = 3/4
    assert m.probability(np.array([[1.0], [2.0], [3.0]])) == pytest.approx([0.25, 0.5, 0.75], abs=1e-12)


def test_fitting_three_points_of_one_value_gives_their_share_of_wrong_answers():
    # no feature varies: only the bias is fitted, and one wrong answer in three is P = 1/3, bias ln(1/2)
    m = ep.fit_logistic(np.zeros((3, 1)), np.array([True, False, False]), l2=1e-9)
    assert m.bias == pytest.approx(math.log(0.5), abs=1e-6)
    assert m.probability(np.zeros((1, 1))) == pytest.approx([1 / 3], abs=1e-6)


def test_the_fit_sets_the_penalised_score_to_zero_on_three_points():
    # x = -1, 0, 1 with wrong = F, T, T (separable: only the penalty keeps the weight finite). At the
    # optimum of sum log-loss + l2/2 (w^2 + 1e-3 b^2) the gradient vanishes:
    # sum (p - y) z + l2 w = 0 and sum (p - y) + 1e-3 l2 b = 0, with z = x / sqrt(2/3)
    x = np.array([[-1.0], [0.0], [1.0]])
    y = np.array([0.0, 1.0, 1.0])
    m = ep.fit_logistic(x, y.astype(bool), l2=1.0)
    z = x[:, 0] / math.sqrt(2 / 3)
    p = 1 / (1 + np.exp(-(m.weights[0] * z + m.bias)))
    assert ((p - y) * z).sum() + m.weights[0] == pytest.approx(0.0, abs=1e-9)
    assert (p - y).sum() + 1e-3 * m.bias == pytest.approx(0.0, abs=1e-9)
    assert m.weights[0] > 0 and p[0] < p[1] < p[2]


def test_auroc_of_a_hand_counted_case():
    # wrong 0.9 beats all three right answers (3); wrong 0.4 beats 0.1 (1), ties 0.4 (0.5), loses to 0.8:
    # 4.5 of 2 x 3 = 6 pairs
    scores = np.array([0.9, 0.4, 0.1, 0.4, 0.8])
    wrong = np.array([True, True, False, False, False])
    assert ep.auroc(scores, wrong) == 0.75
    assert ep.auroc(-scores, wrong) == 0.25
    assert math.isnan(ep.auroc(scores, np.zeros(5, bool)))


def test_the_threshold_flags_two_percent_of_right_answers():
    right = np.arange(100.0)
    t = ep.threshold_for(right, 0.02)
    assert t == 97.0 and (right > t).sum() == 2
    assert (np.arange(49.0) > ep.threshold_for(np.arange(49.0), 0.02)).sum() == 0  # 2% of 49 is no answer


def _predictor() -> ep.ErrorPredictor:
    k_d, k_a = len(ep.DESCRIBE_FEATURES), len(ep.ADJUST_FEATURES)
    return ep.ErrorPredictor(ep.Logistic(np.zeros(k_d), np.ones(k_d), np.full(k_d, 0.5), -1.0), 0.4,
                             ep.Logistic(np.zeros(k_a), np.ones(k_a), np.full(k_a, -0.5), 2.0), 0.9)


def test_save_and_load_round_trip(tmp_path):
    path = tmp_path / ep.ERROR_PREDICTOR
    _predictor().save(path)
    back = ep.ErrorPredictor.load(path)
    x = np.ones((1, len(ep.DESCRIBE_FEATURES)))
    p, flagged = back.predict("describe", x)
    # bias -1 + 0.5 per feature
    assert p[0] == pytest.approx(1 / (1 + math.exp(-(-1 + 0.5 * len(ep.DESCRIBE_FEATURES)))))
    assert flagged[0] == (p[0] > 0.4)
    assert back.adjust_threshold == 0.9


def test_a_missing_file_is_refused(tmp_path):
    with pytest.raises(ArtifactError, match="is not a readable error predictor"):
        ep.ErrorPredictor.load(tmp_path / ep.ERROR_PREDICTOR)


def test_a_corrupt_file_is_refused(tmp_path):
    path = tmp_path / ep.ERROR_PREDICTOR
    path.write_bytes(b"PK\x03\x04 not a zip")
    with pytest.raises(ArtifactError, match="is not a readable error predictor"):
        ep.ErrorPredictor.load(path)


def _rewrite(tmp_path, **changes):
    path = tmp_path / ep.ERROR_PREDICTOR
    _predictor().save(path)
    with np.load(path) as f:
        arrays = {k: f[k] for k in f.files}
    arrays.update(changes)
    np.savez(path, **arrays)
    return path


def test_another_builds_features_are_refused(tmp_path):
    path = _rewrite(tmp_path, adjust_features=np.array(["reconstruction", "something else"]))
    with pytest.raises(ArtifactError, match="adjust features are .*this build computes"):
        ep.ErrorPredictor.load(path)


def test_non_finite_weights_are_refused(tmp_path):
    path = _rewrite(tmp_path, describe_weights=np.full(len(ep.DESCRIBE_FEATURES), np.nan))
    with pytest.raises(ArtifactError, match="describe holds non-finite values"):
        ep.ErrorPredictor.load(path)


def test_wrong_shapes_are_refused(tmp_path):
    path = _rewrite(tmp_path, describe_mean=np.zeros(2))
    with pytest.raises(ArtifactError, match=r"describe arrays have shapes \(2,\)"):
        ep.ErrorPredictor.load(path)



class _Thresholds:
    """The one part of a familiarity Calibration the features read."""

    def __init__(self, **thresholds):
        self.thresholds = thresholds

    def threshold(self, which):
        return self.thresholds[which]


def test_familiarity_features_are_log_one_plus_each_measure_over_its_threshold():
    from nudge.familiarity import Familiarity

    cal = _Thresholds(reconstruction=2.0, nearest=0.5, consistency=4.0)
    fams = [Familiarity(2.0, 50.0, 1.5, 50.0, True, consistency_error=0.0),
            # NaN and +inf read as 1e6 (very far), a negative value as nothing
            Familiarity(float("nan"), 0.0, float("inf"), 0.0, False, consistency_error=-3.0)]
    x = ep.familiarity_features(cal, fams)
    assert x.shape == (2, 3)
    assert x[0].tolist() == pytest.approx([math.log(2.0), math.log(4.0), 0.0], abs=1e-15)
    assert x[1].tolist() == pytest.approx([math.log1p(1e6 / 2.0), math.log1p(1e6 / 0.5), 0.0], abs=1e-12)


def test_a_zero_threshold_is_read_as_a_tiny_one_not_a_division_by_zero():
    from nudge.familiarity import Familiarity

    cal = _Thresholds(reconstruction=0.0, nearest=1.0, consistency=1.0)
    x = ep.familiarity_features(cal, [Familiarity(1e-9, 0.0, 0.0, 0.0, True)])
    assert x[0].tolist() == pytest.approx([math.log(2.0), 0.0, 0.0], abs=1e-12)


@pytest.mark.parametrize("name", ["reacher", "nav2d"])
def test_a_batchs_adjust_features_are_each_items_own_bit_for_bit(name):
    """The batch path (final positions in one call, consistency passed in) gives every row exactly what the
    same Adjust alone gives."""
    from nudge.domains import get_domain
    from nudge.familiarity import Familiarity

    domain = get_domain(name)
    rng = np.random.default_rng(7)
    n, (T, S), D = 5, domain.layout.shape, 8
    cal = _Thresholds(reconstruction=2.0, nearest=0.5, consistency=4.0)
    cal.scale = np.linspace(0.5, 2.0, S)
    lo = np.array([max(f.low, -1.0) for f in domain.layout.fields])
    hi = np.array([min(f.high, 1.0) for f in domain.layout.fields])
    tau, decoded, returned = (lo + (hi - lo) * rng.random((3, n, T, S))).astype(np.float32)
    cycle, before, after = rng.normal(size=(3, n, D))
    labels = [domain.all_labels()[i % len(domain.all_labels())] for i in range(n)]
    scales = [1.0, 2.0, 0.5, -1.0, 1.0]
    fams = [Familiarity(float(i), 10.0, 0.1 * i, 20.0, True, consistency_error=0.5 * i) for i in range(n)]
    batch = ep.adjust_features(domain, cal, fams, tau, decoded, returned, cycle, before, after, labels, scales)
    given = ep.adjust_features(domain, cal, fams, tau, decoded, returned, cycle, before, after, labels, scales,
                               domain.consistency(returned))
    assert np.array_equal(batch, given)
    for i in range(n):
        one = ep.adjust_features(domain, cal, fams[i:i + 1], tau[i:i + 1], decoded[i:i + 1], returned[i:i + 1],
                                 cycle[i:i + 1], before[i:i + 1], after[i:i + 1], labels[i:i + 1], scales[i:i + 1])
        assert np.array_equal(one[0], batch[i]), (i, one[0], batch[i])


def test_describe_flags_words_the_measured_change_contradicts():
    """The last feature is 1 exactly when the inputs' own final positions, moved 5 cm up (forward kinematics
    by hand), name other words than the description: "reach higher" agrees, "move left" does not."""
    from nudge.domains import get_domain
    from nudge.familiarity import Familiarity

    d = get_domain("reacher")
    L = d.layout
    before = np.zeros((1, *L.shape), np.float32)
    before[0, :, L.column("theta2")] = 2.0
    tip = np.array([0.1 + 0.11 * math.cos(2.0), 0.11 * math.sin(2.0)])
    goal = tip + np.array([0.0, 0.05])  # 5 cm up: the "up" word and x "none"
    # the elbow angle that puts the fingertip at |goal| from the base, and the shoulder that turns it there
    c2 = (goal @ goal - 0.1 ** 2 - 0.11 ** 2) / (2 * 0.1 * 0.11)
    t2 = math.acos(c2)
    t1 = math.atan2(goal[1], goal[0]) - math.atan2(0.11 * math.sin(t2), 0.1 + 0.11 * math.cos(t2))
    after = before.copy()
    after[0, :, L.column("theta1")], after[0, :, L.column("theta2")] = t1, t2
    cal = _Thresholds(reconstruction=1.0, nearest=1.0, consistency=1.0)
    fams = [Familiarity(0.0, 0.0, 0.0, 0.0, True)]
    vocab = d.vocab

    def probabilities(words: dict) -> np.ndarray:
        p = np.zeros((1, sum(len(g.words) for g in vocab.groups)))
        for g, sl in zip(vocab.groups, vocab.slices):
            p[0, sl.start + g.words.index(words[g.name])] = 1.0
        return p

    last = ep.DESCRIBE_FEATURES.index("measured_disagrees")
    up = ep.describe_features(d, cal, fams, fams, probabilities({"x": "none", "y": "up"}), before, after, before, after)
    left = ep.describe_features(d, cal, fams, fams, probabilities({"x": "left", "y": "none"}), before, after, before,
                                after)
    assert up[0, last] == 0.0 and left[0, last] == 1.0
