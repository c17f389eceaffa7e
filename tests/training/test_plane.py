"""The torch plane paths inside the encoder compute what each domain's numpy plane_path says."""

import numpy as np
import pytest
import torch

from nudge.domains import DOMAINS
from training.plane import plane_path


@pytest.mark.parametrize("name", sorted(DOMAINS))
def test_torch_plane_path_matches_the_domain(name):
    domain = DOMAINS[name]
    rng = np.random.default_rng(0)
    lows = np.array([max(f.low, -4.0) for f in domain.layout.fields])
    highs = np.array([min(f.high, 4.0) for f in domain.layout.fields])
    t = rng.uniform(lows, highs, size=(6, *domain.layout.shape))
    got = plane_path(name)(torch.from_numpy(t)).numpy()
    np.testing.assert_allclose(got, domain.plane_path(t), atol=1e-9)
