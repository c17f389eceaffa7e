"""tools/make_examples.py: the committed clients/examples/*.npy are what a fresh build writes."""

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def test_committed_examples_match_a_fresh_build():
    r = subprocess.run([sys.executable, "tools/make_examples.py", "--check"], cwd=REPO, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
