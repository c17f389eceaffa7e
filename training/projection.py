"""Fitting the fixed 3-D view of the embedding: PCA of validation behaviour points, once at export. The
view itself is applied by :func:`nudge.projection.project`, the same function recordings use."""

from __future__ import annotations

import numpy as np


def fit(points: np.ndarray, k: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """(n, dim) points -> mean (dim,), components (k, dim), orthonormal rows, largest variance first.

    Each component's sign is fixed (its largest-magnitude entry positive) so a retrain of the same run
    draws the same picture.
    """
    points = np.asarray(points, np.float64)
    mean = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - mean, full_matrices=False)  # vt: (min(n, dim), dim)
    comps = vt[:k]
    signs = np.sign(comps[np.arange(len(comps)), np.abs(comps).argmax(axis=1)])
    return mean.astype(np.float32), (comps * signs[:, None]).astype(np.float32)
