"""tools/bench_text.py runs end to end on a tiny budget and reports every figure (not judged here)."""

import json
import subprocess
import sys
from pathlib import Path

BENCH = Path(__file__).resolve().parents[2] / "tools" / "bench_text.py"


def test_bench_text_smoke(text_artifacts, tmp_path):
    r = subprocess.run([sys.executable, str(BENCH), "--artifacts", str(text_artifacts), "--starts", "1",
                        "--cached-calls", "20", "--json"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    f = json.loads(r.stdout)
    assert set(f["checks"]) == {"cold_start_s", "new_parse_p50_ms", "cached_parse_p50_us", "no_torch_in_serving"}
    assert f["checks"]["no_torch_in_serving"] and f["imported_in_serving"] == []
    assert 0 < f["cold_start_s"] < 60 and f["rss_increase_mb"] > 0 and "encoder" in f["by_path_ms"]
    # every server it started is gone (its recordings directories carry its temporary prefix)
    left = [p for p in Path("/proc").glob("[0-9]*")
            if b"nudge-bench-text-" in _cmdline(p) and b"-m\0service" in _cmdline(p)]
    assert not left, [_cmdline(p) for p in left]


def _cmdline(proc: Path) -> bytes:
    try:
        return (proc / "cmdline").read_bytes()
    except OSError:  # the process ended meanwhile
        return b""


def test_bench_text_refuses_artifacts_without_the_encoder(artifacts, tmp_path):
    r = subprocess.run([sys.executable, str(BENCH), "--artifacts", str(artifacts)], cwd=tmp_path,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "no text/text_manifest.json" in r.stderr
