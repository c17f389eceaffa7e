"""The service's logging: text or JSON lines on stderr, written off the serving threads, and how
client-supplied values are written.

Records go onto a queue; one writer thread formats and writes them. A serving thread's log call costs
building the record and one ``queue.put``; the call log's line per call (:func:`later`) costs less still:
a tuple is queued and the writer builds the record (building a LogRecord per call on the event loop took
a fifth of Echo's throughput). The writer wakes every ``FLUSH_S`` and drains everything queued,
instead of waking for each record (``QueueListener`` does): a wake-up per call would take the GIL from the
serving threads once per call. Formatting and writing to stderr (a pipe that can block when its reader is
slow) happen on the writer's thread.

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
import threading
import time

MAX_LOGGED_CHARS = 64
"""Longest client-supplied value written to the log, before its repr."""
TEXT_FORMAT = "%(asctime)s %(levelname)s %(name)s: %(message)s"
FLUSH_S = 0.05
"""Seconds between two drains of the queue: how late a log line may appear."""

_writer: "_Writer | None" = None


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
            if type(record) is tuple:  # queued by later(): the record is built here, off the serving thread
                created, name, level, msg, args = record
                record = logging.LogRecord(name, level, "", 0, msg, args, None)
                record.created, record.msecs = created, (created - int(created)) * 1000
            self.handler.handle(record)

    def stop(self) -> None:
        self.stopping.set()
        self.join(5.0)
        self.handler.flush()


def start(log_format: str = "text", level: int = logging.INFO, stream=None) -> logging.Logger:
    """Route the root logger through a queue to ``stream`` (default: stderr) as text or JSON lines;
    idempotent. Returns the service's logger."""
    global _writer
    if _writer is None:
        q: queue.SimpleQueue = queue.SimpleQueue()
        out = logging.StreamHandler(sys.stderr if stream is None else stream)
        out.setFormatter(JsonFormatter() if log_format == "json" else logging.Formatter(TEXT_FORMAT))
        root = logging.getLogger()
        root.handlers[:] = [_Enqueue(q)]
        root.setLevel(level)
        _writer = _Writer(q, out)
        _writer.start()
    return logging.getLogger("service")


def later(logger: logging.Logger, level: int, msg: str, *args) -> None:
    """``logger.log(level, msg, *args)``, its record built and written by the writer thread (when logging was
    started here; else at once). ``args`` must be immutable: they are formatted later."""
    writer = _writer
    if writer is None:
        logger.log(level, msg, *args)
    elif logger.isEnabledFor(level):
        writer.q.put((time.time(), logger.name, level, msg, args))


def stop() -> None:
    """Write out what is queued and stop the writer thread."""
    global _writer
    if _writer is not None:
        _writer.stop()
        _writer = None
