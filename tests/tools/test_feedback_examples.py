"""tools/feedback_examples.py prints the free-text phrasings' readings and the size words' verified moves."""

import subprocess
import sys
from pathlib import Path

TOOL = Path(__file__).resolve().parents[2] / "tools" / "feedback_examples.py"


def test_feedback_examples_smoke(text_artifacts, tmp_path):
    r = subprocess.run([sys.executable, str(TOOL), "--artifacts", str(text_artifacts)], cwd=tmp_path,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    lines = r.stdout.splitlines()
    assert len(lines) == 11 and "refused" in lines[6] and "earlier feedback" in lines[6]
    assert lines[4].endswith("path rules, confidence 1.00") and "'move left' λ 0.50" in lines[4]
    assert all("fingertip moved" in line for line in lines[8:])
