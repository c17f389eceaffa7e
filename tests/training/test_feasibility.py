"""The motors' demand of a reacher trajectory (training.feasibility) and the decoder's derived rates."""

from __future__ import annotations

import numpy as np
import torch

from nudge.domains import REACHER
from nudge.domains.reacher.sim import ReacherSim, initial_state, inverse_kinematics, minimum_jerk, sample_target, track
from training.feasibility import ELBOW_MAX, ActionDemand, excess
from training.model import Standardizer, TrajectoryDecoder

L = REACHER.layout


def _tracked(seed: int, steps: int):
    rng = np.random.default_rng(seed)
    theta, rate = initial_state(rng)
    goal = inverse_kinematics(sample_target(rng), near=theta)
    return track(ReacherSim(), minimum_jerk(theta, rate, goal, steps))


def test_demand_of_a_recorded_episode_is_the_action_mujoco_applied():
    demand = ActionDemand()
    for seed, steps in ((0, 30), (1, 12), (2, 45)):
        tr = _tracked(seed, steps)
        asked = demand(torch.from_numpy(tr.states[None]))[0].numpy()
        # MuJoCo held each action for the step; the states' own acceleration over it asks the same torque,
        # to the small change of the mass matrix within a step
        np.testing.assert_allclose(asked, tr.actions, atol=0.01 + 0.02 * np.abs(tr.actions).max())


def test_excess_is_zero_for_the_original_and_grows_with_a_sharp_change():
    demand = ActionDemand()
    tau = torch.from_numpy(_tracked(3, 20).states[None])
    assert float(excess(demand, tau, tau)) == 0.0
    jump = tau.clone()
    v = L.column("theta2_dot")
    # a 50 rad/s spike of the elbow rate at one state: the steps into and out of it accelerate by
    # ±2500 rad/s², which the elbow's inertia (at least its armature, 1 kg·m²) turns into >= 2500 N·m,
    # 12.5 units of the gear's 200: two steps exceed what the original asked there (within the motors'
    # range, at most 1) by 11.5 or more
    jump[0, 25, v] += 50.0
    assert float(excess(demand, jump, tau)) >= 2 * (2500 / 200 - 1.0) ** 2 * 0.99


def test_excess_counts_an_elbow_past_its_limit_step_by_step():
    demand = ActionDemand()
    tau = torch.from_numpy(_tracked(4, 30).states[None])
    bent = tau.clone()
    q = L.column("theta2")
    # held at 3.25 rad for the last 10 states (rates untouched, so no torque is asked for it): 0.3 rad past
    # ELBOW_MAX, or past the original's own angle where that was further out
    bent[0, 41:, q] = 3.25
    want = float((torch.relu(3.25 - torch.clamp(tau[0, 41:, q].abs(), min=ELBOW_MAX)) ** 2).sum())
    assert want > 0
    np.testing.assert_allclose(float(excess(demand, bent, tau)), want, rtol=1e-5)


def test_derived_rates_are_the_central_differences_of_the_decoded_angles():
    torch.manual_seed(0)
    std = Standardizer(np.array([0.1, -0.2, 0.5, 1.0]), np.array([1.0, 1.5, 4.0, 6.0]))
    dec = TrajectoryDecoder(L, 8, std, hidden=32, derived_rates=True)
    out = dec(torch.randn(5, 8)).detach().numpy().astype(np.float64)
    for angle, rate in (("theta1", "theta1_dot"), ("theta2", "theta2_dot")):
        want = np.gradient(out[..., L.column(angle)], L.dt, axis=1)  # central inside, one-sided at the ends
        np.testing.assert_allclose(out[..., L.column(rate)], want, rtol=1e-4, atol=1e-3)
    # the losses read the same values standardised
    z = torch.randn(3, 8)
    np.testing.assert_allclose(dec.standardized(z).detach().numpy(), std.normalize(dec(z)).detach().numpy(),
                               rtol=1e-5, atol=1e-5)
