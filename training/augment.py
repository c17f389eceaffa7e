"""New behaviour styles made from the data's own, in each batch: the same time warp and the same smooth
detour of the joint path applied to both trajectories of a pair.

Callers' behaviour differs from the training families in timing (late, slow, front-loaded reaches, a
start in mid-motion, an end before the arm settles) and in path (through waypoints, the long way,
overshooting), while a feedback label depends only on where each trajectory ends. A pair warped and bent
alike keeps its relation (one start, one style, two targets), and the pair's style is new: the encoder
learns that a change of ending is read the same whatever the path and its timing. Rates stay consistent
with the angles:

* **time warp** ``q'(s) = q(w(s))``, ``w(s) = b + (e - b) w0(s)``, ``w0(s) = s + c1 s(1 - s) + c2 s(1 -
  s)(1 - 2s)`` on normalised time s in [0, 1], with |c1| <= 0.7 and |c2| <= 0.3 so that w0 is monotone (w0'
  >= 0) and fixes both ends. The window [b, e] is [0, 1] (both ends kept) except for a share of the pairs
  that begin part-way into their motion (b up to ``START_MAX``: a moving start) and a share cut before
  their end (e down to ``END_MIN``: still moving, short of the target). Each angle is interpolated at the
  warped times by cubic Hermite with its rate as the slope, and its rate is that interpolant's derivative
  times w'(s) (the last state's too, so a reach still moving at its end stays so);
* **detour** ``q' = q + a sin²(π s)`` per joint, a ~ U(-A, A) (``DETOUR_RAD``), with its rate added: zero
  change at both ends, the largest at mid-path. The elbow is kept inside its joint range.

A cut pair ends elsewhere, so :func:`styled_pairs` labels every styled pair again from its own final
positions, by the rule that labels the data (:func:`training.data.pairs.label_pairs`).

Only layouts with angle fields and their rates take part (the reacher); nav2d's walks are grid paths whose
cells an edit would break, so its config leaves this off.
"""

from __future__ import annotations

import math

import numpy as np
import torch

from nudge.domains.base import Domain
from nudge.domains.reacher.spec import JOINT1_RANGE
from nudge.layout import TrajectoryLayout
from training.data.pairs import label_pairs

WARP_C1 = 0.7
"""Largest |c1| of the warp (a reach front-loaded or late by up to 0.7 / 4 of its duration at mid-path)."""
WARP_C2 = 0.3
"""Largest |c2|: with |c1| <= 0.7 it keeps w' >= 0 (|1 - 6s + 6s²| <= 1 on [0, 1])."""
DETOUR_RAD = 0.35
"""Largest detour of a joint at mid-path (rad)."""
ELBOW_KEEP = JOINT1_RANGE - 0.1
"""The elbow is clipped to ±this (rad) after a detour: inside its joint range."""
START_SHARE = 0.3
"""Share of styled pairs that begin part-way into their motion."""
START_MAX = 0.25
"""Latest such beginning, as a share of the duration."""
END_SHARE = 0.4
"""Share of styled pairs cut before their end."""
END_MIN = 0.55
"""Earliest such end, as a share of the duration."""


def _columns(layout: TrajectoryLayout) -> tuple[list[int], list[int]]:
    """(angle columns, their rate columns), in matching order."""
    rates = [f for f in layout.fields if f.rate_of]
    return [layout.column(f.rate_of) for f in rates], [layout.column(f.name) for f in rates]


def augment_pairs(tau1: torch.Tensor, tau2: torch.Tensor, layout: TrajectoryLayout, probability: float,
                  gen: torch.Generator, start_share: float = START_SHARE, end_share: float = END_SHARE
                  ) -> tuple[torch.Tensor, torch.Tensor]:
    """Each pair of (b, T, S) ``tau1``, ``tau2`` warped and bent alike with ``probability`` (new tensors;
    the inputs are not changed); of those, ``start_share`` begin part-way into their motion and
    ``end_share`` are cut before their end."""
    b, T, _ = tau1.shape
    angles, rates = _columns(layout)
    rows = torch.nonzero(torch.rand(b, generator=gen) < probability).flatten()
    n = len(rows)
    c1 = (torch.rand(n, 1, generator=gen) * 2 - 1) * WARP_C1
    c2 = (torch.rand(n, 1, generator=gen) * 2 - 1) * WARP_C2
    a = (torch.rand(n, len(angles), generator=gen) * 2 - 1) * DETOUR_RAD  # (n, joints)
    begin = torch.where(torch.rand(n, 1, generator=gen) < start_share,
                        torch.rand(n, 1, generator=gen) * START_MAX, 0.0)
    end = torch.where(torch.rand(n, 1, generator=gen) < end_share,
                      END_MIN + torch.rand(n, 1, generator=gen) * (1 - END_MIN), 1.0)
    if not n:
        return tau1, tau2
    s = torch.linspace(0.0, 1.0, T, dtype=tau1.dtype)[None]  # (1, T)
    span = (end - begin).to(tau1.dtype)
    w = begin + span * (s + c1 * s * (1 - s) + c2 * s * (1 - s) * (1 - 2 * s))  # (n, T)
    dw = span * (1 + c1 * (1 - 2 * s) + c2 * (1 - 6 * s + 6 * s ** 2))
    duration = (T - 1) * layout.dt
    bump = torch.sin(math.pi * s) ** 2  # (1, T)
    dbump = math.pi * torch.sin(2 * math.pi * s) / duration
    elbow = layout.column("theta2") if "theta2" in {f.name for f in layout.fields} else None
    # both trajectories of the styled pairs in one edit: the same warp and detour row for row
    both = _edit(torch.cat([tau1[rows], tau2[rows]]), w.repeat(2, 1), dw.repeat(2, 1), a.repeat(2, 1), bump,
                 dbump, angles, rates, elbow, layout.dt)
    out = []
    for tau, edit in ((tau1, both[:n]), (tau2, both[n:])):
        if n == b:
            out.append(edit)
        else:
            edited = tau.clone()
            edited[rows] = edit
            out.append(edited)
    return out[0], out[1]


def styled_pairs(tau1: torch.Tensor, tau2: torch.Tensor, domain: Domain, gen: torch.Generator
                 ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
    """Every pair of (b, T, S) ``tau1``, ``tau2`` in a new style (:func:`augment_pairs`), labelled again
    from where the styled trajectories end. -> tau_1, tau_2, words (b, V), labels (b, groups)."""
    s1, s2 = augment_pairs(tau1, tau2, domain.layout, 1.0, gen)
    b = len(s1)
    order = np.arange(b)
    labels = label_pairs(domain, torch.cat([s1, s2]).detach().numpy(), order, order + b)
    return s1, s2, torch.from_numpy(domain.vocab.bag_of_words(labels)), torch.from_numpy(labels)


def _edit(tau, w, dw, a, bump, dbump, angles, rates, elbow, dt):
    """The warp by cubic Hermite interpolation of each angle with its rate as the slope (rates stay the
    derivative of the angles), then the detour."""
    T = tau.shape[1]
    x = w.clamp(0.0, 1.0) * (T - 1)  # (n, T) fractional sample index
    lo = x.floor().long().clamp(max=T - 2)
    u = (x - lo.to(x.dtype))[..., None]  # (n, T, 1)
    idx = lo[..., None].expand(-1, -1, tau.shape[2])
    p0, p1 = torch.gather(tau, 1, idx), torch.gather(tau, 1, idx + 1)
    # index_select and index_copy_ with index tensors: list indexing cost several times as much here (profiled)
    angles, rates = torch.tensor(angles), torch.tensor(rates)
    q0, q1 = p0.index_select(-1, angles), p1.index_select(-1, angles)
    v0, v1 = p0.index_select(-1, rates) * dt, p1.index_select(-1, rates) * dt
    u2 = u * u
    u3 = u2 * u
    h00 = 2 * u3 - 3 * u2 + 1  # Hermite basis: h01 = 1 - h00, and its derivative d01 = -d00
    angle = h00 * (q0 - q1) + q1 + (u3 - 2 * u2 + u) * v0 + (u3 - u2) * v1 + a[:, None, :] * bump[..., None]
    slope = (6 * u2 - 6 * u) * (q0 - q1) + (3 * u2 - 4 * u + 1) * v0 + (3 * u2 - 2 * u) * v1  # d q / d u
    rate = slope / dt * dw[..., None] + a[:, None, :] * dbump[..., None]
    out = p0 * (1 - u) + p1 * u  # fields that are neither angle nor rate: linear
    out.index_copy_(-1, angles, angle)
    out.index_copy_(-1, rates, rate)
    if elbow is not None:
        out[..., elbow] = out[..., elbow].clamp(-ELBOW_KEEP, ELBOW_KEEP)
    return out
