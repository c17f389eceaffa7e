"""tools/server_process.py: the one server child process of the tests and benchmarks."""

import pytest

from tools.server_process import ServerProcess


def test_a_second_start_of_a_running_server_is_refused(artifacts, tmp_path):
    """A second start() replaced the running process, which then outlived its owner (bench_text did this
    through `with ServerProcess(...) as s: s.start()` and left a server behind per cold start)."""
    with ServerProcess(artifacts, tmp_path / "rec") as s:
        pid = s.proc.pid
        with pytest.raises(RuntimeError, match=f"already runs \\(pid {pid}\\)"):
            s.start()
        assert s.proc.pid == pid and s.proc.poll() is None
    assert s.proc is None
