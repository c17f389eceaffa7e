"""Logging through the queue: every record reaches the stream, in order, formatted, by stop() at the latest."""

from __future__ import annotations

import io
import logging
import threading

from service import logs


def test_records_from_many_threads_arrive_formatted_and_in_order_per_thread():
    out = io.StringIO()
    logs.start(stream=out)
    try:
        log = logging.getLogger("service.calls")

        def emit(k: int) -> None:
            for i in range(200):
                log.info("thread=%d n=%d", k, i)

        threads = [threading.Thread(target=emit, args=(k,)) for k in range(4)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
    finally:
        logs.stop()
    lines = out.getvalue().splitlines()
    assert len(lines) == 800 and all(" INFO service.calls: thread=" in line for line in lines)
    for k in range(4):
        assert [int(line.rsplit("n=", 1)[1]) for line in lines if f"thread={k} " in line] == list(range(200))
