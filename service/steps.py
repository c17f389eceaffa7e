"""Each feedback direction's one-step size, as Info states it: the data's nominal step and the size the
decoder makes it on the model's own training behaviours."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from nudge.asks import feedback_steps

if TYPE_CHECKING:
    from service.engine import Served

STEP_SAMPLE = 64
"""Training behaviours the one-step sizes are measured on at start (one decoder call on 9 x 64 points)."""


def step_sizes(s: Served) -> list[tuple[str, float, float]]:
    """Each feedback direction's one-step size in display units: (label text, nominal, decoded median),
    the nominal from the data (``Domain.direction_of``) and the decoded one measured on up to
    ``STEP_SAMPLE`` of the model's training points (their familiarity reference): the final position of
    D_tau(z + E_l(label)) against D_tau(z). Decoded, not executed: it tells a caller what an unsized step
    roughly makes; sized asks are realized to tolerance."""
    d = s.domain
    steps = feedback_steps(d)
    if d.sized_moves:  # a grid's unit step is one cell in each direction
        steps = [(d.label_of_displacement(np.array(v) / d.display_scale), None, None)
                 for v in ((1, 0), (0, 1), (-1, 0), (0, -1))]
    points = np.asarray(s.model.familiarity.points, np.float32)[:STEP_SAMPLE]
    labels = [label for label, _, _ in steps]
    if not len(points):
        return [(d.render(label), float(np.linalg.norm(d.direction_of(label))) * d.display_scale, float("nan"))
                for label in labels]
    vectors = np.stack([s.by_label[label].vector for label in labels])  # (k, D)
    moved = (points[None] + vectors[:, None]).reshape(-1, points.shape[1])
    decoded = s.model.trajectory_decoder(np.concatenate([points, moved]).astype(np.float32))
    finals = d.final_position(decoded)  # (n + k n, 2)
    base, after = finals[:len(points)], finals[len(points):].reshape(len(labels), len(points), 2)
    out = []
    for label, a in zip(labels, after):
        median = float(np.median(np.linalg.norm(a - base, axis=1))) * d.display_scale
        out.append((d.render(label), float(np.linalg.norm(d.direction_of(label))) * d.display_scale, median))
    return out
