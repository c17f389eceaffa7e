"""The four networks of the joint embedding space (paper §3.1), sized as the paper sizes them.

Trajectories enter E_tau and leave D_tau in PHYSICAL units, shape (batch, length, state_dim): the
per-field standardisation (mean/std of the training trajectories) is a buffer of the networks, so it is
baked into the exported graphs and stated nowhere else. Flattening happens inside, too.

- E_tau: flattened trajectory D -> D/2 -> D/4 -> 32; with ``final_point``, plus W p_T, the standardised
  final point on the plane (p_T, 2 numbers) through a linear map W (2 -> 32): every trajectory that ends at
  the same place moves its point the same way, so the difference of two points holds the change of ending
  that feedback names, however the paths before it differ
- D_tau: 32 -> D/4 -> D/2 -> D (the mirror); with ``derived_rates``, every rate field of the output
  (``StateField.rate_of``) is the time derivative of its field's decoded values (central differences,
  one-sided at the ends) instead of a free output, so decoded rates agree with decoded angles by
  construction, in both the plain and the anchored decoding
  (``hidden`` > 0 replaces D/2 and D/4 by hidden and hidden/2; with a plane path, E_tau's input also holds
  the standardised path on the plane, (length, 2) more inputs)
- E_l:   bag of words V -> V/2 -> V/2 -> 32
- D_l:   32 -> 32 -> V, a softmax per word group (training reads the logits)
Leaky-ReLU between layers, none after the last.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from nudge.layout import TrajectoryLayout
from nudge.vocab import Vocabulary


def mlp(*sizes: int) -> nn.Sequential:
    layers: list[nn.Module] = []
    for i, (a, b) in enumerate(zip(sizes[:-1], sizes[1:])):
        layers.append(nn.Linear(a, b))
        if i < len(sizes) - 2:
            layers.append(nn.LeakyReLU())
    return nn.Sequential(*layers)


class Standardizer(nn.Module):
    """Per-field standardisation, (..., state_dim) physical <-> standardised."""

    def __init__(self, mean: np.ndarray, std: np.ndarray):
        super().__init__()
        self.register_buffer("mean", torch.as_tensor(np.asarray(mean, np.float32)))
        self.register_buffer("std", torch.as_tensor(np.asarray(std, np.float32)))

    @classmethod
    def fit(cls, trajectories: np.ndarray) -> "Standardizer":
        flat = np.asarray(trajectories, np.float64).reshape(-1, trajectories.shape[-1])  # (N*length, S)
        # a constant field would divide by zero; it carries no information, so any scale will do
        return cls(flat.mean(axis=0), np.maximum(flat.std(axis=0), 1e-6))

    def normalize(self, x: torch.Tensor) -> torch.Tensor:
        return (x - self.mean) / self.std

    def denormalize(self, z: torch.Tensor) -> torch.Tensor:
        return z * self.std + self.mean

    # The exported graphs use these two: the same values as normalize(x).flatten(1) and
    # denormalize(z.reshape(b, length, S)).flatten(1), but onnxruntime broadcasts a (length*S,) row over the
    # batch in one vectorised span, where a last dimension of S=4 (or 2) costs a loop per state: on a batch
    # of 64 reacher trajectories each Sub/Div/Mul/Add took 33-113 us that way, 4-9 us now (tools/profile_graphs.py).

    def normalize_rows(self, x: torch.Tensor, length: int) -> torch.Tensor:
        """(b, length, S) physical -> (b, length*S) standardised (``length`` static: a traced x.shape would
        export as Shape/Gather nodes that run on every call)."""
        return (x.flatten(1) - self.mean.repeat(length)) / self.std.repeat(length)

    def denormalize_rows(self, z: torch.Tensor, length: int) -> torch.Tensor:
        """(b, length*S) standardised -> (b, length*S) physical."""
        return z * self.std.repeat(length) + self.mean.repeat(length)


def hidden_sizes(flat_dim: int, hidden: int) -> tuple[int, int]:
    """The trajectory networks' two hidden layers: the paper's (D/2, D/4), or (hidden, hidden/2)."""
    return (flat_dim // 2, flat_dim // 4) if hidden == 0 else (hidden, hidden // 2)


class TrajectoryEncoder(nn.Module):
    def __init__(self, layout: TrajectoryLayout, dim: int, standardizer: Standardizer, hidden: int = 0,
                 plane: nn.Module | None = None, plane_standardizer: Standardizer | None = None,
                 final_point: bool = False):
        super().__init__()
        if final_point and plane is None:
            raise ValueError("final_point needs a plane path: the final point is read from it")
        d = layout.flat_dim
        self.length = layout.length
        self.standardizer = standardizer
        self.plane, self.plane_standardizer = plane, plane_standardizer
        d_in = d + (2 * layout.length if plane is not None else 0)
        h1, h2 = hidden_sizes(d, hidden)
        self.net = mlp(d_in, h1, h2, dim)
        self.final = nn.Linear(2, dim, bias=False) if final_point else None

    def forward(self, trajectory: torch.Tensor) -> torch.Tensor:
        z = self.standardizer.normalize_rows(trajectory, self.length)  # (b, length, S) -> (b, length*S)
        if self.plane is None:
            return self.net(z)  # -> (b, dim)
        # (b, length, 2) -> (b, length*2), point after point
        path = self.plane_standardizer.normalize_rows(self.plane(trajectory), self.length)
        point = self.net(torch.cat([z, path], dim=1))  # (b, length*(S+2)) -> (b, dim)
        if self.final is None:
            return point
        return point + self.final(path[:, -2:])  # the last point's x, y


def difference_operator(layout: TrajectoryLayout) -> np.ndarray:
    """(T, T) d/dt of a field sampled every ``layout.dt``: central differences, one-sided at both ends."""
    T = layout.length
    out = np.zeros((T, T))
    for t in range(T):
        lo, hi = max(t - 1, 0), min(t + 1, T - 1)
        out[t, hi] += 1.0 / ((hi - lo) * layout.dt)
        out[t, lo] -= 1.0 / ((hi - lo) * layout.dt)
    return out


class TrajectoryDecoder(nn.Module):
    def __init__(self, layout: TrajectoryLayout, dim: int, standardizer: Standardizer, hidden: int = 0,
                 derived_rates: bool = False):
        super().__init__()
        d = layout.flat_dim
        self.shape = layout.shape
        self.standardizer = standardizer
        h1, h2 = hidden_sizes(d, hidden)
        self.net = mlp(dim, h2, h1, d)
        self.derived_rates = derived_rates and any(f.rate_of for f in layout.fields)
        if self.derived_rates:
            # transposed: a (b, T) field times it is its (b, T) derivative
            self.register_buffer("difference_t", torch.as_tensor(difference_operator(layout).T, dtype=torch.float32))
            names = [f.name for f in layout.fields]
            self.sources = [names.index(f.rate_of) if f.rate_of else None for f in layout.fields]

    def standardized(self, point: torch.Tensor) -> torch.Tensor:
        """(b, dim) -> (b, length, S) in standardised units: what the losses compare."""
        if self.derived_rates:
            return self.standardizer.normalize(self.forward(point))
        # (b, length*S) -> (b, length, S); reshape(-1, ...) exports as one Reshape with a constant shape,
        # where unflatten exports a Shape/Slice/Concat chain that costs the served graph microseconds
        return self.net(point).reshape(-1, *self.shape)

    def forward(self, point: torch.Tensor) -> torch.Tensor:
        length = self.shape[0]
        # (b, length*S) -> (b, length, S) after the arithmetic (see Standardizer.normalize_rows)
        raw = self.standardizer.denormalize_rows(self.net(point), length).reshape(-1, *self.shape)
        if not self.derived_rates:
            return raw
        columns = [raw[..., j] if src is None else raw[..., src] @ self.difference_t
                   for j, src in enumerate(self.sources)]
        return torch.stack(columns, dim=-1)


class FeedbackEncoder(nn.Module):
    def __init__(self, vocab: Vocabulary, dim: int):
        super().__init__()
        v = vocab.size
        self.net = mlp(v, v // 2, v // 2, dim)

    def forward(self, words: torch.Tensor) -> torch.Tensor:
        return self.net(words)


class FeedbackDecoder(nn.Module):
    def __init__(self, vocab: Vocabulary, dim: int):
        super().__init__()
        self.slices = vocab.slices
        self.net = mlp(dim, 32, vocab.size)

    def logits(self, vector: torch.Tensor) -> torch.Tensor:
        return self.net(vector)

    def probabilities(self, logits: torch.Tensor) -> torch.Tensor:
        """(b, V) logits -> (b, V): each word group's softmax, concatenated in vocabulary order."""
        return torch.cat([torch.softmax(logits[:, s], dim=1) for s in self.slices], dim=1)

    def forward(self, vector: torch.Tensor) -> torch.Tensor:
        return self.probabilities(self.net(vector))


class JointModel(nn.Module):
    def __init__(self, layout: TrajectoryLayout, vocab: Vocabulary, dim: int, standardizer: Standardizer,
                 hidden: int = 0, plane: nn.Module | None = None, plane_standardizer: Standardizer | None = None,
                 derived_rates: bool = False, final_point: bool = False):
        super().__init__()
        self.layout, self.vocab, self.dim = layout, vocab, dim
        self.standardizer = standardizer
        self.trajectory_encoder = TrajectoryEncoder(layout, dim, standardizer, hidden, plane, plane_standardizer,
                                                    final_point)
        self.trajectory_decoder = TrajectoryDecoder(layout, dim, standardizer, hidden, derived_rates)
        self.feedback_encoder = FeedbackEncoder(vocab, dim)
        self.feedback_decoder = FeedbackDecoder(vocab, dim)
