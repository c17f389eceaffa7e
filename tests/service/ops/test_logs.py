"""Logging through the queue: every record reaches the stream, in order, formatted, by stop() at the latest."""

from __future__ import annotations

import io
import logging
import threading

from service.ops import logs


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


def test_deferred_lines_are_formatted_like_any_record_in_queue_order_with_their_own_time(monkeypatch):
    """logs.later (the call log's path) queues a tuple; the writer builds the record: the same format, the
    time of the call rather than of the write, and the order of the queue (ordinary records included)."""
    import json
    import time
    import types

    called_at = time.time() - 7200  # two hours ago: a stamp taken when written could not show it
    clock = types.SimpleNamespace(time=lambda: called_at, strftime=time.strftime, gmtime=time.gmtime)
    for fmt in ("text", "json"):
        out = io.StringIO()
        logs.start(fmt, stream=out)
        try:
            log = logging.getLogger("service.calls")
            monkeypatch.setattr(logs, "time", clock)
            logs.later(log, logging.INFO, "%s domain=%s code=%s %.3f ms", "Adjust", "'reacher'", "OK", 1.25)
            monkeypatch.setattr(logs, "time", time)
            logging.getLogger("service").warning("between")
            logs.later(log, logging.DEBUG, "%s", "below the level: dropped")
            logs.later(log, logging.INFO, "%s", "last")
        finally:
            logs.stop()
        lines = out.getvalue().splitlines()
        assert len(lines) == 3
        if fmt == "json":
            first = json.loads(lines[0])
            assert first["logger"] == "service.calls" and first["level"] == "INFO"
            assert first["message"] == "Adjust domain='reacher' code=OK 1.250 ms"
            assert first["time"].startswith(time.strftime("%Y-%m-%dT%H:%M", time.gmtime(called_at)))
            assert [json.loads(line)["message"] for line in lines[1:]] == ["between", "last"]
        else:
            assert lines[0].endswith(" INFO service.calls: Adjust domain='reacher' code=OK 1.250 ms")
            assert lines[0].startswith(time.strftime("%Y-%m-%d %H:%M", time.localtime(called_at)))
            assert lines[1].endswith(" WARNING service: between") and lines[2].endswith(" INFO service.calls: last")
