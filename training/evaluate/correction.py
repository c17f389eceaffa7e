"""Verified Adjust as the service answers it: a first decoding that fails verification is corrected in
execution by the service's own loop (:func:`nudge.realization.correct`), run here on a trained model.

The loop reads a model through :class:`nudge.realization.Served`; :class:`Networks` is a
:class:`training.model.JointModel` (or an export wrapped by :class:`training.evaluate.served_model.ServedModel`)
seen that way. The evaluation gives the loop its iterations but no wall-clock limit, so that a figure does
not depend on how busy the machine was; the service bounds a correction by
:data:`nudge.realization.CORRECTION_SECONDS`, which on a quiet 2-core machine passed 93 of the 99
corrections of ``python -m tools.bench_correction`` (docs/scale.md has the row).
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import torch

from nudge.asks import nominal
from nudge.domains.base import Domain
from nudge.judging import judge
from nudge.realization import CORRECTION_ITERATIONS, LoopLimits, correct
from nudge.vocab import Label

LIMITS = LoopLimits(iterations=CORRECTION_ITERATIONS, seconds=math.inf)
"""The loop's limits here: the service's iterations, no wall clock."""


class Networks:
    """A trained model's encoder, decoder and feedback vectors as the loop reads a served model."""

    def __init__(self, model, domain: Domain):
        self.domain = domain

        def numpy_of(network):
            def call(x: np.ndarray) -> np.ndarray:
                with torch.no_grad():
                    out = network(torch.from_numpy(np.ascontiguousarray(x, np.float32)))
                return out.numpy() if isinstance(out, torch.Tensor) else np.asarray(out)
            return call

        self.model = SimpleNamespace(trajectory_decoder=numpy_of(model.trajectory_decoder),
                                     trajectory_encoder=numpy_of(model.trajectory_encoder))
        labels = domain.all_labels()
        with torch.no_grad():
            vectors = model.feedback_encoder(torch.from_numpy(domain.vocab.bag_of_words(labels)))
        vectors = vectors.numpy() if isinstance(vectors, torch.Tensor) else np.asarray(vectors)
        self.by_label = {label: SimpleNamespace(vector=v.astype(np.float32)) for label, v in zip(labels, vectors)}


def corrected_pass(networks: Networks, tau: np.ndarray, point: np.ndarray, label: Label) -> bool:
    """Does the service's correction of the anchored Adjust of ``tau`` (T, S) by ``label`` (its first
    decoding having failed) pass verification? ``point``: E_tau(tau), (D,)."""
    d = networks.domain
    r = correct(networks, tau, np.asarray(point, np.float32)[None], nominal(d, label), label, 1.0, "",
                decoding="anchored", limits=LIMITS)
    # the verification's own rule on the loop's last execution, not the loop's word for it
    return bool(judge(d, r.execution.final - d.reference_final(tau), label, 1.0).ok and d.tracked(r.execution))
