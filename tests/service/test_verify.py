"""Verification: an expert's reach to the moved target passes for its direction and fails for the opposite;
poor tracking fails; nav2d walks are legal and jumps are not."""

import threading

import numpy as np
import pytest

from nudge.domains import NAV2D, REACHER
from nudge.domains.nav2d import grid as nav2d_grid
from nudge.domains.nav2d import spec as nav2d
from nudge.domains.reacher import sim as rs
from nudge.domains.reacher import spec as reacher
from nudge.domains.reacher.sim import thread_sim
from nudge.errors import InvalidInput
from nudge.judging import ANGLE_THRESHOLD_DEG
from service.verify import verify

TRACKING_RMSE_MAX = REACHER.tracking_rmse_max

R, N = REACHER, NAV2D
STAY = R.label_of_displacement(np.zeros(2))


@pytest.fixture(scope="module")
def pairs():
    """(original, {k: moved}) for a few starts: the expert reaching a target and the target + STEP·u_k."""
    sim, rng, out = rs.ReacherSim(), np.random.default_rng(0), []
    while len(out) < 3:
        th, thd = rs.initial_state(rng)
        target = rs.sample_target(rng)
        # keep every moved target inside the arm's reach, so the pair is the data set's kind of pair
        if np.linalg.norm(target) > reacher.TARGET_RADIUS - reacher.STEP:
            continue
        first = rs.expert(sim, th, thd, target).states
        moved = {k: rs.expert(sim, th, thd, target + reacher.STEP * reacher.direction_vector(k)).states
                 for k in range(reacher.DIRECTIONS)}
        out.append((first, moved))
    return out


def test_reach_to_moved_target_passes_for_its_direction(pairs):
    for first, moved in pairs:
        for k, second in moved.items():
            u = reacher.direction_vector(k)
            v = verify(R, first, second, R.label_of_displacement(reacher.STEP * u))
            assert v.passed and v.direction_ok, v.summary
            assert v.angle_deg < 5.0 and v.angle_threshold_deg == ANGLE_THRESHOLD_DEG
            np.testing.assert_allclose(v.requested_direction, u, atol=1e-12)
            assert v.tracking_rmse < 1e-3
            assert v.realized.shape == R.layout.shape and v.actions.shape == (reacher.EPISODE_STEPS, 2)
            assert np.abs(v.actions).max() <= 1.0
            np.testing.assert_allclose(v.realized_change, v.realized_final - v.original_final)
            assert np.linalg.norm(v.realized_change) == pytest.approx(reacher.STEP, abs=1e-3)
            np.testing.assert_allclose(v.decoded_final, v.realized_final, atol=1e-3)
            assert "passed" in v.summary and "cm" in v.summary and R.render(v_label(k)) in v.summary


def test_the_verdict_names_what_executed_it(pairs):
    """Away from the elbow's limit the identified dynamics track it, no MuJoCo step; driven into the limit,
    MuJoCo steps it; nav2d walks its grid. The summary says which, in words."""
    first, moved = pairs[0]
    clear = verify(R, first, moved[2], v_label(2))
    assert clear.executed_by == "identified-dynamics"
    assert clear.summary.endswith("rad (tracked with MuJoCo's identified dynamics)"), clear.summary
    into_the_limit = first.copy()
    into_the_limit[:, R.layout.column("theta2")] = np.linspace(0, reacher.JOINT1_RANGE + 0.2, R.layout.length)
    limited = verify(R, first, into_the_limit, v_label(2))
    assert limited.executed_by == "mujoco" and limited.summary.endswith(" (stepped in MuJoCo)"), limited.summary
    a, b = _nav_pair(np.random.default_rng(1))
    walked = verify(N, a, b, N.label_of_displacement(b[-1] - a[-1]))
    assert walked.executed_by == "grid-walk" and "legal moves" in walked.summary


def v_label(k):
    return R.label_of_displacement(reacher.STEP * reacher.direction_vector(k))


def test_opposite_and_perpendicular_feedback_fail(pairs):
    first, moved = pairs[0]
    for k, second in moved.items():
        opposite = verify(R, first, second, v_label((k + 4) % 8))
        assert not opposite.passed and not opposite.direction_ok, opposite.summary
        assert opposite.angle_deg > 170.0
        assert "failed" in opposite.summary
        perpendicular = verify(R, first, second, v_label((k + 2) % 8))
        assert not perpendicular.passed and perpendicular.angle_deg == pytest.approx(90.0, abs=5.0)
        # one direction away (45°) is the edge; the realized change sits right at it, numerically either side
        assert verify(R, first, second, v_label((k + 1) % 8)).angle_deg == pytest.approx(45.0, abs=5.0)


def test_lambda_sign_and_zero(pairs):
    first, moved = pairs[0]
    right = v_label(0)
    assert verify(R, first, moved[0], right, scale=2.0).passed
    assert verify(R, first, moved[0], right, scale=0.5).passed
    back = verify(R, first, moved[4], right, scale=-1.0)
    assert back.passed, back.summary
    np.testing.assert_allclose(back.requested_direction, [-1.0, 0.0])
    assert not verify(R, first, moved[0], right, scale=-1.0).passed
    # λ = 0 asks for no change
    zero = verify(R, first, first, right, scale=0.0)
    assert zero.passed and zero.angle_deg is None
    np.testing.assert_array_equal(zero.requested_direction, [0.0, 0.0])
    assert not verify(R, first, moved[0], right, scale=0.0).passed


def test_stay_passes_only_without_a_change(pairs):
    first, moved = pairs[1]
    same = verify(R, first, first, STAY)
    assert same.passed and same.direction_ok, same.summary
    assert np.abs(same.realized_change).max() < 1e-3
    for second in moved.values():
        v = verify(R, first, second, STAY)
        assert not v.passed and "stay" in v.summary


def test_poor_tracking_fails_even_in_the_right_direction(pairs):
    first, moved = pairs[2]
    jumpy = moved[0].astype(np.float64).copy()
    # jitter of ±0.4 rad every step: no arm at 200 N·m follows it, yet the final state is the right one
    jumpy[1:-1, R.layout.column("theta1")] += 0.4 * (-1.0) ** np.arange(1, R.layout.length - 1)
    v = verify(R, first, jumpy, v_label(0))
    assert v.tracking_rmse > TRACKING_RMSE_MAX
    assert v.direction_ok and not v.passed, v.summary
    assert f"> {TRACKING_RMSE_MAX} rad" in v.summary


def test_reacher_rejects_bad_inputs(pairs):
    first, _ = pairs[0]
    with pytest.raises(InvalidInput, match=r"\(51, 4\)"):
        verify(R, first, first[:-1], STAY)
    bad = first.copy()
    bad[3, 1] = np.nan
    with pytest.raises(InvalidInput, match="non-finite"):
        verify(R, first, bad, STAY)
    with pytest.raises(InvalidInput):
        verify(R, first, first, (5, 1))


def test_one_simulator_per_thread():
    seen = {}

    def grab(i):
        seen[i] = (thread_sim(), thread_sim())

    threads = [threading.Thread(target=grab, args=(i,)) for i in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(a is b for a, b in seen.values())
    assert len({id(a) for a, _ in seen.values()}) == 3
    assert len({id(a.model) for a, _ in seen.values()}) == 1


def test_parallel_verification_is_deterministic(pairs):
    first, moved = pairs[0]
    want = verify(R, first, moved[2], v_label(2))
    got = [None] * 4

    def run(i):
        got[i] = [verify(R, first, moved[2], v_label(2)) for _ in range(5)]

    threads = [threading.Thread(target=run, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for vs in got:
        for v in vs:
            np.testing.assert_array_equal(v.realized, want.realized)
            assert v.summary == want.summary


def _nav_pair(rng, start=(5, 6), first_target=(12, 20), second_target=(19, 17)):
    return nav2d_grid.walk(start, first_target, rng), nav2d_grid.walk(start, second_target, rng)


def test_nav2d_walk_is_legal_and_its_change_passes():
    a, b = _nav_pair(np.random.default_rng(1))
    label = N.label_of_displacement(b[-1] - a[-1])
    v = verify(N, a, b, label)
    assert v.passed and v.direction_ok, v.summary
    assert v.actions is None and v.tracking_rmse < 1e-6 and v.angle_deg < 1.0
    np.testing.assert_allclose(v.realized, b, atol=1e-6)  # a legal walk is followed exactly
    np.testing.assert_allclose(v.realized_change / nav2d.CELL, [7, -3], atol=1e-5)
    np.testing.assert_allclose(v.requested_direction, np.array([7, -3]) / np.hypot(7, -3))
    assert "legal moves" in v.summary and "passed" in v.summary
    opposite = verify(N, a, b, N.label_of_displacement(a[-1] - b[-1]))
    assert not opposite.passed and not opposite.direction_ok
    stay = N.label_of_displacement(np.zeros(2))
    assert verify(N, a, a, stay).passed and not verify(N, a, b, stay).passed


def test_nav2d_executes_a_smooth_path_as_a_walk():
    # the decoder's kind of output: the mean of the walks, a diagonal a fraction of a cell per axis per step
    a, b = _nav_pair(np.random.default_rng(2))
    start, end = b[0].astype(np.float64), b[-1].astype(np.float64)
    t = np.minimum(np.arange(N.layout.length) / 10, 1.0)[:, None]
    smooth = (start + t * (end - start)).astype(np.float32)
    v = verify(N, a, smooth, N.label_of_displacement(b[-1] - a[-1]))
    assert v.passed, v.summary
    steps = np.abs(np.diff(np.rint(v.realized / nav2d.CELL), axis=0)).sum(axis=1)
    assert steps.max() == 1 and np.allclose(v.realized / nav2d.CELL, np.rint(v.realized / nav2d.CELL))
    np.testing.assert_allclose(v.realized_final, b[-1], atol=1e-6)
    assert v.tracking_rmse > 0  # the walk is not the diagonal it followed
    # a jump is followed as far as one move per step allows: still a legal walk
    jumped = b.copy()
    jumped[30:, N.layout.column("x")] = np.clip(jumped[30:, N.layout.column("x")] + 2 * nav2d.CELL, 0, 1)
    v = verify(N, a, jumped, N.label_of_displacement(jumped[-1] - a[-1]))
    assert v.passed and np.abs(np.diff(np.rint(v.realized / nav2d.CELL), axis=0)).sum(axis=1).max() == 1


def test_verification_needs_no_domain_table():
    from nudge.domains.nav2d.domain import Nav2D
    from nudge.domains.nav2d.grid import walk

    # a domain the service has never heard of verifies through its own facts
    class Grid(Nav2D):
        name = "grid"

    before = walk((3, 4), (10, 10), np.random.default_rng(1))
    after = walk((3, 4), (7, 10), np.random.default_rng(1))
    label = NAV2D.parse("move 3 left")
    got, want = verify(Grid(), before, after, label), verify(NAV2D, before, after, label)
    assert got.passed and (got.summary, got.direction_ok) == (want.summary, want.direction_ok)
    assert got.summary.startswith("agent moved 3.0 cells")


def test_executions_share_a_pool_of_simulators_not_one_per_thread():
    """The server's pool has many threads; one MjData per thread grew its memory without bound."""
    from nudge.domains.reacher import single

    first, moved = load_pairs_for_pool()
    before = len(single._pool)
    threads = [threading.Thread(target=verify, args=(R, first, moved, STAY)) for _ in range(12)]
    for t in threads:  # one after the other: a single simulator serves them all
        t.start()
        t.join()
    assert len(single._pool) == max(before, 1)


def load_pairs_for_pool():
    from clients.examples import example_trajectory

    x = example_trajectory("reacher").astype(np.float32)
    return x, x


def test_verify_many_wants_one_label_scale_and_ask_per_trajectory():
    from nudge.domains.nav2d.grid import walk
    from service.verify import verify_many

    before = walk((3, 4), (10, 10), np.random.default_rng(1))
    afters = [walk((3, 4), (7, 10), np.random.default_rng(1)), walk((3, 4), (13, 10), np.random.default_rng(1))]
    left3, right3 = NAV2D.parse("move 3 left"), NAV2D.parse("move 3 right")
    got = verify_many(N, before, afters, [left3, right3], [1.0, 1.0])
    assert [v.passed for v in got] == [True, True]
    assert [v.passed for v in verify_many(N, before, afters, [right3, left3], [1.0, 1.0])] == [False, False]
    for labels, scales, message in [([left3], [1.0, 1.0], "1 labels and 2 scales"),
                                    ([left3, right3], [1.0], "2 labels and 1 scales"),
                                    ([left3, right3, left3], [1.0] * 3, "2 decoded trajectories for 2 originals, 3")]:
        with pytest.raises(InvalidInput, match=message):
            verify_many(N, before, afters, labels, scales)
    with pytest.raises(InvalidInput, match="3 decoded trajectories for 2 originals"):
        verify_many(N, np.stack([before, before]), afters + afters[:1], [left3] * 3, [1.0] * 3)
    with pytest.raises(InvalidInput, match="1 sized asks for 2 decoded trajectories"):
        verify_many(N, before, afters, [left3, right3], [1.0, 1.0], asked=[None])
