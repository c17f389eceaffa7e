"""tools/bench_inputs.py runs every case (its figures are the benchmark's, never asserted here)."""

from __future__ import annotations

import pytest

from tools import bench_inputs


def test_every_case_runs_and_reports_a_time():
    result = bench_inputs.run(bench_inputs.BenchConfig(repeats=2).validate())
    assert set(result) == set(bench_inputs.cases()) and all(v > 0 for v in result.values())


def test_bad_repeats_are_named():
    with pytest.raises(ValueError, match="repeats is 0"):
        bench_inputs.BenchConfig(repeats=0).validate()
