"""New behaviour styles made from the data's own, in each batch: the same time warp and the same smooth
detour of the joint path applied to both trajectories of a pair.

Callers' behaviour differs from the training families in timing (late, slow, front-loaded reaches) and in
path (through waypoints, the long way, overshooting), while a feedback label depends only on where each
trajectory ends. A pair warped and bent alike keeps its label and its relation (one start, one style, two
targets), and the pair's style is new: the encoder learns that a change of ending is read the same
whatever the path and its timing. Both edits keep each trajectory's first and last state and its rates
consistent with its angles:

* **time warp** ``q'(s) = q(w(s))``, ``w(s) = s + c1 s(1 - s) + c2 s(1 - s)(1 - 2s)`` on normalised time
  s in [0, 1], with |c1| <= 0.7 and |c2| <= 0.3 so that w is monotone (w' >= 0) and fixes both ends; each
  angle is interpolated at the warped times by cubic Hermite with its rate as the slope, and its rate is
  that interpolant's derivative times w'(s) (the last state's too, so a reach still moving at its end
  stays so);
* **detour** ``q' = q + a sin²(π s)`` per joint, a ~ U(-A, A) (``DETOUR_RAD``), with its rate added: zero
  change at both ends, the largest at mid-path. The elbow is kept inside its joint range.

Only layouts with angle fields and their rates take part (the reacher); nav2d's walks are grid paths whose
cells an edit would break, so its config leaves this off.
"""

from __future__ import annotations

import math

import torch

from nudge.domains.reacher.spec import JOINT1_RANGE
from nudge.layout import TrajectoryLayout

WARP_C1 = 0.7
"""Largest |c1| of the warp (a reach front-loaded or late by up to 0.7 / 4 of its duration at mid-path)."""
WARP_C2 = 0.3
"""Largest |c2|: with |c1| <= 0.7 it keeps w' >= 0 (|1 - 6s + 6s²| <= 1 on [0, 1])."""
DETOUR_RAD = 0.35
"""Largest detour of a joint at mid-path (rad)."""
ELBOW_KEEP = JOINT1_RANGE - 0.1
"""The elbow is clipped to ±this (rad) after a detour: inside its joint range."""


def _columns(layout: TrajectoryLayout) -> tuple[list[int], list[int]]:
    """(angle columns, their rate columns), in matching order."""
    rates = [f for f in layout.fields if f.rate_of]
    return [layout.column(f.rate_of) for f in rates], [layout.column(f.name) for f in rates]


def augment_pairs(tau1: torch.Tensor, tau2: torch.Tensor, layout: TrajectoryLayout, probability: float,
                  gen: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:
    """Each pair of (b, T, S) ``tau1``, ``tau2`` warped and bent alike with ``probability`` (new tensors;
    the inputs are not changed)."""
    b, T, _ = tau1.shape
    angles, rates = _columns(layout)
    rows = torch.nonzero(torch.rand(b, generator=gen) < probability).flatten()
    n = len(rows)
    c1 = (torch.rand(n, 1, generator=gen) * 2 - 1) * WARP_C1
    c2 = (torch.rand(n, 1, generator=gen) * 2 - 1) * WARP_C2
    a = (torch.rand(n, len(angles), generator=gen) * 2 - 1) * DETOUR_RAD  # (n, joints)
    if not n:
        return tau1, tau2
    s = torch.linspace(0.0, 1.0, T, dtype=tau1.dtype)[None]  # (1, T)
    w = s + c1 * s * (1 - s) + c2 * s * (1 - s) * (1 - 2 * s)  # (n, T)
    dw = 1 + c1 * (1 - 2 * s) + c2 * (1 - 6 * s + 6 * s ** 2)
    duration = (T - 1) * layout.dt
    bump = torch.sin(math.pi * s) ** 2  # (1, T)
    dbump = math.pi * torch.sin(2 * math.pi * s) / duration
    elbow = layout.column("theta2") if "theta2" in {f.name for f in layout.fields} else None
    out = []
    for tau in (tau1, tau2):
        edited = tau.clone()
        edited[rows] = _edit(tau[rows], w, dw, a, bump, dbump, angles, rates, elbow, layout.dt)
        out.append(edited)
    return out[0], out[1]


def _edit(tau, w, dw, a, bump, dbump, angles, rates, elbow, dt):
    """The warp by cubic Hermite interpolation of each angle with its rate as the slope (rates stay the
    derivative of the angles), then the detour."""
    T = tau.shape[1]
    x = w.clamp(0.0, 1.0) * (T - 1)  # (n, T) fractional sample index
    lo = x.floor().long().clamp(max=T - 2)
    u = (x - lo.to(x.dtype))[..., None]  # (n, T, 1)
    idx = lo[..., None].expand(-1, -1, tau.shape[2])
    p0, p1 = torch.gather(tau, 1, idx), torch.gather(tau, 1, idx + 1)
    q0, q1, v0, v1 = p0[..., angles], p1[..., angles], p0[..., rates] * dt, p1[..., rates] * dt
    h00, h10, h01, h11 = 2 * u ** 3 - 3 * u ** 2 + 1, u ** 3 - 2 * u ** 2 + u, -2 * u ** 3 + 3 * u ** 2, u ** 3 - u ** 2
    d00, d10, d01, d11 = 6 * u ** 2 - 6 * u, 3 * u ** 2 - 4 * u + 1, -6 * u ** 2 + 6 * u, 3 * u ** 2 - 2 * u
    out = p0 * (1 - u) + p1 * u  # fields that are neither angle nor rate: linear
    out[..., angles] = h00 * q0 + h10 * v0 + h01 * q1 + h11 * v1 + a[:, None, :] * bump[..., None]
    rate = (d00 * q0 + d10 * v0 + d01 * q1 + d11 * v1) / dt  # d q / d t at the warped time
    out[..., rates] = rate * dw[..., None] + a[:, None, :] * dbump[..., None]
    if elbow is not None:
        out[..., elbow] = out[..., elbow].clamp(-ELBOW_KEEP, ELBOW_KEEP)
    return out
