"""tools/bench_correction.py runs on a tiny budget and prints its table (speed itself is measured by running
the script, never in a timed test)."""

import pytest

from tools import bench_correction


def test_bench_correction_smoke(artifacts, capsys):
    bench_correction.main(["--artifacts", str(artifacts), "--families", "waypoint", "--groups", "1",
                           "--rounds", "1", "--correction-seconds", "0.05"])
    lines = capsys.readouterr().out.splitlines()
    assert "correction wall clock 50 ms" in lines[0]
    n = int(lines[0].split()[0])
    assert n > 0 and lines[0].startswith(f"{n} verified unsized Adjusts (waypoint) x 1 rounds")
    rows = [line for line in lines if line.startswith("| first") or line.startswith("| the same")]
    assert len(rows) == 3
    counts = [int(r.split("|")[2]) for r in rows]
    assert counts[0] + counts[1] == n and counts[1] == counts[2]  # each call is one of the two kinds
    reprojected = [line for line in lines if line.startswith("| of those, found from the reconstruction")]
    assert len(reprojected) == 1 and 0 <= int(reprojected[0].split("|")[2]) <= counts[1]


def test_bench_correction_refuses_what_it_cannot_run():
    with pytest.raises(ValueError, match="not unseen families"):
        bench_correction.BenchCorrectionConfig(families=("minjerk",)).validate()
    with pytest.raises(ValueError, match="correction_seconds is 0.0; expected > 0"):
        bench_correction.BenchCorrectionConfig(correction_seconds=0.0).validate()
