"""Size, chunk count, rows and load time of .rrd files (what decides how fast a viewer opens them).

    python tools/rrd_stats.py artifacts/nav2d/training.rrd recordings/*.rrd

Load time is reading every chunk with ``rerun.chunk.RrdReader``, the median of ``--repeat`` reads.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

from rerun.chunk import RrdReader


def stats(path: Path, repeat: int = 3) -> dict:
    times, chunks, rows = [], 0, 0
    for _ in range(repeat):
        t = time.perf_counter()
        reader = RrdReader(path)
        chunks = rows = 0
        for c in reader.stream().to_chunks():
            chunks += 1
            rows += c.num_rows
        times.append(time.perf_counter() - t)
    return {"file": str(path), "bytes": path.stat().st_size, "chunks": chunks, "rows": rows,
            "load_s": statistics.median(times)}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("files", nargs="+", type=Path)
    p.add_argument("--repeat", type=int, default=3, help="reads per file; the median is printed")
    a = p.parse_args(argv)
    print(f"{'bytes':>10} {'chunks':>7} {'rows':>7} {'load s':>8}  file")
    for f in a.files:
        s = stats(f, a.repeat)
        print(f"{s['bytes']:>10} {s['chunks']:>7} {s['rows']:>7} {s['load_s']:>8.4f}  {s['file']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
