"""The deadline of the call a compute thread is running, for code far below the servicer (the recorder's
wait for its turn to write) that must not outlive the call it works for.

The pipeline runs a heavy call through :func:`bound` on a compute thread; :func:`remaining` then answers
on that thread. Elsewhere (a script, a test, the event loop) there is no call: ``None``, no deadline.
"""

from __future__ import annotations

import threading
import time
from typing import Callable, TypeVar

T = TypeVar("T")

_local = threading.local()


def bound(fn: Callable[[], T], remaining_s: float | None) -> Callable[[], T]:
    """``fn`` made to run with a deadline ``remaining_s`` seconds from now (None: none) on its thread."""
    end = None if remaining_s is None else time.monotonic() + remaining_s

    def run() -> T:
        _local.end = end
        try:
            return fn()
        finally:
            _local.end = None

    return run


def remaining() -> float | None:
    """Seconds left to the call this thread runs (<= 0: passed), or None (no deadline, or no call)."""
    end = getattr(_local, "end", None)
    return None if end is None else end - time.monotonic()
