"""Whether this server can do its work now, for its health status: NOT_SERVING while it cannot, SERVING
again once it can, by itself.

A recording write that holds the writer's turn past :data:`STALLED_S` (a hung disk) stalls every
recording after it; a full recordings disk fails every call of a server that records them all
(``--record-all``). Either way an orchestrator or a load balancer should send the calls elsewhere (a worker
once stayed SERVING while every recorded call timed out). A full disk alone does not take a
server that records on request only out of service: its other calls are served, and recorded ones get
RESOURCE_EXHAUSTED at once, saying so.
"""

from __future__ import annotations

import asyncio
import logging
from pathlib import Path
from typing import Awaitable, Callable

from service.ops.retention import disk_full

log = logging.getLogger("service")

STALLED_S = 10.0
"""A recording write holding the turn this long has stalled (one takes milliseconds, a 64-λ recording well
under a second): the calls waiting behind it are refused (``service.recording.recorder``) and health says
NOT_SERVING."""
POLL_S = 0.5
"""How often the server looks (a ``statvfs`` and an attribute read: microseconds, on the event loop)."""


class Readiness:
    def __init__(self, stalled_for: Callable[[], float], directory: Path, record_all: bool):
        # seconds the write in progress has held the turn (service.recording.recorder.Recorder.stalled_for)
        self.stalled_for = stalled_for
        self.directory = Path(directory)
        self.record_all = record_all

    def problem(self) -> str | None:
        """Why the server cannot do its work now, or None."""
        stalled = self.stalled_for()
        if stalled > STALLED_S:
            return f"a recording write has not finished for {stalled:.0f} s (the recordings disk may be hung)"
        if self.record_all and disk_full(self.directory):
            return f"the recordings disk ({self.directory}) is full and this server records every call"
        return None

    async def watch(self, set_serving: Callable[[bool], Awaitable[None]]) -> None:
        """Until cancelled: ``set_serving(False)`` when a problem starts, ``set_serving(True)`` when it ends."""
        last: str | None = None
        while True:
            await asyncio.sleep(POLL_S)
            try:
                now = self.problem()
            except Exception:  # noqa: BLE001 - a failed look must not end the watch
                log.exception("readiness check failed")
                continue
            if (now is None) != (last is None):
                if now is None:
                    log.warning("serving again: %s is over", last)
                else:
                    log.warning("health NOT_SERVING: %s", now)
                await set_serving(now is None)
            last = now
