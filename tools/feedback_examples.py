"""Everyday feedback phrasings, read by the service core in process, and how far size words move the reacher.

    python tools/feedback_examples.py                 # over artifacts/ (with artifacts/text)

Prints, for each phrasing, its reading (or the refusal), then the verified Adjust of "move left",
"move a bit to the left" and "move a lot to the left" from the reacher's example trajectory: the fingertip's
realized change in cm.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np

PHRASINGS = ("lift it a little", "a lot further down", "scoot right", "could you go lower", "less to the right",
             "you went too high", "the opposite way", "higher, and a bit to the left")
SIZES = ("move left", "move a bit to the left", "move a lot to the left")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="tools/feedback_examples.py", description=__doc__.split("\n")[0])
    p.add_argument("--artifacts", default="artifacts")
    a = p.parse_args(argv)
    from clients.examples import example_trajectory
    from nudge.errors import NudgeError
    from tools.feedback_eval import engine_for

    engine = engine_for(Path(a.artifacts))
    s = engine.served_for("reacher")
    for text in PHRASINGS:
        try:
            fb = engine.encode_feedback(s, text)
            r = fb.reading
            print(f"{text!r:34} -> {fb.text!r} λ {fb.lam:.2f} ({r.size}) path {r.path}, confidence {r.confidence:.2f}")
        except NudgeError as e:
            print(f"{text!r:34} -> refused: {str(e)[:110]}")
    tau = np.asarray(example_trajectory("reacher"), np.float32)
    for text in SIZES:
        v = engine.adjust(s, tau, text, verify=True).verification
        print(f"{text!r:34} -> fingertip moved {np.linalg.norm(v.realized_change) * 100:.2f} cm "
              f"({'passed' if v.passed else 'failed'})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
