"""Anchored decoding against its closed form: a change is smoothed by a centred 7-state moving average
(edges held), faded in by the quintic ramp 10s³ - 15s⁴ + 6s⁵ with s = min(t / 10, 1), and each rate column
gets the central difference of its field's anchored change. Expected values are written from that
formula here, state by state, never by calling the operator; and two invariants hold for any input:
s_0 is the caller's and "stay" changes nothing."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from nudge.anchoring import RAMP_STEPS, SMOOTH_STEPS, anchor, apply, operator
from nudge.domains import get_domain

REACHER = get_domain("reacher").layout
NAV2D = get_domain("nav2d").layout
THETA1, THETA1_DOT = REACHER.column("theta1"), REACHER.column("theta1_dot")


def quintic(t):
    """The documented ramp at state t: 0 at s_0, 1 from state 10 on."""
    s = min(t / 10.0, 1.0)
    return 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5


def test_the_constants_are_the_documented_ones():
    assert (SMOOTH_STEPS, RAMP_STEPS) == (7, 10)


def test_a_constant_change_fades_in_by_the_quintic_ramp():
    T = REACHER.length
    change = np.zeros(REACHER.shape)
    change[:, THETA1] = 0.3  # smoothing a constant leaves it; only the ramp shapes it
    out = anchor(REACHER, np.zeros(REACHER.shape), np.zeros(REACHER.shape), change)
    want = [0.3 * quintic(t) for t in range(T)]
    np.testing.assert_allclose(out[:, THETA1], want, atol=1e-6)
    # by hand at three states: s = 0.5 gives 10/8 - 15/16 + 6/32 = 0.5; s = 0.1 gives 0.00856
    assert abs(out[5, THETA1] - 0.15) < 1e-6
    assert abs(out[1, THETA1] - 0.3 * 0.00856) < 1e-6
    assert out[0, THETA1] == 0.0 and abs(out[10, THETA1] - 0.3) < 1e-6 and abs(out[9, THETA1] - 0.3) > 1e-3


def test_an_impulse_is_spread_over_seven_states():
    T = NAV2D.length
    t0 = 25  # past the ramp and three states from both ends
    change = np.zeros(NAV2D.shape)
    change[t0, 0] = 7.0
    out = anchor(NAV2D, np.zeros(NAV2D.shape), np.zeros(NAV2D.shape), change)
    want = np.zeros(T)
    want[t0 - 3:t0 + 4] = 1.0  # 7 / 7 at each of the seven states around t0
    np.testing.assert_allclose(out[:, 0], want, atol=1e-6)
    assert np.abs(out[:, 1]).max() == 0.0


def test_the_edges_are_held():
    """At the last state the window runs past the end: the states beyond are the last one, so an impulse
    at T-1 counts 4/7 at T-1, 3/7 at T-2, 2/7 at T-3, 1/7 at T-4."""
    T = NAV2D.length
    change = np.zeros(NAV2D.shape)
    change[T - 1, 1] = 7.0
    out = anchor(NAV2D, np.zeros(NAV2D.shape), np.zeros(NAV2D.shape), change)
    want = np.zeros(T)
    want[T - 4:] = [1.0, 2.0, 3.0, 4.0]
    np.testing.assert_allclose(out[:, 1], want, atol=1e-6)


def test_a_rate_column_is_the_central_difference_of_its_field():
    """A ramp-free linear change a·t·dt (t >= 13: past the fade-in and the smoothing window) has rate a;
    the decoder's own rate change is dropped."""
    T, dt = REACHER.length, REACHER.dt
    a = 2.0
    change = np.zeros(REACHER.shape)
    change[:, THETA1] = a * np.arange(T) * dt
    change[:, THETA1_DOT] = 123.0
    out = anchor(REACHER, np.zeros(REACHER.shape), np.zeros(REACHER.shape), change)
    pos = out[:, THETA1].astype(np.float64)
    # the whole rate column: central differences inside, one-sided at both ends, 0 at s_0
    want = np.empty(T)
    want[1:-1] = (pos[2:] - pos[:-2]) / (2 * dt)
    want[-1] = (pos[-1] - pos[-2]) / dt
    want[0] = 0.0
    np.testing.assert_allclose(out[:, THETA1_DOT], want, atol=2e-3)
    np.testing.assert_allclose(out[13:T - 4, THETA1_DOT], a, atol=1e-3)
    np.testing.assert_allclose(pos[13:T - 4], a * np.arange(13, T - 4) * dt, atol=1e-5)
    assert np.abs(out[:, REACHER.column("theta2_dot")]).max() == 0.0


def test_the_operator_matches_its_closed_form_entry_by_entry():
    op = operator(NAV2D)
    T = NAV2D.length
    want = np.zeros((T, T))
    for t in range(T):
        for k in range(t - 3, t + 4):
            want[t, min(max(k, 0), T - 1)] += quintic(t) / 7
    np.testing.assert_allclose(op.position, want, atol=1e-6)


# --- invariants -------------------------------------------------------------------------------------------

def trajectories(layout, lead=()):
    """Float32 arrays of any scale (1e-30 .. 1e30, either sign) from a drawn seed: numpy fills them, which is
    what keeps a 51 x 4 draw fast."""
    @st.composite
    def draw(draw_):
        rng = np.random.default_rng(draw_(st.integers(0, 2 ** 32 - 1)))
        scale = draw_(st.floats(1e-30, 1e30))
        return (rng.standard_normal((*lead, *layout.shape)) * scale).astype(np.float32)

    return draw()


@settings(max_examples=15, deadline=None)
@given(data=st.data(), which=st.sampled_from(["reacher", "nav2d"]), batch=st.integers(0, 3))
def test_the_start_is_the_callers_and_stay_is_exact(data, which, batch):
    layout = REACHER if which == "reacher" else NAV2D
    tau = data.draw(trajectories(layout))
    d_from = data.draw(trajectories(layout))
    lead = (batch,) if batch else ()
    d_to = data.draw(trajectories(layout, lead))
    out = anchor(layout, tau, d_from, d_to)
    assert out.shape == (*lead, *layout.shape) and out.dtype == np.float32
    np.testing.assert_array_equal(out[..., 0, :], np.broadcast_to(tau[0], out[..., 0, :].shape))
    np.testing.assert_array_equal(anchor(layout, tau, d_from, d_from), tau)


def test_the_anchored_trajectory_is_float32_whatever_comes_in():
    """Serving answers float32 (the wire's one type): float64 inputs, as numpy makes them, come out float32."""
    op = operator(REACHER)
    assert (op.position.dtype, op.rate.dtype, op.flat.dtype) == (np.float32,) * 3
    rng = np.random.default_rng(0)
    tau, d_from, d_to = rng.normal(size=(3, *REACHER.shape))  # float64
    assert anchor(REACHER, tau, d_from, d_to).dtype == np.float32
    assert apply(op, d_to - d_from).dtype == np.float32
    np.testing.assert_allclose(anchor(REACHER, tau, d_from, d_to), tau + apply(op, d_to - d_from), atol=1e-5)
