"""Independent pieces of work (data sets, training runs) spread over worker processes.

Each job is a picklable (function, arguments); results come back in submission order. ``workers=1`` runs
everything inline, which tests and single runs use. Workers are spawned, not forked: a forked child of a
process that has used torch's thread pool can deadlock.
"""

from __future__ import annotations

import multiprocessing as mp
import time
from typing import Any, Callable


def _timed(job: tuple[Callable, tuple]) -> tuple[Any, float]:
    fn, args = job
    t = time.perf_counter()
    out = fn(*args)
    return out, time.perf_counter() - t


def run(jobs: list[tuple[Callable, tuple]], workers: int) -> list[tuple[Any, float]]:
    """Run ``jobs``, longest first as given, on ``workers`` processes -> [(result, seconds)] in order."""
    if workers < 1:
        raise ValueError(f"workers is {workers}; expected >= 1")
    if workers == 1 or len(jobs) <= 1:
        return [_timed(j) for j in jobs]
    pool = mp.get_context("spawn").Pool(min(workers, len(jobs)))
    try:
        # chunksize 1: a free worker takes the next job, so the long jobs listed first do not queue
        out = list(pool.imap(_timed, jobs, chunksize=1))
    except BaseException:
        pool.terminate()
        raise
    finally:
        # close + join lets workers exit on their own (terminate would leak their semaphores)
        pool.close()
        pool.join()
    return out
