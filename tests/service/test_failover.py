"""Two replicas on loopback, 8 callers through one round-robin client, one replica SIGTERMed mid-run:
no call fails (the client skips a replica that turns NOT_SERVING and gRPC retries UNAVAILABLE on the other)."""

from __future__ import annotations

import threading
import time

from clients.client import NudgeClient, NudgeClientError
from tests.support.rpc import example
from tools.server_process import ServerProcess

CALLERS = 8
RUN_S = 2.0


def test_sigterm_of_one_replica_fails_no_call(artifacts, tmp_path):
    a = ServerProcess(artifacts, tmp_path / "a", start_timeout=90)
    b = ServerProcess(artifacts, tmp_path / "b", start_timeout=90)
    a.start()
    b.start()
    try:
        x = example("reacher")
        ok, failed = [0] * CALLERS, []
        stop = threading.Event()
        with NudgeClient(f"ipv4:{a.target},{b.target}", timeout=10) as c:
            c.adjust(x, "reach higher")  # connected before the clock starts

            def call(i: int) -> None:
                while not stop.is_set():
                    try:
                        c.adjust(x, "reach higher")
                        ok[i] += 1
                    except NudgeClientError as e:
                        failed.append(e)

            threads = [threading.Thread(target=call, args=(i,)) for i in range(CALLERS)]
            for t in threads:
                t.start()
            time.sleep(RUN_S / 2)
            before = sum(ok)
            assert a.stop() == 0  # SIGTERM: graceful
            time.sleep(RUN_S / 2)
            stop.set()
            for t in threads:
                t.join(30)
        assert failed == []
        assert before > 0 and sum(ok) > before  # calls went on after the replica left
    finally:
        a.close()
        b.close()
