"""The committed stubs in nudge/v1/ are exactly what `bash proto/generate.sh` makes from the .proto."""

import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
STUBS = ("nudge_pb2.py", "nudge_pb2.pyi", "nudge_pb2_grpc.py")


def test_committed_stubs_match_the_proto(tmp_path):
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}"}
    r = subprocess.run(["bash", str(REPO / "proto" / "generate.sh"), str(tmp_path)], env=env,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    for name in STUBS:
        fresh = (tmp_path / "nudge" / "v1" / name).read_text()
        committed = (REPO / "nudge" / "v1" / name).read_text()
        assert fresh == committed, f"nudge/v1/{name} drifted from proto/nudge/v1/nudge.proto; run bash proto/generate.sh"


def test_generated_imports_resolve_as_a_package():
    # compiled with -I proto, the stubs import `nudge.v1.nudge_pb2`: no rewriting, and `proto` is no package
    grpc_stub = (REPO / "nudge" / "v1" / "nudge_pb2_grpc.py").read_text()
    assert "from nudge.v1 import nudge_pb2" in grpc_stub
    assert not (REPO / "proto" / "__init__.py").exists()
