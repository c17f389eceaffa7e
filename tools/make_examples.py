"""Writes the example trajectories the CLI uses when no --trajectory is given (clients/examples/*.npy).

    python tools/make_examples.py            # rewrite them
    python tools/make_examples.py --check    # exit 1 if the committed files differ from a fresh build

Each domain gets a ``before`` behaviour and an ``after`` behaviour that differs from it by the domain's
first example feedback, so ``cli.py describe`` has a pair to describe:

- reacher: the MuJoCo expert (nudge.domains.reacher.sim.expert) from a fixed start near Reacher-v5's reset
  pose to a fixed target, and to that target moved ``STEP`` metres up ("reach higher"). The target sits so
  that all 8 feedback directions stay inside the target disk.
- nav2d: a recorded-style walk between fixed cells, and one whose target is 7 right and 3 down.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

if __package__ in (None, ""):  # run as a script: make the repository importable
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np

from clients.examples import EXAMPLES_DIR, example_path

REACHER_START = ((0.02, -0.03), (0.0, 0.0))
# joint angles (rad) and velocities (rad/s) of the start, inside Reacher-v5's reset range
REACHER_TARGET = (0.10, 0.05)
# metres; 11 cm from the base, so every 5 cm feedback move stays inside the 5..20 cm target annulus
NAV2D_START, NAV2D_TARGET, NAV2D_AFTER_TARGET = (5, 5), (20, 12), (27, 9)
# grid cells; the after-target is "move 7 right and 3 down"


def build() -> dict[str, np.ndarray]:
    """{file stem: trajectory} for every example."""
    from nudge.domains import REACHER
    from nudge.domains.nav2d.grid import walk
    from nudge.domains.reacher.sim import ReacherSim, expert

    sim = ReacherSim()
    higher = np.asarray(REACHER_TARGET) + REACHER.direction_of(REACHER.parse("reach higher"))
    return {
        "reacher_before": expert(sim, *REACHER_START, REACHER_TARGET).states,
        "reacher_after": expert(sim, *REACHER_START, higher).states,
        "nav2d_before": walk(NAV2D_START, NAV2D_TARGET, np.random.default_rng(0)),
        "nav2d_after": walk(NAV2D_START, NAV2D_AFTER_TARGET, np.random.default_rng(1)),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare with the committed files instead of writing")
    args = ap.parse_args(argv)
    stale = []
    for stem, traj in build().items():
        path = example_path(stem)
        traj = np.ascontiguousarray(traj, dtype=np.float32)
        if args.check:
            if not path.is_file() or not np.array_equal(np.load(path), traj):
                stale.append(path.name)
        else:
            EXAMPLES_DIR.mkdir(exist_ok=True)
            np.save(path, traj)
            print(f"wrote {path} {traj.shape}")
    if stale:
        print(f"stale examples {stale}: run python tools/make_examples.py", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
