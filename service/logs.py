"""Logging off the serving threads: records go onto a queue, one listener thread formats and writes them.

A serving thread's log call costs building the record and one ``queue.put``; formatting the message and
writing to stderr (a pipe that can block when its reader is slow) happen on the listener's thread.
"""

from __future__ import annotations

import logging
import logging.handlers
import queue
import sys

FORMAT = "%(asctime)s %(levelname)s %(name)s: %(message)s"

_listener: logging.handlers.QueueListener | None = None


class _Enqueue(logging.handlers.QueueHandler):
    """Puts the record itself on the queue. The stock ``prepare`` formats the message on the caller's thread
    (to make the record picklable for other processes); this queue never leaves the process, and our
    records' arguments are immutable (strings, numbers, status names), so formatting can wait."""

    def prepare(self, record: logging.LogRecord) -> logging.LogRecord:
        return record


def start(level: int = logging.INFO, stream=None) -> None:
    """Route the root logger through a queue to ``stream`` (default: stderr); idempotent."""
    global _listener
    if _listener is not None:
        return
    q: queue.SimpleQueue = queue.SimpleQueue()
    out = logging.StreamHandler(sys.stderr if stream is None else stream)
    out.setFormatter(logging.Formatter(FORMAT))
    root = logging.getLogger()
    root.handlers[:] = [_Enqueue(q)]
    root.setLevel(level)
    _listener = logging.handlers.QueueListener(q, out, respect_handler_level=False)
    _listener.start()


def stop() -> None:
    """Write out what is queued and stop the listener thread."""
    global _listener
    if _listener is not None:
        _listener.stop()
        _listener = None
