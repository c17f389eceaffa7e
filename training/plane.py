"""The path on the plane that feedback speaks of, computed inside the trajectory encoder's graph.

Each domain's numpy :meth:`nudge.domains.base.Domain.plane_path` says what the point on the plane is (nav2d:
the agent, reacher: the fingertip); the torch modules here compute the same thing on batches so that the
encoder can read it directly instead of learning forward kinematics from joint angles
(``TrainConfig.plane_features``). ``tests/training/test_plane.py`` checks each against the domain's own.
"""

from __future__ import annotations

import torch
from torch import nn

from nudge.domains import get_domain
from nudge.domains.reacher.spec import LINK0, LINK1


class Fingertip(nn.Module):
    """reacher: (b, T, 4) states -> (b, T, 2) fingertip x, y (metres) by forward kinematics."""

    def __init__(self):
        super().__init__()
        layout = get_domain("reacher").layout
        self.theta1, self.theta2 = layout.column("theta1"), layout.column("theta2")

    def forward(self, trajectory: torch.Tensor) -> torch.Tensor:
        t1 = trajectory[..., self.theta1]
        t12 = t1 + trajectory[..., self.theta2]
        return torch.stack([LINK0 * torch.cos(t1) + LINK1 * torch.cos(t12),
                            LINK0 * torch.sin(t1) + LINK1 * torch.sin(t12)], dim=-1)


class Position(nn.Module):
    """nav2d: (b, T, 2) states -> (b, T, 2) the agent's x, y (the state itself, in field order x, y)."""

    def __init__(self):
        super().__init__()
        layout = get_domain("nav2d").layout
        self.columns = [layout.column("x"), layout.column("y")]

    def forward(self, trajectory: torch.Tensor) -> torch.Tensor:
        return trajectory[..., self.columns]


PLANE_PATHS = {"reacher": Fingertip, "nav2d": Position}
"""Domain name -> its torch plane path."""


def plane_path(domain_name: str) -> nn.Module:
    try:
        return PLANE_PATHS[domain_name]()
    except KeyError:
        raise ValueError(f"no torch plane path for domain {domain_name!r}; known: {sorted(PLANE_PATHS)}") from None
