"""Adjusted behaviour that starts where the caller's behaviour starts, and that a robot can follow.

The decoder D_tau draws a behaviour from a point; decoding E_tau(tau) + v directly (the paper's
D_tau(E_tau(tau) + v)) returns the decoder's idea of a behaviour near tau, with its own first state and
velocity profile, which for behaviour unlike the training data can be far from the caller's. Anchored
decoding keeps the caller's behaviour and adds only what the feedback changes:

    tau' = tau + A(D_tau(z + v) - D_tau(z)),  z = E_tau(tau)

where A makes the change one a robot can follow from where it is:

1. each non-rate field's change is smoothed over time (a centred moving average of ``SMOOTH_STEPS``
   states, edges held) and faded in from zero at s_0 by a quintic ramp over ``RAMP_STEPS`` states: the
   decoder's per-state errors are independent, and a change that jitters or jumps at the start is one a
   torque-limited arm cannot track;
2. each rate field (``StateField.rate_of``, e.g. theta1_dot of theta1) gets the time derivative of its
   field's change (central differences, ``layout.dt``), so positions and velocities agree.

So tau'[0] = tau[0] exactly, "stay" (v = 0) returns tau itself, and the decoder's reconstruction error,
common to both decodes, cancels. A is linear: :func:`operator` builds it as two (T, T) matrices, which
training applies inside its loss (``training.losses``), and as one (T*S, T*S) matrix on the flattened
change, which serving applies with numpy (:func:`anchor`).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from nudge.layout import TrajectoryLayout

SMOOTH_STEPS = 7
"""States in the moving average that smooths a change (odd)."""
RAMP_STEPS = 10
"""States over which a change fades in from zero at s_0."""


@dataclass(frozen=True, eq=False)
class Operator:
    """The linear map A over the time axis, per column kind."""
    # (T, T): a position field's change -> its anchored change (smoothed, faded in)
    position: np.ndarray
    # (T, T): a position field's change -> the anchored change of its rate field (derivative of the above)
    rate: np.ndarray
    # (S,) for each column, the column whose change it is computed from (itself, or the field it is the rate of)
    source: tuple[int, ...]
    # (S,) whether each column is a rate field
    is_rate: tuple[bool, ...]
    # (T*S, T*S): the whole map on a flattened (t, s) row, change_flat @ flat = anchored change_flat (zeros
    # where a column does not feed another): one matrix product per call instead of a column gather, two
    # products and a select; numpy calls are what a server's call pays for when it finds the caches cold
    # (one Adjust's anchoring after a 2 ms idle gap: 89-106 -> 61-77 us; back to back ~10 us either way;
    # tools/profile_stages.py)
    flat: np.ndarray


@functools.lru_cache(maxsize=None)
def operator(layout: TrajectoryLayout) -> Operator:
    T = layout.length
    half = SMOOTH_STEPS // 2
    smooth = np.zeros((T, T))
    for t in range(T):
        for k in range(t - half, t + half + 1):
            smooth[t, min(max(k, 0), T - 1)] += 1.0 / SMOOTH_STEPS
    s = np.clip(np.arange(T) / RAMP_STEPS, 0.0, 1.0)
    ramp = 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5  # 0 at s_0, 1 from RAMP_STEPS on, zero slope at both ends
    position = ramp[:, None] * smooth  # (T, T)
    diff = np.zeros((T, T))
    for t in range(T):
        lo, hi = max(t - 1, 0), min(t + 1, T - 1)
        diff[t, hi] += 1.0 / ((hi - lo) * layout.dt)
        diff[t, lo] -= 1.0 / ((hi - lo) * layout.dt)
    rate = diff @ position
    rate[0] = 0.0  # s_0 is the caller's, rates included (the ramp's slope there is zero anyway)
    names = [f.name for f in layout.fields]
    source = tuple(names.index(f.rate_of) if f.rate_of else j for j, f in enumerate(layout.fields))
    is_rate = tuple(bool(f.rate_of) for f in layout.fields)
    S = len(names)
    full = np.zeros((T, S, T, S))  # [t, j, u, k]: anchored change (t, j) per raw change (u, k)
    for j in range(S):
        full[:, j, :, source[j]] = rate if is_rate[j] else position
    flat = np.ascontiguousarray(full.reshape(T * S, T * S).T, np.float32)
    return Operator(position.astype(np.float32), rate.astype(np.float32), source, is_rate, flat)


def apply(op: Operator, change: np.ndarray) -> np.ndarray:
    """(..., T, S) raw change -> (..., T, S) anchored change."""
    c = np.asarray(change, np.float32)
    return (c.reshape(*c.shape[:-2], -1) @ op.flat).reshape(c.shape)  # (..., T*S) @ (T*S, T*S)


def anchor(layout: TrajectoryLayout, trajectory: np.ndarray, decoded_from: np.ndarray,
           decoded_to: np.ndarray) -> np.ndarray:
    """trajectory (T, S), D_tau(z) (T, S) and D_tau(z + v) (..., T, S) -> anchored (..., T, S) float32."""
    change = np.asarray(decoded_to, np.float32) - np.asarray(decoded_from, np.float32)
    return np.asarray(trajectory, np.float32) + apply(operator(layout), change)
