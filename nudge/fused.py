"""What the optional fused Adjust graph (``nudge.manifest.optional_graphs``) must compute, and the check that
it does: training runs it on the graph it writes (``training/fused.py``), every server on the graph it loads
(``service/fused.py``). Numpy only; the graphs are passed in as functions.

The check runs both paths on probe inputs (one trajectory, and batches): the fused graph, and the four
graphs' encoder and decoder with numpy's anchoring and reconstruction error as the engine computes them.
The outputs the exported graphs compute (z, D_tau(z + v), and E_tau of the fused graph's own two answers,
where it has them) must be equal bit for bit; the anchored trajectory and the error come from another BLAS
and another summation order, so they must agree to float rounding.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from nudge.anchoring import anchor
from nudge.familiarity import reconstruction_errors
from nudge.layout import TrajectoryLayout

Run = Callable[[np.ndarray], np.ndarray]
"""One graph: its input -> its output."""
RunFused = Callable[[np.ndarray, np.ndarray], dict]
"""The fused graph: (trajectories, vectors) -> {output name: array}."""

PROBE_BATCHES = (1, 5, 64)
"""Batch sizes checked: the single Adjust, an odd batch, the default --max-batch."""
ANCHORED_ATOL = 1e-5
"""Largest |anchored - reference| accepted (layout units): float32 rounding of a 204-term product summed in
another order is ~1e-7 of the change (measured: at most 1.2e-7 rad on one trajectory, 0 on batches); a wrong
operator or a stale graph is off by the change itself."""
ANSWER_POINTS = ("anchored_point", "decoded_point")
"""E_tau of the anchored and of the plain answer: outputs of the fused graph since it computes the cycle error's
points (one made before has the other four only)."""
ERROR_RTOL = 1e-12
"""Largest relative difference of the reconstruction error accepted (float64 summed in another order:
measured at most 5.5e-16)."""


def reference(run_encoder: Run, run_decoder: Run, layout: TrajectoryLayout, scale: np.ndarray,
              trajectories: np.ndarray, vectors: np.ndarray) -> dict:
    """The fused graph's outputs as the engine computes them from the four graphs and numpy."""
    z = run_encoder(trajectories)
    decoded = run_decoder(np.concatenate([z, z + vectors]).astype(np.float32))  # [z; z + v], as the engine stacks
    n = len(trajectories)
    return {"point": z, "decoded": decoded[n:], "anchored": anchor(layout, trajectories, decoded[:n], decoded[n:]),
            "reconstruction_error": reconstruction_errors(trajectories, decoded[:n], scale)}


def probes(layout: TrajectoryLayout, embedding_dim: int, batch: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """``batch`` trajectories inside the layout's bounds (within ±1 where the bounds are wider) and feedback
    vectors of about a feedback step's length."""
    rng = np.random.default_rng(seed)
    lo = np.array([max(f.low, -1.0) for f in layout.fields], np.float32)
    hi = np.array([min(f.high, 1.0) for f in layout.fields], np.float32)
    x = (lo + (hi - lo) * rng.random((batch, *layout.shape))).astype(np.float32)
    return x, rng.normal(0.0, 0.3, (batch, embedding_dim)).astype(np.float32)


def answer_points(run_encoder: Run, fused: dict) -> dict:
    """E_tau of the fused graph's own answers as the engine's encoder computes them, in one batch as the graph
    does; {} for a fused graph without them."""
    if ANSWER_POINTS[0] not in fused:
        return {}
    n = len(fused["anchored"])
    both = run_encoder(np.concatenate([fused["anchored"], fused["decoded"]]))
    return {ANSWER_POINTS[0]: both[:n], ANSWER_POINTS[1]: both[n:]}


def difference(fused: dict, ref: dict) -> str | None:
    """Why the fused outputs are not the reference's, or None."""
    for name in ("point", "decoded", *(k for k in ANSWER_POINTS if k in fused or k in ref)):
        if name not in fused or name not in ref:
            return f"{name} is missing"
        if fused[name].shape != ref[name].shape or not np.array_equal(fused[name], ref[name]):
            return f"{name} is not the four graphs' bit for bit"
    gap = float(np.max(np.abs(fused["anchored"].astype(np.float64) - ref["anchored"])))
    if not gap <= ANCHORED_ATOL:
        return f"anchored differs from nudge.anchoring's by {gap:.3g} (at most {ANCHORED_ATOL:g})"
    e, r = np.asarray(fused["reconstruction_error"], np.float64), ref["reconstruction_error"]
    rel = float(np.max(np.abs(e - r) / np.maximum(np.abs(r), 1e-300)))
    if not rel <= ERROR_RTOL:
        return f"reconstruction_error differs from nudge.familiarity's by a relative {rel:.3g} (at most {ERROR_RTOL:g})"
    return None


def mismatch(run_fused: RunFused, run_encoder: Run, run_decoder: Run, layout: TrajectoryLayout, embedding_dim: int,
             scale: np.ndarray) -> str | None:
    """Both paths on every probe batch; -> the first difference ("on a batch of 5: ..."), or None."""
    for batch in PROBE_BATCHES:
        x, v = probes(layout, embedding_dim, batch, seed=batch)
        fused = run_fused(x, v)
        ref = {**reference(run_encoder, run_decoder, layout, scale, x, v), **answer_points(run_encoder, fused)}
        problem = difference(fused, ref)
        if problem is not None:
            return f"on a batch of {batch}: {problem}"
    return None
