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


def test_bench_text_refuses_artifacts_without_the_encoder(artifacts, tmp_path):
    r = subprocess.run([sys.executable, str(BENCH), "--artifacts", str(artifacts)], cwd=tmp_path,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "no text/text_manifest.json" in r.stderr
