"""The fixed 3-D view of an embedding: a mean and three principal directions (numpy only).

Training saves one per domain in the manifest (``projection``); recordings draw every point and vector
through it, so two recordings of one model share their axes.
"""

from __future__ import annotations

import numpy as np


def project(z, mean: np.ndarray, components: np.ndarray) -> np.ndarray:
    """(..., D) points -> (..., 3): ``(z - mean) @ components.T`` with ``mean`` (D,), ``components`` (3, D)."""
    return (np.asarray(z, np.float32) - mean) @ components.T  # (..., D) @ (D, 3) -> (..., 3)


def project_vector(z, v, mean: np.ndarray, components: np.ndarray) -> np.ndarray:
    """Where the vector ``v`` applied at ``z`` points in the view: project(z + v) - project(z)."""
    z = np.asarray(z, np.float32)
    return project(z + np.asarray(v, np.float32), mean, components) - project(z, mean, components)
