"""--pin-cpus: which CPU each worker takes, and that a real server process runs every thread on it."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from service.ops.placement import cpu_for
from tests.service.ops.test_workers import worker_pids
from tools.server_process import ServerProcess

pytestmark = pytest.mark.skipif(not hasattr(os, "sched_getaffinity"), reason="no CPU affinity on this platform")


def test_workers_take_the_allowed_cpus_in_turn():
    allowed = {3, 5, 9}
    assert [cpu_for(i, allowed) for i in range(5)] == [3, 5, 9, 3, 5]


def thread_cpus(pid: int) -> set[str]:
    """The Cpus_allowed_list of every thread of ``pid``."""
    out = set()
    for task in Path(f"/proc/{pid}/task").iterdir():
        try:
            status = (task / "status").read_text()
        except FileNotFoundError:  # a thread that ended meanwhile
            continue
        for line in status.splitlines():
            if line.startswith("Cpus_allowed_list:"):
                out.add(line.split(":", 1)[1].strip())
    return out


def test_a_pinned_server_runs_every_thread_on_one_cpu(artifacts):
    first = str(min(os.sched_getaffinity(0)))
    with ServerProcess(artifacts, extra_args=("--pin-cpus",)) as server:
        assert server.health() == "SERVING"
        assert thread_cpus(server.proc.pid) == {first}  # the loop, gRPC's threads, the pool, the log writer
        assert f"pinned to CPU {first} (--pin-cpus)" in server.output


@pytest.mark.skipif(len(os.sched_getaffinity(0)) < 2, reason="needs 2 CPUs")
def test_two_pinned_workers_take_different_cpus(artifacts):
    with ServerProcess(artifacts, workers=2, extra_args=("--pin-cpus",)) as server:
        pids = worker_pids(server.proc.pid)
        cpus = [thread_cpus(pid) for pid in pids]
        assert len(pids) == 2 and all(len(c) == 1 for c in cpus) and cpus[0] != cpus[1], cpus
        assert thread_cpus(server.proc.pid) == thread_cpus(os.getpid())  # the supervisor is not pinned
