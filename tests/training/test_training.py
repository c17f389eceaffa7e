"""Tiny trainings: the loss goes down, the run is deterministic, the best checkpoint is kept."""

import numpy as np
import pytest

from training import presets
from training.config import TrainConfig
from training.pipeline import data_for
from training.train import train


def tiny(domain="nav2d", **over) -> TrainConfig:
    return presets.config("tiny", domain, "grouped", progress=False, **over)


@pytest.fixture(scope="module")
def nav2d_data():
    return data_for(tiny())


def test_tiny_training_reduces_the_loss(nav2d_data):
    r = train(tiny(epochs=6, evals=6), *nav2d_data)
    first, last = r.history[0], r.history[-1]
    assert last["val_loss"] < first["val_loss"]
    assert last["train_loss"] < first["train_loss"]
    assert r.metrics["val_loss"] == min(h["val_loss"] for h in r.history)


def test_same_seed_same_metrics_other_seed_other_metrics(nav2d_data):
    a = train(tiny(), *nav2d_data)
    b = train(tiny(), *nav2d_data)
    c = train(tiny(seed=1), *nav2d_data)
    assert a.metrics == b.metrics
    assert a.history == b.history
    assert a.metrics != c.metrics


def test_data_is_seeded():
    a, _ = data_for(tiny("reacher"))
    b, _ = data_for(tiny("reacher"))
    np.testing.assert_array_equal(a.trajectories, b.trajectories)
    np.testing.assert_array_equal(a.labels, b.labels)


def test_best_checkpoint_is_the_lowest_validation_loss(nav2d_data):
    # a high rate for this little data: the validation loss rises after a while, the kept model is an earlier one
    r = train(tiny(lr=0.05, epochs=40, evals=8), *nav2d_data)
    best = min(r.history, key=lambda h: h["val_loss"])
    # the scenario must make the choice matter: the lowest validation loss is not the last evaluation's
    assert best["step"] < r.history[-1]["step"] and best["val_loss"] < r.history[-1]["val_loss"]
    assert r.best_step == best["step"]
    assert r.metrics == {k: v for k, v in best.items() if k.startswith("val_")}
    # and the model handed back is that checkpoint: evaluated again, it gives the best evaluation's loss
    from training.data.tensors import PairTensors
    from training.losses import LossWeights
    from training.metrics import evaluate
    cfg = tiny(lr=0.05, epochs=40, evals=8)
    val_loss, _ = evaluate(r.model, PairTensors.of(nav2d_data[1], r.model.vocab), LossWeights.of(cfg))
    assert val_loss == pytest.approx(best["val_loss"], rel=1e-5)


@pytest.mark.parametrize("field,value,words", [
    ("domain", "mars", "'mars'"), ("lr", 2.0, "lr is 2.0"), ("losses", ("align", "magic"), "magic"),
    ("val_fraction", 1.5, "1.5"), ("epochs", 0, "epochs is 0"), ("protocol", "x", "'x'"),
])
def test_config_errors_name_the_value(field, value, words):
    with pytest.raises(ValueError, match=words):
        TrainConfig(**{field: value})
