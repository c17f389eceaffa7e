"""New behaviour styles for the encoder (training.augment), against their closed form: a joint moving at a
constant rate v from q0 becomes q0 + v T w(s) + a sin²(π s), w(s) = s + c1 s(1 - s) + c2 s(1 - s)(1 - 2s),
with rate v w'(s) + a π sin(2π s) / T (the cubic Hermite interpolant of a line is the line itself). The
coefficients are read back from that form and checked against their documented bounds; both ends are kept,
so the pair's label is."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from nudge.domains import get_domain
from training.augment import DETOUR_RAD, WARP_C1, WARP_C2, augment_pairs
from training.config import TrainConfig

L = get_domain("reacher").layout
T = L.length
DURATION = (T - 1) * L.dt
Q = [L.column("theta1"), L.column("theta2")]
V = [L.column("theta1_dot"), L.column("theta2_dot")]


def lines(b: int, rates=(0.8, -0.5), start=(0.3, 1.0)) -> torch.Tensor:
    """(b, T, S): each joint at a constant rate from its start."""
    t = torch.arange(T, dtype=torch.float64) * L.dt
    out = torch.zeros(b, T, L.shape[1], dtype=torch.float64)
    for j in range(2):
        out[:, :, Q[j]] = start[j] + rates[j] * t
        out[:, :, V[j]] = rates[j]
    return out


def test_a_line_is_warped_and_bent_as_the_closed_form_says():
    tau = lines(64)
    a1, a2 = augment_pairs(tau, tau.clone(), L, 1.0, torch.Generator().manual_seed(3))
    assert torch.equal(a1, a2)  # a pair is warped and bent alike
    s = np.linspace(0.0, 1.0, T)
    bump, dbump = np.sin(math.pi * s) ** 2, math.pi * np.sin(2 * math.pi * s) / DURATION
    rates, starts = (0.8, -0.5), (0.3, 1.0)
    b1, b2 = s * (1 - s), s * (1 - s) * (1 - 2 * s)
    for k in range(len(a1)):
        out = a1[k].numpy()
        # q_j - q0_j - v_j T s = v_j T (c1 b1 + c2 b2) + a_j bump: linear in (c1, c2, a_0, a_1); fitted on
        # both joints' angles, then every angle and rate must follow the form exactly
        rows = [np.stack([rates[j] * DURATION * b1, rates[j] * DURATION * b2, bump * (j == 0), bump * (j == 1)],
                         axis=1) for j in range(2)]
        rhs = [out[:, Q[j]] - starts[j] - rates[j] * DURATION * s for j in range(2)]
        (c1, c2, *a), *_ = np.linalg.lstsq(np.concatenate(rows), np.concatenate(rhs), rcond=None)
        assert abs(c1) <= WARP_C1 + 1e-6 and abs(c2) <= WARP_C2 + 1e-6
        assert all(abs(x) <= DETOUR_RAD + 1e-6 for x in a)
        w = s + c1 * b1 + c2 * b2
        dw = 1 + c1 * (1 - 2 * s) + c2 * (1 - 6 * s + 6 * s ** 2)
        for j in range(2):
            np.testing.assert_allclose(out[:, Q[j]], starts[j] + rates[j] * DURATION * w + a[j] * bump, atol=1e-9)
            np.testing.assert_allclose(out[:, V[j]], rates[j] * dw + a[j] * dbump, atol=1e-9)
        # both ends kept: the first state's angles and the last state's (so the pair's label)
        np.testing.assert_allclose(out[[0, -1]][:, Q], tau[0][[0, -1]][:, Q].numpy(), atol=1e-12)


def test_probability_zero_changes_nothing_and_the_inputs_are_never_written():
    tau = lines(8)
    kept = tau.clone()
    a1, a2 = augment_pairs(tau, tau, L, 0.0, torch.Generator().manual_seed(0))
    assert torch.equal(a1, kept) and torch.equal(a2, kept)
    augment_pairs(tau, tau, L, 1.0, torch.Generator().manual_seed(0))
    assert torch.equal(tau, kept)


def test_the_elbow_stays_inside_its_joint_range():
    tau = lines(64, rates=(0.0, 0.0), start=(0.0, 2.85))
    a1, _ = augment_pairs(tau, tau, L, 1.0, torch.Generator().manual_seed(1))
    assert a1[..., Q[1]].abs().max().item() <= 2.9


@pytest.mark.parametrize("kw, needle", [(dict(domain="reacher", augment=1.5), "augment is 1.5; expected a share"),
                                        (dict(domain="nav2d", augment=0.5), "only the reacher")])
def test_the_config_refuses_what_it_cannot_do(kw, needle):
    with pytest.raises(ValueError, match=needle):
        TrainConfig(**kw)


def test_a_run_with_styles_logs_the_style_terms_by_name():
    from training import presets
    from training.pipeline import data_for
    from training.train import train

    cfg = presets.config("tiny", "reacher", "grouped", progress=False, epochs=2, evals=2, augment=1.0)
    r = train(cfg, *data_for(cfg))
    row = r.history[-1]
    assert {"train_style_desc", "train_style_align"} <= set(row)
    assert all(math.isfinite(row[k]) and row[k] >= 0 for k in ("train_style_desc", "train_style_align"))
