"""Logging off the serving threads: records go onto a queue; one writer thread formats and writes them.

A serving thread's log call costs building the record and one ``queue.put``. The writer wakes every
``FLUSH_S`` and drains everything queued, instead of waking for each record (``QueueListener`` does): a
wake-up per call would take the GIL from the serving threads once per call. Formatting the message and
writing to stderr (a pipe that can block when its reader is slow) happen on the writer's thread.
"""

from __future__ import annotations

import logging
import logging.handlers
import queue
import sys
import threading

FORMAT = "%(asctime)s %(levelname)s %(name)s: %(message)s"
FLUSH_S = 0.05
"""Seconds between two drains of the queue: how late a log line may appear."""

_writer: "_Writer | None" = None


class _Enqueue(logging.handlers.QueueHandler):
    """Puts the record itself on the queue. The stock ``prepare`` formats the message on the caller's thread
    (to make the record picklable for other processes); this queue never leaves the process, and our
    records' arguments are immutable (strings, numbers, status names), so formatting can wait."""

    def prepare(self, record: logging.LogRecord) -> logging.LogRecord:
        return record


class _Writer(threading.Thread):
    def __init__(self, q: queue.SimpleQueue, handler: logging.Handler):
        super().__init__(name="nudge-log-writer", daemon=True)
        self.q, self.handler, self.stopping = q, handler, threading.Event()

    def run(self) -> None:
        while not self.stopping.wait(FLUSH_S):
            self.drain()
        self.drain()

    def drain(self) -> None:
        while True:
            try:
                record = self.q.get_nowait()
            except queue.Empty:
                return
            self.handler.handle(record)

    def stop(self) -> None:
        self.stopping.set()
        self.join(5.0)
        self.handler.flush()


def start(level: int = logging.INFO, stream=None) -> None:
    """Route the root logger through a queue to ``stream`` (default: stderr); idempotent."""
    global _writer
    if _writer is not None:
        return
    q: queue.SimpleQueue = queue.SimpleQueue()
    out = logging.StreamHandler(sys.stderr if stream is None else stream)
    out.setFormatter(logging.Formatter(FORMAT))
    root = logging.getLogger()
    root.handlers[:] = [_Enqueue(q)]
    root.setLevel(level)
    _writer = _Writer(q, out)
    _writer.start()


def stop() -> None:
    """Write out what is queued and stop the writer thread."""
    global _writer
    if _writer is not None:
        _writer.stop()
        _writer = None
