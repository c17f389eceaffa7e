"""What a reacher trajectory asks of the motors: the actions that would produce its motion exactly.

The service executes an adjusted trajectory with a torque-limited computed-torque tracker
(:func:`nudge.domains.reacher.sim.track`); where the trajectory needs more torque than the motors give
(|action| > 1, gear 200 N·m), the tracker saturates, falls behind and the answer fails its tracking check.
For the desired motion s_t -> s_{t+1} the tracker's feed-forward acceleration is (v_{t+1} - v_t) / dt, so the
action asked at step t is

    u_t = (M(q2_t) a_t + c(q_t, v_t) + damping v_t) / gear

with M, c and the damping the arm's own, identified from MuJoCo (:mod:`nudge.domains.reacher.dynamics`).
L_feasible penalises the anchored decoding's demand above :data:`HEADROOM` of the control range where the
caller's own trajectory did not already ask as much (a change may not make a behaviour harder to follow
than the original was), and an elbow beyond :data:`ELBOW_MAX`, where the joint limit stops it.
"""

from __future__ import annotations

import torch
from torch import nn

from nudge.domains import REACHER
from nudge.domains.reacher.spec import JOINT1_RANGE

HEADROOM = 0.8
"""Share of the control range a decoded change may ask for: the rest is the tracker's for correcting errors."""
ELBOW_MAX = JOINT1_RANGE - 0.05
"""Largest |theta2| (rad) a decoded trajectory may ask for before the joint limit's soft constraint acts."""


class ActionDemand(nn.Module):
    """(b, T, 4) physical reacher trajectories -> (b, T-1, 2) the actions that produce each step's motion."""

    def __init__(self):
        super().__init__()
        from nudge.domains.reacher.dynamics import identify
        from nudge.domains.reacher.sim import load_model

        dyn = identify(load_model())
        for name in ("A", "B", "C"):
            self.register_buffer(name, torch.tensor(getattr(dyn, name), dtype=torch.float32))
        self.register_buffer("damping", torch.tensor(dyn.damping, dtype=torch.float32))
        self.register_buffer("gear", torch.tensor(dyn.gear, dtype=torch.float32))
        layout = REACHER.layout
        self.q = [layout.column("theta1"), layout.column("theta2")]
        self.v = [layout.column("theta1_dot"), layout.column("theta2_dot")]
        self.dt = layout.dt

    def forward(self, trajectory: torch.Tensor) -> torch.Tensor:
        q2 = trajectory[:, :-1, self.q[1]]  # (b, T-1)
        v = trajectory[:, :, self.v]  # (b, T, 2)
        acc = (v[:, 1:] - v[:, :-1]) / self.dt  # (b, T-1, 2)
        v0, v1 = v[:, :-1, 0], v[:, :-1, 1]
        cos, sin = torch.cos(q2)[..., None, None], torch.sin(q2)[..., None, None]
        mass = self.A + self.B * cos + self.C * sin  # (b, T-1, 2, 2)
        dm = self.C * cos - self.B * sin
        d00, d01, d11 = dm[..., 0, 0], dm[..., 0, 1], dm[..., 1, 1]
        # Coriolis and centrifugal forces from dM/dq2, as nudge.domains.reacher.dynamics.ArmDynamics.bias
        c0 = v1 * (d00 * v0 + d01 * v1)
        c1 = v1 * (d01 * v0 + d11 * v1) - 0.5 * (d00 * v0 * v0 + 2.0 * d01 * v0 * v1 + d11 * v1 * v1)
        torque = (mass @ acc[..., None])[..., 0] + torch.stack([c0, c1], -1) + self.damping * v[:, :-1]
        return torque / self.gear


def excess(demand: ActionDemand, returned: torch.Tensor, original: torch.Tensor) -> torch.Tensor:
    """Squared excess of ``returned`` (b, T, 4) over what the motors can follow, physical units, summed over
    the steps and joints of a trajectory and averaged over the batch: its action demand above HEADROOM and
    above ``original``'s own at that step, and its elbow beyond ELBOW_MAX and beyond ``original``'s own
    (MuJoCo's soft limit lets a recorded elbow overshoot it). Summed over time because one trajectory that
    breaks the limits for a few steps fails as a whole; a mean over the steps would hide it in the batch."""
    asked, had = demand(returned).abs(), demand(original).abs()
    over = torch.relu(asked - torch.clamp(had, min=HEADROOM))
    q2 = demand.q[1]
    elbow = torch.relu(returned[..., q2].abs() - torch.clamp(original[..., q2].abs(), min=ELBOW_MAX))
    return (over ** 2).sum(dim=(1, 2)).mean() + (elbow ** 2).sum(dim=1).mean()
