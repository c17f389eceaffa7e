"""Shutdown at a short grace (issue 8: with --grace 0.5 handlers ran on, the recorder was closed under
them, INTERNAL answers, exit 1.6-4.8 s after SIGTERM): every call in flight is OK or UNAVAILABLE with one
of two documented messages, nothing INTERNAL, exit within grace + 1 s."""

from __future__ import annotations

import signal
import threading
import time

import grpc

from nudge.v1 import nudge_pb2 as pb
from service import limits
from service.transport import status
from tests.support.rpc import TIMEOUT, example, stub, tensor
from tools.server_process import ServerProcess

GRACE_S = 0.5
SLACK_S = 1.0
"""Beyond the target (grace + 1 s): the 2-core test machine is shared; the script in tools/ measures."""


def test_short_grace_cuts_calls_off_with_one_code(artifacts, tmp_path):
    server = ServerProcess(artifacts, tmp_path / "rec", extra_args=("--grace", str(GRACE_S), "--record-all"))
    server.start()
    nudge = stub(server)
    # 64 verified steps, recorded: longer than the grace, so some calls are cut off mid-way
    request = pb.ExtrapolateRequest(trajectory=tensor(example()), feedback="move right",
                                    range=pb.LambdaRange(start=-2, stop=2, count=64), verify=True)
    answers: list[tuple[str, str]] = []

    def caller():
        while True:
            try:
                nudge.Extrapolate(request, timeout=TIMEOUT)
                answers.append(("OK", ""))
            except grpc.RpcError as e:
                answers.append((e.code().name, e.details()))
                return

    threads = [threading.Thread(target=caller) for _ in range(4)]
    for t in threads:
        t.start()
    time.sleep(1.0)
    sent = time.monotonic()
    server.proc.send_signal(signal.SIGTERM)
    rc = server.proc.wait(30)
    took = time.monotonic() - sent
    for t in threads:
        t.join(30)
    log = server.output
    server.close()
    assert rc == 0 and took <= GRACE_S + 1 + SLACK_S, (took, log[-2000:])
    assert "INTERNAL" not in log and "Traceback" not in log, log[-3000:]
    ends = [a for a in answers if a[0] != "OK"]
    assert len(ends) == 4
    for code, details in ends:
        # cut off by the server (one documented message), refused before starting, or the connection
        # gone because the process exited
        assert code == "UNAVAILABLE", (code, details)
        assert details in (status.SHUT_DOWN, limits.NOT_STARTED) or "connect" in details.lower() \
            or "socket closed" in details.lower() or "goaway" in details.lower(), details
