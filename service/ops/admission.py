"""Admission control: a bounded number of Nudge calls at once, answered at once beyond it, and where
admitted calls compute.

Every handler runs on the server's one event loop (:mod:`service.transport.pipeline`); health checks and
refusals are answered there between calls, so no pool of threads can be taken from them (measured on the
first version: grpc's thread pool queued every call without bound, 200 slow calls took 95 s to drain while
1 s health checks failed). :class:`Admission`

* refuses a Nudge call beyond ``max_calls`` in flight with RESOURCE_EXHAUSTED at once (calls in flight
  are the heavy ones on the pool, server-streaming ones and the one the loop runs);
* runs heavy calls (recording, verifying several trajectories, big batches: milliseconds; see
  :func:`service.transport.servicer.is_heavy`) on a compute pool of ``threads`` threads, so that the loop
  goes on answering while they compute; beyond ``threads`` at once they wait for a turn, up to their
  deadline. Light calls (one trajectory, verified or not: under a millisecond) run on the loop itself, one
  after another: a thread hop costs more than their work, and health checks get their turn between them
  (``tests/service/ops/test_admission.py``: 500 at once). Per-thread state (allocator arenas, onnxruntime and
  numpy scratch) lives in the loop and ``threads`` threads only;
* never counts ``grpc.health.v1`` or reflection; at most ``max_watches`` health Watch streams are open at once;
* counts FetchRecording streams apart (at most ``max_streams``, each bounded in time by the pipeline), so
  that slow readers never take a computing call's place;
* at shutdown (:meth:`close`) refuses new calls with UNAVAILABLE, and :meth:`wait_idle` tells (from any
  thread) when the admitted ones are done.
"""

from __future__ import annotations

import asyncio
import threading
import time
from concurrent import futures
from typing import Callable

import grpc

EXEMPT_PREFIXES = ("/grpc.health.v1.Health/", "/grpc.reflection.")
"""Methods admission never refuses: probes and tooling must answer whatever the load."""
WATCH = "/grpc.health.v1.Health/Watch"
MAX_WATCHES = 16
"""Health Watch streams open at once (each is a coroutine on the loop: cheap, but not free)."""
NO_DEADLINE_S = 86400.0 * 365
"""A call whose time remaining exceeds this has no deadline (waits cannot take grpc's ~forever)."""
NOT_STARTED = "the server is shutting down and did not start this call; retry on another server"
"""UNAVAILABLE message of a call refused at shutdown: it never ran, so retrying it is always safe."""

IDLE_POLL_S = 0.005
"""How often :meth:`Admission.wait_idle` (shutdown only) looks whether the calls in flight are done."""

Refusal = tuple[grpc.StatusCode, str]
"""A call answered without running: its code and message."""


class NoThread(Exception):
    """A heavy call found no free compute thread within its deadline (it never started)."""


class CutOff(Exception):
    """The shutdown grace ended while the call computed on the pool (gRPC UNAVAILABLE, cut off)."""


class NotStarted(Exception):
    """The shutdown grace ended while the call waited for a compute thread (gRPC UNAVAILABLE, "did not
    start": safe to retry)."""


class StreamExpired(Exception):
    """A server-streaming call (FetchRecording) was not read to its end within the server's limit for one
    stream (gRPC DEADLINE_EXCEEDED): its place goes to the next."""


class Admission:
    def __init__(self, max_calls: int, threads: int, max_watches: int = MAX_WATCHES, max_streams: int = 4):
        self.max_calls = max_calls
        self.max_watches = max_watches
        self.max_streams = max_streams
        # where heavy calls run; beyond ``threads`` at once they queue (bounded: at most max_calls)
        self._compute = futures.ThreadPoolExecutor(max_workers=threads, thread_name_prefix="nudge-compute")
        # a plain lock, not a Condition: notifying on every call's end cost more than the admission itself;
        # the one waiter (wait_idle, at shutdown) polls
        self._lock = threading.Lock()
        # guarded by _lock
        self._in_flight = 0
        self._closed = False
        # only the loop thread touches these two
        self._watches = 0
        self._streams = 0
        # set at the end of the grace period: handlers stop at their next check (service.engine.Alive)
        self.stopping = threading.Event()
        # the same on the loop, for the handlers awaiting the pool (see cut_off)
        self._cut: asyncio.Event | None = None

    @property
    def in_flight(self) -> int:
        with self._lock:
            return self._in_flight

    def shutdown(self) -> None:
        """Let the compute threads end (calls still running finish first; none is waited for)."""
        self._compute.shutdown(wait=False, cancel_futures=True)

    def close(self) -> None:
        """Refuse every new Nudge call with UNAVAILABLE (calls already admitted go on)."""
        with self._lock:
            self._closed = True

    def wait_idle(self, timeout: float) -> int:
        """Wait up to ``timeout`` s for the admitted calls to finish; -> how many are still running."""
        end = time.monotonic() + timeout
        while (left := self.in_flight) and (wait := end - time.monotonic()) > 0:
            time.sleep(min(IDLE_POLL_S, wait))
        return left

    def enter(self) -> Refusal | None:
        """Count one more Nudge call in flight (None), or refuse it: shutting down, or at the limit."""
        with self._lock:
            if self._closed:
                return grpc.StatusCode.UNAVAILABLE, NOT_STARTED
            if self._in_flight >= self.max_calls:
                return (grpc.StatusCode.RESOURCE_EXHAUSTED, f"the server is at its limit of {self.max_calls} calls "
                        "in flight (--max-concurrent-rpcs); retry with backoff")
            self._in_flight += 1
            return None

    def leave(self) -> None:
        with self._lock:
            self._in_flight -= 1

    async def offload(self, fn: Callable[[], object], remaining: float | None) -> object:
        """``fn()`` on the compute pool; the call stays counted until ``fn`` has returned, even when the
        awaiting handler is cancelled meanwhile (the shutdown must not close the recorder under it).
        Raises :class:`NoThread` when no thread took it within ``remaining`` seconds."""
        if remaining is not None and remaining > NO_DEADLINE_S:
            remaining = None  # a call without a deadline: grpc reports ~forever, beyond a wait's range

        def run():
            try:
                return fn()
            finally:
                self.leave()

        work = self._compute.submit(run)
        done = asyncio.wrap_future(work)
        cut = asyncio.ensure_future(self._cut_event().wait())
        try:
            finished, _ = await asyncio.wait({done, cut}, timeout=remaining, return_when=asyncio.FIRST_COMPLETED)
            if done not in finished and work.cancel():  # never started: nothing runs on, ``run`` will not leave
                self.leave()
                if cut in finished:
                    raise NotStarted(NOT_STARTED)
                raise NoThread(f"no free compute thread within the call's deadline ({remaining:.3f} s)")
            if done not in finished and cut not in finished:
                # started, past its deadline: it sees the deadline at its next check and ends
                finished, _ = await asyncio.wait({done, cut}, return_when=asyncio.FIRST_COMPLETED)
            if done in finished:
                return done.result()
            # the grace is over and the thread is inside a step Python cannot interrupt: the call is answered
            # now (UNAVAILABLE, cut off) and the thread runs on, still counted, until the step ends
            raise CutOff()
        except asyncio.CancelledError:
            if work.cancel():
                self.leave()
            raise
        finally:
            cut.cancel()
            if not done.done():  # the thread runs on after its call was answered: its outcome is dropped
                done.add_done_callback(lambda f: f.cancelled() or f.exception())

    def _cut_event(self) -> asyncio.Event:
        """Set (on the loop) by :meth:`cut_off`; made on the loop at the first offload."""
        if self._cut is None:
            self._cut = asyncio.Event()
            if self.stopping.is_set():
                self._cut.set()
        return self._cut

    def cut_off(self) -> None:
        """On the loop, at the end of the grace: every call awaiting the compute pool is answered now (see
        :meth:`offload`) rather than cancelled by gRPC's own shutdown (bare CANCELLED, or "Cancelling all
        calls")."""
        self._cut_event().set()

    def open_stream(self) -> Refusal | None:
        """One more FetchRecording stream (None), or refused: shutting down, or too many open. Streams are
        counted apart from ``max_calls``: a reader that takes its pieces slowly holds a stream's place, never
        the place of a computing call (33 slow readers once refused every call, Info included)."""
        with self._lock:
            if self._closed:
                return grpc.StatusCode.UNAVAILABLE, NOT_STARTED
        if self._streams >= self.max_streams:
            return (grpc.StatusCode.RESOURCE_EXHAUSTED, f"the server already streams {self.max_streams} recordings "
                    "(--max-fetch-streams); retry with backoff")
        self._streams += 1
        return None

    def close_stream(self) -> None:
        self._streams -= 1

    def open_watch(self) -> Refusal | None:
        """One more health Watch stream (None), or refused: too many open."""
        if self._watches >= self.max_watches:
            return (grpc.StatusCode.RESOURCE_EXHAUSTED, f"the server already streams {self.max_watches} health "
                    "Watch calls; use Check or retry later")
        self._watches += 1
        return None

    def close_watch(self) -> None:
        self._watches -= 1
