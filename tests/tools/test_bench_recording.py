"""tools/bench_recording.py runs end to end on the session's tiny models and refuses bad settings."""

import pytest

from tools.bench_recording import BenchRecordingConfig, run, table


def test_bench_recording_smoke(artifacts):
    figures = run(BenchRecordingConfig(artifacts=artifacts, calls=3, warmup=1).validate())
    assert set(figures["recording_off"]) == {"p50", "p90", "p99"} and figures["mean_recording_bytes"] > 0
    assert "a recording adds" in table(figures)


def test_bench_recording_refuses_bad_settings(tmp_path):
    with pytest.raises(ValueError, match="calls is 0"):
        BenchRecordingConfig(calls=0).validate()
    with pytest.raises(ValueError, match="holds no reacher model"):
        BenchRecordingConfig(artifacts=tmp_path).validate()
