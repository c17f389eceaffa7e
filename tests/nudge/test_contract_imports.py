"""The shared package stays light: training and serving both import it, so it must not pull torch, grpc
or onnxruntime (the sentence encoder's runtime, nudge.text.encoder, loads onnxruntime and tokenizers only
when an encoder is built)."""

import subprocess
import sys


def test_shared_package_imports_no_heavy_frameworks():
    code = (
        "import sys, nudge, nudge.domains, nudge.vocab, nudge.feedback, nudge.layout, nudge.manifest, nudge.errors, nudge.wire, nudge.projection\n"
        "import nudge.text, nudge.text.rules, nudge.text.sizes, nudge.text.reader, nudge.text.encoder, nudge.text.manifest\n"
        "heavy = [m for m in ('torch', 'grpc', 'onnxruntime', 'tokenizers', 'rerun', 'mujoco') if m in sys.modules]\n"
        "print(heavy); sys.exit(1 if heavy else 0)\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stdout + r.stderr
