"""The service's logging: text or JSON lines on stderr, written off the serving threads, and how
client-supplied values are written.

Records go onto a queue and one listener thread formats and writes them: a serving thread's log call costs
building the record and one ``queue.put``, while formatting and writing to stderr (a pipe that can block
when its reader is slow) happen on the listener's thread.

A client controls request fields such as ``domain``; logged raw, a newline in one forges a log line and a
megabyte in one amplifies the log. :func:`quoted` writes any such value as a repr (escapes newlines and
control characters) cut to ``MAX_LOGGED_CHARS``.
"""

from __future__ import annotations

import json
import logging
import logging.handlers
import queue
import sys
import time

MAX_LOGGED_CHARS = 64
"""Longest client-supplied value written to the log, before its repr."""

TEXT_FORMAT = "%(asctime)s %(levelname)s %(name)s: %(message)s"

_listener: logging.handlers.QueueListener | None = None


def quoted(value: str, limit: int = MAX_LOGGED_CHARS) -> str:
    """``value`` as a repr no longer than about ``limit`` characters plus its length when cut."""
    value = str(value)
    if len(value) <= limit:
        return repr(value)
    return f"{value[:limit]!r}...({len(value)} chars)"


class JsonFormatter(logging.Formatter):
    """One JSON object per line: time, level, logger, message (and the traceback, when there is one)."""

    def format(self, record: logging.LogRecord) -> str:
        out = {"time": time.strftime("%Y-%m-%dT%H:%M:%S", time.gmtime(record.created)) + f".{int(record.msecs):03d}Z",
               "level": record.levelname, "logger": record.name, "message": record.getMessage()}
        out.update(getattr(record, "fields", {}))
        if record.exc_info:
            out["exception"] = self.formatException(record.exc_info)
        return json.dumps(out)


class _Enqueue(logging.handlers.QueueHandler):
    """Puts the record itself on the queue. The stock ``prepare`` formats the message on the caller's thread
    (to make the record picklable for other processes); this queue never leaves the process, and our
    records' arguments are immutable (strings, numbers, status names), so formatting can wait."""

    def prepare(self, record: logging.LogRecord) -> logging.LogRecord:
        return record


def start(log_format: str = "text", level: int = logging.INFO, stream=None) -> logging.Logger:
    """Route the root logger through a queue to ``stream`` (default: stderr) as text or JSON lines;
    idempotent. Returns the service's logger."""
    global _listener
    if _listener is None:
        q: queue.SimpleQueue = queue.SimpleQueue()
        out = logging.StreamHandler(sys.stderr if stream is None else stream)
        out.setFormatter(JsonFormatter() if log_format == "json" else logging.Formatter(TEXT_FORMAT))
        root = logging.getLogger()
        root.handlers[:] = [_Enqueue(q)]
        root.setLevel(level)
        _listener = logging.handlers.QueueListener(q, out, respect_handler_level=False)
        _listener.start()
    return logging.getLogger("service")


def stop() -> None:
    """Write out what is queued and stop the listener thread."""
    global _listener
    if _listener is not None:
        _listener.stop()
        _listener = None
