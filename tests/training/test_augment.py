"""New behaviour styles for the encoder (training.augment), against their closed form: a joint moving at a
constant rate v from q0 becomes q0 + v T w(s) + a sin²(π s), w(s) = b + (e - b) w0(s), w0(s) = s + c1 s(1 -
s) + c2 s(1 - s)(1 - 2s), with rate v w'(s) + a π sin(2π s) / T (the cubic Hermite interpolant of a line is
the line itself). The coefficients are read back from that form and checked against their documented
bounds; without a window (b = 0, e = 1) both ends are kept, so the pair's label is, and a styled pair that
ends elsewhere is labelled again from where it ends (checked by forward kinematics here)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from nudge.domains import get_domain
from nudge.domains.reacher.spec import LINK0, LINK1, THRESHOLD
from training.augment import (DETOUR_RAD, END_MIN, START_MAX, WARP_C1, WARP_C2, augment_pairs,
                              styled_pairs)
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


def _read_back(out: np.ndarray, rates=(0.8, -0.5), starts=(0.3, 1.0)):
    """A styled line's (b, e, c1, c2, a_0, a_1): q_j - q0_j = v_j T (b + (e - b) w0(s)) + a_j bump is linear
    in (b, e - b, (e - b) c1, (e - b) c2, a_0, a_1), fitted on both joints' angles."""
    s = np.linspace(0.0, 1.0, T)
    bump = np.sin(math.pi * s) ** 2
    b1, b2 = s * (1 - s), s * (1 - s) * (1 - 2 * s)
    rows = [np.stack([rates[j] * DURATION * np.ones(T), rates[j] * DURATION * s, rates[j] * DURATION * b1,
                      rates[j] * DURATION * b2, bump * (j == 0), bump * (j == 1)], axis=1) for j in range(2)]
    rhs = [out[:, Q[j]] - starts[j] for j in range(2)]
    (b, span, x1, x2, *a), *_ = np.linalg.lstsq(np.concatenate(rows), np.concatenate(rhs), rcond=None)
    return b, b + span, x1 / span, x2 / span, a


@pytest.mark.parametrize("window", [False, True])
def test_a_line_is_warped_and_bent_as_the_closed_form_says(window):
    tau = lines(64)
    shares = dict(start_share=1.0, end_share=1.0) if window else dict(start_share=0.0, end_share=0.0)
    a1, a2 = augment_pairs(tau, tau.clone(), L, 1.0, torch.Generator().manual_seed(3), **shares)
    assert torch.equal(a1, a2)  # a pair is warped and bent alike
    s = np.linspace(0.0, 1.0, T)
    bump, dbump = np.sin(math.pi * s) ** 2, math.pi * np.sin(2 * math.pi * s) / DURATION
    rates, starts = (0.8, -0.5), (0.3, 1.0)
    for k in range(len(a1)):
        out = a1[k].numpy()
        b, e, c1, c2, a = _read_back(out)
        assert abs(c1) <= WARP_C1 + 1e-6 and abs(c2) <= WARP_C2 + 1e-6
        assert all(abs(x) <= DETOUR_RAD + 1e-6 for x in a)
        if window:
            assert -1e-6 <= b <= START_MAX + 1e-6 and END_MIN - 1e-6 <= e <= 1 + 1e-6
        else:
            assert abs(b) < 1e-9 and abs(e - 1) < 1e-9
        w = b + (e - b) * (s + c1 * s * (1 - s) + c2 * s * (1 - s) * (1 - 2 * s))
        dw = (e - b) * (1 + c1 * (1 - 2 * s) + c2 * (1 - 6 * s + 6 * s ** 2))
        for j in range(2):
            np.testing.assert_allclose(out[:, Q[j]], starts[j] + rates[j] * DURATION * w + a[j] * bump, atol=1e-6)
            np.testing.assert_allclose(out[:, V[j]], rates[j] * dw + a[j] * dbump, atol=1e-6)
        if not window:
            # both ends kept: the first state's angles and the last state's (so the pair's label)
            np.testing.assert_allclose(out[[0, -1]][:, Q], tau[0][[0, -1]][:, Q].numpy(), atol=1e-12)


def test_a_styled_pair_is_labelled_by_where_it_ends():
    # the second trajectory's shoulder ends 0.175 rad further (~3 cm of fingertip): cut short, some end within
    # a threshold of the first
    tau1, tau2 = lines(256, rates=(0.2, 0.0)), lines(256, rates=(0.2 + 0.175 / DURATION, 0.0))
    s1, s2, words, labels = styled_pairs(tau1.float(), tau2.float(), get_domain("reacher"),
                                         torch.Generator().manual_seed(5))

    def tip(tau):  # fingertip at the last state, by hand
        t1, t2 = tau[:, -1, Q[0]].double().numpy(), tau[:, -1, Q[1]].double().numpy()
        return np.stack([LINK0 * np.cos(t1) + LINK1 * np.cos(t1 + t2), LINK0 * np.sin(t1) + LINK1 * np.sin(t1 + t2)], 1)

    moved = tip(s2) - tip(s1)
    expected = (moved > -THRESHOLD).astype(int) + (moved > THRESHOLD).astype(int)  # (n, 2): 0 less, 1 same, 2 more
    np.testing.assert_array_equal(labels.numpy(), expected)
    np.testing.assert_array_equal(words.numpy(), get_domain("reacher").vocab.bag_of_words(expected))
    unstyled = tip(tau2) - tip(tau1)
    original = (unstyled > -THRESHOLD).astype(int) + (unstyled > THRESHOLD).astype(int)
    assert (expected != original).any(axis=1).mean() > 0.02  # cuts do move ends across a threshold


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
