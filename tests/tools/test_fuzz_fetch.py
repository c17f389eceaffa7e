"""The fuzzer calls FetchRecording too: names of a file in the recordings directory (served whole) and
hostile ones (too long, outside the directory, NUL, ...), refused without an INTERNAL."""

from __future__ import annotations

from tools.fuzz import METHODS, FuzzConfig, Mutator, run


def test_fetch_recording_is_fuzzed(artifacts):
    import random

    names = {Mutator(random.Random(seed)).hostile("FetchRecording").name for seed in range(200)}
    assert "a" * 300 + ".rrd" in names and any(".." in n for n in names) and len(names) > 10
    out = run(FuzzConfig(artifacts=artifacts, requests=300, warmup=0, in_flight=4, seed=3, byte_share=0.2))
    fetched = out["by_method"]["FetchRecording"]
    assert "FetchRecording" in METHODS and fetched.get("OK", 0) > 0 and fetched.get("INVALID_ARGUMENT", 0) > 0
    assert "INTERNAL" not in fetched and "UNKNOWN" not in fetched, fetched
    assert out["internal_errors_logged"] == 0
