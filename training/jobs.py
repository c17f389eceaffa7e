"""Independent pieces of work (data sets, training runs) spread over worker processes.

Each job is a picklable (function, arguments); results come back in submission order. ``workers=1`` runs
everything inline, which tests and single runs use. Workers are spawned, not forked: a forked child of a
process that has used torch's thread pool can deadlock.

Each worker computes on one thread: its torch intra- and inter-op pools and the OpenMP/BLAS pools numpy
uses are all set to one before it imports anything (``THREAD_VARIABLES`` in its environment, then
:func:`_one_thread`). With the default sizes, two workers on two cores run four or more busy threads and
each job takes far longer than alone.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import time
from typing import Any, Callable

THREAD_VARIABLES = ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS", "NUMEXPR_NUM_THREADS")
"""Environment variables that size the thread pools of the libraries a worker loads."""


@contextlib.contextmanager
def _single_threaded_children():
    """Spawned children copy the parent's environment at start: set the pool sizes to 1 for them only."""
    saved = {k: os.environ.get(k) for k in THREAD_VARIABLES}
    os.environ.update({k: "1" for k in THREAD_VARIABLES})
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _one_thread() -> None:
    import torch
    torch.set_num_threads(1)
    torch.set_num_interop_threads(1)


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
    with _single_threaded_children():
        pool = mp.get_context("spawn").Pool(min(workers, len(jobs)), initializer=_one_thread)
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
