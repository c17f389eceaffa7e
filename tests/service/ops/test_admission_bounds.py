"""service.ops.admission.Admission's bounds counted call by call, with no server: exactly max_calls calls
in flight and exactly max_watches Watch streams, the next one refused with its message, a slot freed by
each leave; after close every new call is refused UNAVAILABLE. And its ends: shutdown cancels the queued
work without waiting for the running; a call past its deadline once started is waited for; the end of the
grace answers the waiting (not started) and the computing (cut off) at once."""

from __future__ import annotations

import asyncio
import gc
import logging
import threading
import time

import grpc
import pytest

from service.ops.admission import MAX_WATCHES, NO_DEADLINE_S, NOT_STARTED, Admission, CutOff, NoThread, NotStarted


@pytest.fixture
def admission():
    made = []

    def make(max_calls=3, threads=1, **kw):
        a = Admission(max_calls, threads, **kw)
        made.append(a)
        return a

    yield make
    for a in made:
        a.shutdown()


@pytest.mark.parametrize("limit", [1, 2, 5])
def test_exactly_max_calls_are_admitted(admission, limit):
    a = admission(limit)
    assert [a.enter() for _ in range(limit)] == [None] * limit
    assert a.in_flight == limit
    code, message = a.enter()
    assert code == grpc.StatusCode.RESOURCE_EXHAUSTED
    assert f"limit of {limit} calls in flight" in message and "--max-concurrent-rpcs" in message
    assert a.in_flight == limit  # a refusal takes no slot
    a.leave()
    assert a.enter() is None and a.in_flight == limit
    assert a.enter()[0] == grpc.StatusCode.RESOURCE_EXHAUSTED


def test_closed_refuses_every_new_call_and_keeps_the_admitted(admission):
    a = admission(3)
    assert a.enter() is None
    a.close()
    assert a.enter() == (grpc.StatusCode.UNAVAILABLE, NOT_STARTED)
    assert a.in_flight == 1
    a.leave()
    assert a.in_flight == 0 and a.enter() == (grpc.StatusCode.UNAVAILABLE, NOT_STARTED)


@pytest.mark.parametrize("limit", [1, 3])
def test_exactly_max_watches_are_open(admission, limit):
    a = admission(max_watches=limit)
    assert [a.open_watch() for _ in range(limit)] == [None] * limit
    code, message = a.open_watch()
    assert code == grpc.StatusCode.RESOURCE_EXHAUSTED and f"already streams {limit} health Watch" in message
    a.close_watch()
    assert a.open_watch() is None
    assert a.open_watch()[0] == grpc.StatusCode.RESOURCE_EXHAUSTED


def test_the_default_watch_bound(admission):
    a = admission()
    assert MAX_WATCHES == 16 and a.max_watches == 16
    assert all(a.open_watch() is None for _ in range(16)) and a.open_watch() is not None


def test_wait_idle_counts_the_calls_still_running(admission):
    a = admission(3)
    assert a.wait_idle(0.0) == 0
    a.enter(), a.enter()
    assert a.wait_idle(0.02) == 2
    threading.Timer(0.05, a.leave).start()
    threading.Timer(0.05, a.leave).start()
    assert a.wait_idle(5.0) == 0


def test_offload_runs_on_the_pool_and_leaves_once(admission):
    a = admission(3, threads=1)
    assert a.enter() is None
    names = []
    result = asyncio.run(a.offload(lambda: names.append(threading.current_thread().name) or 42, remaining=5.0))
    assert result == 42 and names[0].startswith("nudge-compute") and a.in_flight == 0


def test_offload_without_a_free_thread_within_the_deadline_never_starts(admission):
    a = admission(3, threads=1)
    release = threading.Event()

    async def main():
        a.enter(), a.enter()
        busy = asyncio.ensure_future(a.offload(release.wait, remaining=None))
        await asyncio.sleep(0.05)
        ran = []
        with pytest.raises(NoThread, match="no free compute thread within the call's deadline"):
            await a.offload(lambda: ran.append(1), remaining=0.05)
        assert a.in_flight == 1 and not ran  # the refused one left; the busy one still counts
        release.set()
        await busy

    asyncio.run(main())
    assert a.in_flight == 0


def test_shutdown_returns_at_once_cancels_the_queued_and_lets_the_running_finish(admission):
    a = admission(3, threads=1)
    release, ran = threading.Event(), []

    async def main():
        a.enter(), a.enter()
        running = asyncio.ensure_future(a.offload(lambda: release.wait(5) and ran.append("running"), remaining=None))
        await asyncio.sleep(0.05)  # it holds the one thread
        queued = asyncio.ensure_future(a.offload(lambda: ran.append("queued"), remaining=None))
        await asyncio.sleep(0.05)
        t0 = time.monotonic()
        a.shutdown()
        assert time.monotonic() - t0 < 0.5  # it did not wait for the running call
        with pytest.raises(asyncio.CancelledError):
            await queued  # cancelled in the queue: it never runs
        release.set()
        await running

    asyncio.run(main())
    assert ran == ["running"]


def test_wait_idle_waits_for_calls_that_end_within_its_timeout(admission):
    a = admission(3)
    a.enter()
    threading.Timer(0.05, a.leave).start()
    assert a.wait_idle(0.5) == 0  # under a second: it still waits


def test_a_call_without_a_deadline_waits_as_long_as_it_takes(admission):
    a = admission(3, threads=1)
    a.enter()
    # grpc reports "no deadline" as ~forever: a wait of that length would overflow the loop's timer
    assert asyncio.run(a.offload(lambda: 7, remaining=NO_DEADLINE_S * 10)) == 7 and a.in_flight == 0


def test_a_started_call_past_its_deadline_is_waited_for_and_answered(admission):
    a = admission(3, threads=1)
    a.enter()
    assert asyncio.run(a.offload(lambda: time.sleep(0.2) or "done", remaining=0.02)) == "done"
    assert a.in_flight == 0


def test_the_grace_ending_answers_waiting_and_computing_calls_at_once(admission):
    a = admission(3, threads=1)
    release = threading.Event()
    assert not a.stopping.is_set()

    async def main():
        a.enter(), a.enter()
        computing = asyncio.ensure_future(a.offload(lambda: release.wait(5), remaining=None))
        await asyncio.sleep(0.05)
        waiting = asyncio.ensure_future(a.offload(lambda: None, remaining=None))
        await asyncio.sleep(0.05)
        a.cut_off()
        with pytest.raises(CutOff):
            await computing
        with pytest.raises(NotStarted, match="did not start this call"):
            await waiting
        assert a.in_flight == 1  # the computing thread runs on, still counted, until its step ends
        release.set()
        deadline = time.monotonic() + 5
        while a.in_flight and time.monotonic() < deadline:
            await asyncio.sleep(0.01)
        assert a.in_flight == 0

    asyncio.run(main())


def test_a_call_offloaded_after_the_grace_ended_is_answered_at_once(admission):
    a = admission(3, threads=1)
    release = threading.Event()
    a.stopping.set()  # the server sets it at the end of the grace, before the loop's event exists

    async def main():
        a.enter()
        t0 = time.monotonic()
        # whether the thread took it before the answer (cut off) or not (not started) is a race; never waited for
        with pytest.raises((CutOff, NotStarted)):
            await a.offload(lambda: release.wait(5), remaining=None)
        assert time.monotonic() - t0 < 2
        release.set()

    asyncio.run(main())


@pytest.mark.parametrize("limit", [1, 3])
def test_exactly_max_streams_recordings_stream_at_once(admission, limit):
    a = admission(max_streams=limit)
    assert [a.open_stream() for _ in range(limit)] == [None] * limit
    assert a.open_stream() == (grpc.StatusCode.RESOURCE_EXHAUSTED, f"the server already streams {limit} "
                               "recordings (--max-fetch-streams); retry with backoff")
    a.close_stream()
    assert a.open_stream() is None and a.open_stream()[0] == grpc.StatusCode.RESOURCE_EXHAUSTED
    for _ in range(limit):
        a.close_stream()
    assert [a.open_stream() for _ in range(limit)] == [None] * limit  # every place freed, none twice
    assert a.in_flight == 0  # streams never take a computing call's place


def test_the_default_stream_bound_and_no_stream_after_close(admission):
    a = admission()
    assert a.max_streams == 4 and all(a.open_stream() is None for _ in range(4)) and a.open_stream() is not None
    b = admission()
    b.close()
    assert b.open_stream() == (grpc.StatusCode.UNAVAILABLE, NOT_STARTED)


def test_a_call_cut_off_that_fails_afterwards_leaves_no_unretrieved_error(admission, caplog):
    a = admission(3, threads=1)
    release = threading.Event()

    def fails_late():
        release.wait(5)
        raise RuntimeError("failed after its call was answered")

    async def main():
        a.enter()
        call = asyncio.ensure_future(a.offload(fails_late, remaining=None))
        await asyncio.sleep(0.05)
        a.cut_off()
        with pytest.raises(CutOff):
            await call
        release.set()
        deadline = time.monotonic() + 5
        while a.in_flight and time.monotonic() < deadline:
            await asyncio.sleep(0.01)
        await asyncio.sleep(0.05)  # the thread's outcome reaches the loop

    with caplog.at_level(logging.ERROR, logger="asyncio"):
        asyncio.run(main())
        gc.collect()
    assert a.in_flight == 0
    # its outcome was taken and dropped: no "exception was never retrieved", no callback that failed
    assert "exception was never retrieved" not in caplog.text
    assert [r.getMessage() for r in caplog.records if r.name == "asyncio" and r.levelno >= logging.ERROR] == []
