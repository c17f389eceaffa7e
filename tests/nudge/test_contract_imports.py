"""The shared package stays light: training and serving both import it, so it must not pull torch, grpc
or onnxruntime."""

import subprocess
import sys


def test_shared_package_imports_no_heavy_frameworks():
    code = (
        "import sys, nudge, nudge.domains, nudge.vocab, nudge.feedback, nudge.layout, nudge.manifest, nudge.errors, nudge.wire, nudge.projection\n"
        "heavy = [m for m in ('torch', 'grpc', 'onnxruntime', 'rerun', 'mujoco') if m in sys.modules]\n"
        "print(heavy); sys.exit(1 if heavy else 0)\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stdout + r.stderr
