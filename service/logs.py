"""The service's log setup: text or JSON lines on stderr, and how client-supplied values are written.

A client controls request fields such as ``domain``; logged raw, a newline in one forges a log line and a
megabyte in one amplifies the log. :func:`quoted` writes any such value as a repr (escapes newlines and
control characters) cut to ``MAX_LOGGED_CHARS``.
"""

from __future__ import annotations

import json
import logging
import sys
import time

MAX_LOGGED_CHARS = 64
"""Longest client-supplied value written to the log, before its repr."""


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


def setup_logging(log_format: str = "text", level: int = logging.INFO) -> logging.Logger:
    handler = logging.StreamHandler(sys.stderr)
    if log_format == "json":
        handler.setFormatter(JsonFormatter())
    else:
        handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s"))
    root = logging.getLogger()
    root.handlers[:] = [handler]
    root.setLevel(level)
    return logging.getLogger("service")
