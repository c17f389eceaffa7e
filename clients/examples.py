"""The example trajectories shipped with the client (written by ``tools/make_examples.py``), and reading
trajectories from files.

A trajectory file is ``.npy`` (a float array of shape (length, state_dim)) or ``.json``: a list of states
(``[[s0...], [s1...], ...]``) or an object ``{"trajectory": [...]}``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

EXAMPLES_DIR = Path(__file__).resolve().parent / "examples"


class TrajectoryFileError(ValueError):
    """A trajectory file is missing or does not hold a numeric array."""


def example_path(stem: str) -> Path:
    return EXAMPLES_DIR / f"{stem}.npy"


def example_trajectory(domain: str, which: str = "before") -> np.ndarray:
    """The built-in example of ``domain`` ("reacher" or "nav2d"): its ``before`` behaviour (an expert
    episode), or the ``after`` one that differs from it by the domain's first example feedback."""
    path = example_path(f"{domain}_{which}")
    known = sorted({p.stem.rsplit("_", 1)[0] for p in EXAMPLES_DIR.glob("*_before.npy")})
    if domain not in known:
        raise TrajectoryFileError(f"unknown domain {domain!r}; known domains: {', '.join(known)}")
    if not path.is_file():
        raise TrajectoryFileError(f"no built-in {which} example for domain {domain!r} ({path}); pass --trajectory FILE")
    return np.load(path, allow_pickle=False)


def load_trajectory(path: str | Path) -> np.ndarray:
    """A trajectory from a ``.npy`` or ``.json`` file, as float32; the server checks its shape."""
    path = Path(path)
    if not path.is_file():
        raise TrajectoryFileError(f"trajectory file {str(path)!r} does not exist")
    suffix = path.suffix.lower()
    try:
        if suffix == ".npy":
            data = np.load(path, allow_pickle=False)
        elif suffix == ".json":
            data = json.loads(path.read_text())
            if isinstance(data, dict):
                if "trajectory" not in data:
                    raise TrajectoryFileError(f"{path} is a JSON object without a \"trajectory\" key "
                                              f"(keys: {sorted(data)})")
                data = data["trajectory"]
        else:
            raise TrajectoryFileError(f"{path} is neither .npy nor .json")
        return np.asarray(data, dtype=np.float32)
    except TrajectoryFileError:
        raise
    except (OSError, ValueError, TypeError) as e:
        raise TrajectoryFileError(f"cannot read a numeric trajectory from {path}: {e}") from None
