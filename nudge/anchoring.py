"""Adjusted behaviour that starts where the caller's behaviour starts.

The decoder D_tau draws a behaviour from a point; decoding E_tau(tau) + v directly (the paper's
D_tau(E_tau(tau) + v)) returns the decoder's idea of a behaviour near tau, with its own first state and
velocity profile, which for behaviour unlike the training data can be far from the caller's. Anchored
decoding keeps the caller's behaviour and adds only what the feedback changes:

    tau' = tau + (D_tau(z + v) - D_tau(z)),  z = E_tau(tau),  with the change of s_0 set to zero

so tau'[0] = tau[0] exactly, "stay" (v = 0) returns tau itself, and the decoder's reconstruction error,
common to both decodes, cancels. Training and serving both call :func:`anchor`.
"""

from __future__ import annotations

import numpy as np


def anchor(trajectory: np.ndarray, decoded_from: np.ndarray, decoded_to: np.ndarray) -> np.ndarray:
    """trajectory (T, S), D_tau(z) (T, S) and D_tau(z + v) (..., T, S) -> anchored (..., T, S) float32."""
    change = np.asarray(decoded_to, np.float32) - np.asarray(decoded_from, np.float32)  # (..., T, S)
    change[..., 0, :] = 0.0  # the caller's start is where the robot is: it is not the model's to move
    return np.asarray(trajectory, np.float32) + change
