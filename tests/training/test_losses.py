"""The joint loss: its named terms, their definitions and the weighting of the total."""

import numpy as np
import pytest
import torch

from nudge.domains import get_domain
from training.config import TrainConfig
from training.losses import LossWeights, forward, joint_loss
from training.model import JointModel, Standardizer
from training.plane import plane_path
from nudge.anchoring import anchor


@pytest.fixture
def batch():
    domain = get_domain("reacher")
    torch.manual_seed(0)
    tau1 = torch.randn(5, *domain.layout.shape)
    tau2 = torch.randn(5, *domain.layout.shape)
    labels = torch.tensor([[0, 1], [2, 2], [1, 0], [1, 1], [2, 0]])
    words = torch.from_numpy(domain.vocab.bag_of_words(labels.numpy()))
    model = JointModel(domain.layout, domain.vocab, 32, Standardizer(np.zeros(4), np.full(4, 2.0)))
    return model, tau1, tau2, words, labels


def test_terms_by_name_and_weighted_total(batch):
    model, *data = batch
    w = LossWeights(align=1.0, pred=0.5, tau=0.25, desc=2.0, anchored=0.75)
    total, terms = joint_loss(model, *data, w)
    assert set(terms) == {"align", "pred", "tau", "desc", "anchored", "final", "feasible"}
    expected = (terms["align"] + 0.5 * terms["pred"] + 0.25 * terms["tau"] + 2.0 * terms["desc"]
                + 0.75 * terms["anchored"])
    assert torch.allclose(total, expected)
    assert all(float(terms[k].detach()) > 0 for k in ("align", "pred", "tau", "desc", "anchored"))
    # L_final reads the model's plane path; this model has none; L_feasible is off
    assert float(terms["final"]) == 0.0 and float(terms["feasible"]) == 0.0


def test_feasible_is_the_anchored_decodings_excess_over_the_motors(batch):
    from training.feasibility import ActionDemand, excess

    model, tau1, tau2, words, labels = batch
    domain = get_domain("reacher")
    w = LossWeights(align=0.0, pred=0.0, tau=0.0, desc=0.0, feasible=2.0)
    total, terms = joint_loss(model, tau1, tau2, words, labels, w)
    with torch.no_grad():
        p1 = model.trajectory_encoder(tau1)
        v = model.feedback_encoder(words)
        anchored = torch.from_numpy(anchor(domain.layout, tau1.numpy(), model.trajectory_decoder(p1).numpy(),
                                           model.trajectory_decoder(p1 + v).numpy()))
        want = excess(ActionDemand(), anchored, tau1)
    assert torch.allclose(terms["feasible"], want, rtol=1e-3, atol=1e-6)
    assert torch.allclose(total, 2.0 * terms["feasible"])


def test_anchored_and_final_definitions(batch):
    _, tau1, tau2, words, labels = batch
    domain = get_domain("reacher")
    std = Standardizer(np.zeros(4), np.full(4, 2.0))
    plane_std = Standardizer(np.zeros(2), np.full(2, 0.1))
    model = JointModel(domain.layout, domain.vocab, 32, std, 64, plane_path("reacher"), plane_std)
    _, terms = joint_loss(model, tau1, tau2, words, labels, LossWeights(1, 1, 1, 1, 1, 1))
    with torch.no_grad():
        p1 = model.trajectory_encoder(tau1)
        v = model.feedback_encoder(words)
        raw = model.trajectory_decoder(p1 + v) - model.trajectory_decoder(p1)
        anchored = torch.from_numpy(anchor(domain.layout, tau1.numpy(), np.zeros_like(raw.numpy()), raw.numpy()))
        want = ((anchored - tau2)[:, 1:] / 2.0).pow(2).mean()  # s_0 is never changed
        finals = torch.cat([model.trajectory_decoder(p1 + v), anchored])[:, -1]  # (2b, S)
        tip = torch.from_numpy(domain.plane_path(finals.numpy().astype(np.float64))).float()
        goal = torch.from_numpy(domain.plane_path(torch.cat([tau2, tau2])[:, -1].numpy().astype(np.float64))).float()
        final = (((tip - goal) / 0.1) ** 2).sum(1).mean()
    assert torch.allclose(terms["anchored"], want, atol=1e-5)
    assert torch.allclose(terms["final"], final, rtol=1e-4)


def test_term_definitions(batch):
    model, tau1, tau2, words, labels = batch
    _, terms = joint_loss(model, tau1, tau2, words, labels, LossWeights(1, 1, 1, 1))
    with torch.no_grad():
        p1, p2 = model.trajectory_encoder(tau1), model.trajectory_encoder(tau2)
        v = model.feedback_encoder(words)
        align = ((v - (p2 - p1)) ** 2).sum(1).mean()
        pred = ((model.trajectory_decoder(p1 + v) - tau2) / 2.0).pow(2).mean()  # std 2 -> standardised
        rec = torch.cat([model.trajectory_decoder(p1) - tau1, model.trajectory_decoder(p2) - tau2]) / 2.0
        logp = torch.log(model.feedback_decoder(p2 - p1))  # (b, V) per-group probabilities
        x, y = model.vocab.slices
        desc = -(logp[torch.arange(5), x.start + labels[:, 0]] + logp[torch.arange(5), y.start + labels[:, 1]]).mean()
    assert torch.allclose(terms["align"], align, atol=1e-5)
    assert torch.allclose(terms["pred"], pred, atol=1e-5)
    assert torch.allclose(terms["tau"], rec.pow(2).mean(), atol=1e-5)
    assert torch.allclose(terms["desc"], desc, atol=1e-5)


def test_ablation_switches_terms_off():
    cfg = TrainConfig(domain="nav2d", losses=("align", "desc"), lambda1=3.0, lambda2=0.5)
    assert LossWeights.of(cfg) == LossWeights(align=1.0, pred=0.0, tau=0.0, desc=0.5)
    assert LossWeights.of(TrainConfig(lambda1=2.0)) == LossWeights(1.0, 2.0, 2.0, 1.0)
    extra = TrainConfig(losses=("align", "anchored", "final"), lambda1=2.0, lambda3=4.0)
    assert LossWeights.of(extra) == LossWeights(1.0, 0.0, 0.0, 0.0, anchored=2.0, final=4.0)


def test_outputs_shapes(batch):
    model, tau1, tau2, words, _ = batch
    out = forward(model, tau1, tau2, words)
    assert out.predicted.shape == (5, 51, 4) and out.reconstructed.shape == (10, 51, 4)
    assert out.logits.shape == (5, 6)


def test_feedback_decoder_softmax_per_group(batch):
    model, tau1, *_ = batch
    probs = model.feedback_decoder(torch.randn(7, 32))
    for s in model.vocab.slices:
        assert torch.allclose(probs[:, s].sum(1), torch.ones(7), atol=1e-6)
