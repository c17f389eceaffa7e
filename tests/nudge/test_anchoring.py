"""Anchored decoding: the caller's start, no change for no change, smooth changes with rates that agree."""

import numpy as np

from nudge.anchoring import RAMP_STEPS, anchor, operator
from nudge.domains import get_domain

REACHER = get_domain("reacher")
L = REACHER.layout


def test_the_start_is_the_callers_and_no_change_changes_nothing():
    rng = np.random.default_rng(0)
    tau = rng.normal(size=L.shape).astype(np.float32)
    d_from, d_to = rng.normal(size=L.shape), rng.normal(size=(3, *L.shape))
    out = anchor(L, tau, d_from, d_to)
    assert out.shape == (3, *L.shape)
    np.testing.assert_array_equal(out[:, 0], np.broadcast_to(tau[0], (3, L.state_dim)))
    np.testing.assert_array_equal(anchor(L, tau, d_from, d_from), tau)


def test_a_constant_change_arrives_after_the_ramp_with_consistent_rates():
    tau = np.zeros(L.shape, np.float32)
    change = np.zeros(L.shape)
    change[:, L.column("theta1")] = 0.3
    change[:, L.column("theta1_dot")] = 99.0  # the decoder's own rate change is replaced by the derivative
    out = anchor(L, tau, np.zeros(L.shape), change)
    np.testing.assert_allclose(out[RAMP_STEPS + 3:, L.column("theta1")], 0.3, atol=1e-6)
    rate = np.gradient(out[:, L.column("theta1")], L.dt)
    np.testing.assert_allclose(out[1:-1, L.column("theta1_dot")], rate[1:-1], atol=1e-4)
    assert np.abs(out[:, L.column("theta2")]).max() == 0.0


def test_the_operator_is_linear_and_ignores_a_layout_without_rates():
    nav = get_domain("nav2d").layout
    op = operator(nav)
    assert op.is_rate == (False, False) and op.source == (0, 1)
    rng = np.random.default_rng(1)
    a, b = rng.normal(size=(2, *nav.shape))
    zero = np.zeros(nav.shape, np.float32)
    np.testing.assert_allclose(anchor(nav, zero, zero, a + 2 * b),
                               anchor(nav, zero, zero, a) + 2 * anchor(nav, zero, zero, b), atol=1e-5)


def test_the_flat_operator_is_the_per_column_one():
    """One product with Operator.flat equals each column's (T, T) map applied to its source column."""
    op = operator(L)
    rng = np.random.default_rng(2)
    change = rng.normal(size=(5, *L.shape)).astype(np.float32)
    want = np.stack([change[..., op.source[j]] @ (op.rate if op.is_rate[j] else op.position).T
                     for j in range(L.state_dim)], axis=-1)
    np.testing.assert_allclose(anchor(L, np.zeros(L.shape, np.float32), np.zeros(L.shape), change), want,
                               rtol=1e-5, atol=1e-6)
