"""``--pin-cpus``: each worker process stays on one CPU of those it may use.

Why: between two calls a worker's core idles or runs gRPC and the clients, and a worker that the scheduler
moves to the other core finds none of its models in that core's caches. Measured on the 2-core development
machine by ``tools/bench_scale.py`` (a pinned server beside the same server unpinned; the runs are in
docs/scale.md, summarized in docs/deploy.md): lower Adjust and verified-Adjust p50 in every run (last four
runs: 1.64-1.73x vs 1.82-1.86x a bare echo's, 1.26-1.49 vs 1.44-1.89 ms), Adjust throughput higher in
earlier runs and not in the last four.

Off by default: on a node shared with other work (a Kubernetes pod with a CPU limit but no exclusive
cores) a pinned worker cannot move away from a core that something else keeps busy. With the kubelet's
static CPU manager (Guaranteed pods, whole CPUs) the pod's CPUs are its own and pinning inside them is safe.

Worker ``i`` (the supervisor's ``NUDGE_WORKER_INDEX``; a single process is worker 0) takes the i-th of the
CPUs this process may use (its affinity mask), modulo their number. The pin is set before any thread
starts, so every thread (the event loop, gRPC's, the compute pool, the log writer) inherits it.
"""

from __future__ import annotations

import os

WORKER_INDEX_ENV = "NUDGE_WORKER_INDEX"
"""Set by the supervisor (service.ops.workers) for each worker it starts: 0, 1, ..."""


def cpu_for(index: int, allowed: set[int]) -> int:
    """The CPU worker ``index`` runs on, among ``allowed``."""
    cpus = sorted(allowed)
    return cpus[index % len(cpus)]


def pin_this_process(environ=os.environ) -> int | None:
    """Pin the calling thread (and every thread it starts later) to this worker's CPU; -> the CPU, or None
    where the platform has no affinity call."""
    if not hasattr(os, "sched_setaffinity"):
        return None
    cpu = cpu_for(int(environ.get(WORKER_INDEX_ENV, "0")), os.sched_getaffinity(0))
    os.sched_setaffinity(0, {cpu})
    return cpu
