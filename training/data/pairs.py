"""Labelled trajectory pairs, the two ways of forming them, and the train/validation split.

A :class:`Pairs` holds every trajectory once (physical units, the domain layout's shape) and the pairs as
index arrays into it, so the grouped protocol's many pairs cost no copies. Labels always come from the
trajectories' ACTUAL final positions on the plane (``domain.final_position``), never from the targets the
expert was given, so a label says what really changed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nudge.domains import Domain, get_domain


@dataclass(frozen=True)
class Pairs:
    # (N, length, state_dim) float32, physical units
    trajectories: np.ndarray
    # (n,) int64: index of tau_1 of each pair
    first: np.ndarray
    # (n,) int64: index of tau_2 of each pair
    second: np.ndarray
    # (n, groups) int64: the feedback f that takes tau_1 to tau_2, one word per group
    labels: np.ndarray
    # (n,) int64: the start group of each pair; the split never cuts a group
    group: np.ndarray
    # (n,) int64: the behaviour (reacher: controller family, nav2d: walk style) of each pair, into kinds
    kind: np.ndarray
    # the behaviours' names
    kinds: tuple[str, ...]

    def __len__(self) -> int:
        return len(self.first)

    def subset(self, mask: np.ndarray) -> "Pairs":
        return Pairs(self.trajectories, self.first[mask], self.second[mask], self.labels[mask], self.group[mask],
                     self.kind[mask], self.kinds)

    def of_kind(self, name: str) -> "Pairs":
        """The pairs of one behaviour."""
        return self.subset(self.kind == self.kinds.index(name))

    def used_trajectories(self) -> np.ndarray:
        """Indices of the trajectories some pair uses, sorted."""
        return np.unique(np.concatenate([self.first, self.second]))


def label_pairs(domain: Domain, trajectories: np.ndarray, first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """(n,) index pairs -> (n, groups) labels of the change of final position from tau_1 to tau_2."""
    final = domain.final_position(trajectories)  # (N, 2) plane units
    return domain.labels_of_displacements(final[second] - final[first])


def generators() -> dict:
    """Domain name -> its data module (``generate``, ``DEFAULT`` behaviours); imported on demand, the
    reacher's needs MuJoCo."""
    from training.data import nav2d, reacher
    return {"nav2d": nav2d, "reacher": reacher}


def default_behaviours(domain_name: str, protocol: str) -> tuple[str, ...]:
    gen = generators()[domain_name]
    return getattr(gen, "PAPER", gen.DEFAULT) if protocol == "paper" else gen.DEFAULT


def make_pairs(domain_name: str, protocol: str, trajectories: int, rng: np.random.Generator, *,
               group_size: int = 10, behaviours: tuple[str, ...] = (), progress: bool = True) -> Pairs:
    """Generate ``trajectories`` trajectories of a domain's ``behaviours`` (default: the protocol's) and
    pair them by ``protocol``."""
    domain = get_domain(domain_name)
    gen = generators()[domain.name]
    behaviours = tuple(behaviours) or default_behaviours(domain.name, protocol)
    if [b for b in behaviours if b not in gen.KNOWN]:
        raise ValueError(f"{domain.name} behaviours {behaviours!r}; expected a subset of {tuple(gen.KNOWN)}")
    states, first, second, group, kind = gen.generate(
        protocol, trajectories, rng, group_size=group_size, behaviours=behaviours, progress=progress)
    states, first, second, group, kind = without_invalid(domain.layout, states, first, second, group, kind)
    # MuJoCo joint limits are soft: the elbow may overshoot its ±3 rad limit by a few mrad
    domain.layout.validate(states, batched=True, what=f"generated {domain.name} trajectories")
    return Pairs(states, first, second, label_pairs(domain, states, first, second), group, kind, behaviours)


def without_invalid(layout, states: np.ndarray, first: np.ndarray, second: np.ndarray, group: np.ndarray,
                    kind: np.ndarray):
    """The generated data less every trajectory the layout would refuse (non-finite, or a field outside
    its range: a rare policy that slams the elbow's soft limit past what callers may send) and the pairs
    that use one; the rest renumbered. Data with none is returned as it came (the same arrays)."""
    finite = np.isfinite(states).all(axis=(1, 2))
    inside = np.ones(len(states), bool)
    for j, f in enumerate(layout.fields):
        col = np.nan_to_num(states[..., j])
        inside &= ((col >= f.low) & (col <= f.high)).all(axis=1)
    bad = ~(finite & inside)
    if not bad.any():
        return states, first, second, group, kind
    keep_pairs = ~(bad[first] | bad[second])
    first, second, group, kind = first[keep_pairs], second[keep_pairs], group[keep_pairs], kind[keep_pairs]
    used = np.unique(np.concatenate([first, second]))
    renumber = np.full(len(states), -1, np.int64)
    renumber[used] = np.arange(len(used))
    return states[used], renumber[first], renumber[second], group, kind


def split(pairs: Pairs, val_fraction: float, rng: np.random.Generator) -> tuple[Pairs, Pairs]:
    """Hold out ``val_fraction`` of the start groups (paper protocol: every pair is its own group)."""
    groups = np.unique(pairs.group)
    n_val = int(round(val_fraction * len(groups)))
    if not 0 < n_val < len(groups):
        raise ValueError(f"{len(groups)} groups with val_fraction {val_fraction} leave an empty side; "
                         f"expected at least one group on each side")
    val_groups = rng.choice(groups, size=n_val, replace=False)
    val = np.isin(pairs.group, val_groups)
    return pairs.subset(~val), pairs.subset(val)
