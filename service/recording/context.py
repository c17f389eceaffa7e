"""The fixed 3-D view of one domain's embedding that every recording uses.

The math is :mod:`nudge.projection` (numpy only, importable by training). Training saves a projection (a mean and three principal directions of the validation points) in the
manifest and the validation points, already projected, in ``validation_points.npy``. Recordings draw
every point and vector through the same projection, so two recordings of one model share their axes.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from nudge import manifest as mf
from nudge import projection
from nudge.errors import ArtifactError, InvalidInput


@dataclass(frozen=True, eq=False)
class EmbeddingContext:
    # (D,) subtracted before projecting, from manifest.projection["mean"]
    mean: np.ndarray
    # (3, D) the projection's rows, from manifest.projection["components"]
    components: np.ndarray
    # (n, 3) the validation set's points, already projected: static context in every recording
    points: np.ndarray

    def __post_init__(self):
        # The server may hand in the manifest's JSON lists; store float32 arrays and check them once here.
        mean = np.asarray(self.mean, np.float32)
        components = np.asarray(self.components, np.float32)
        points = np.asarray(self.points, np.float32)
        if mean.ndim != 1 or mean.size == 0:
            raise ArtifactError(f"projection mean has shape {mean.shape}; expected (D,) with D >= 1")
        if components.shape != (3, mean.size):
            raise ArtifactError(f"projection components have shape {components.shape}; expected (3, {mean.size})")
        if points.ndim != 2 or points.shape[1] != 3:
            raise ArtifactError(f"validation points have shape {points.shape}; expected (n, 3)")
        for name, a in (("mean", mean), ("components", components), ("validation points", points)):
            if not np.isfinite(a).all():
                raise ArtifactError(f"projection {name} holds non-finite values")
        object.__setattr__(self, "mean", mean)
        object.__setattr__(self, "components", components)
        object.__setattr__(self, "points", points)

    @property
    def dim(self) -> int:
        """D: the embedding dimension this projection reads."""
        return self.mean.size

    @classmethod
    def from_artifacts(cls, manifest: mf.Manifest, directory: Path) -> "EmbeddingContext":
        """The context of one exported domain: projection from the manifest, points from the directory."""
        path = Path(directory) / mf.CONTEXT_POINTS
        try:
            points = np.load(path, allow_pickle=False)
        except Exception as e:
            raise ArtifactError(f"{path} is not a readable .npy array: {e}") from None
        try:
            mean, components = manifest.projection["mean"], manifest.projection["components"]
        except (KeyError, TypeError):
            raise ArtifactError(f"the {manifest.domain} manifest's projection is {manifest.projection!r}; "
                                "expected {'mean': [D], 'components': [[D] x 3]}") from None
        try:
            ctx = cls(mean=mean, components=components, points=points)
        except ArtifactError as e:
            raise ArtifactError(f"{directory}: {e}") from None
        except (TypeError, ValueError) as e:  # np.asarray of non-numbers or ragged lists
            raise ArtifactError(f"the {manifest.domain} manifest's projection is not numeric: {e}") from None
        if ctx.dim != manifest.embedding_dim:
            raise ArtifactError(f"the {manifest.domain} projection reads {ctx.dim}-d points; the manifest's "
                                f"embedding_dim is {manifest.embedding_dim}")
        return ctx

    def project(self, z) -> np.ndarray:
        """(..., D) points -> (..., 3) in the recording's fixed view."""
        z = np.asarray(z, np.float32)
        if z.shape[-1:] != (self.dim,):
            raise InvalidInput(f"a point to project has shape {z.shape}; expected (..., {self.dim})")
        return projection.project(z, self.mean, self.components)

    def project_vector(self, z, v) -> np.ndarray:
        """Where the feedback vector ``v`` applied at ``z`` points in the view: project(z+v) - project(z)."""
        z = np.asarray(z, np.float32)
        self.project(z)  # checks the shape
        return projection.project_vector(z, v, self.mean, self.components)
