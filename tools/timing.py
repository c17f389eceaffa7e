"""Timing helpers for ``tools/bench.py`` and ``tools/profile_stages.py``: interleaved sequential latencies,
throughput with a fixed number of calls in flight, per-call timing of an in-process function (all in
seconds), and the service's Adjust run in process, bytes to bytes, without gRPC."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

import numpy as np

from nudge.v1 import nudge_pb2 as pb


def percentiles(samples: np.ndarray, qs=(50, 90, 99)) -> dict[str, float]:
    """Seconds -> {"p50": ..., ...} in seconds."""
    return {f"p{q}": float(np.percentile(samples, q)) for q in qs}


def rounds_order(names: list[str], i: int) -> list[str]:
    """The order of round ``i``: rotated by one each round, so that every name takes every place in a round
    alike and no name follows itself across two rounds. (Reversing every other round, as this did before,
    made the first and the last name repeat at every other boundary: that call then found its own server's
    caches warm and measured faster, the floor's echo among them: docs/scale.md.) With one or
    two names the order stays fixed, the only one that never repeats a name."""
    k = len(names)
    if k <= 2:
        return list(names)
    s = i % k
    return names[s:] + names[:s]


def sequential(calls: dict[str, Callable[[], object]], n: int, warmup: int = 0) -> dict[str, np.ndarray]:
    """Latency of each call, one at a time, interleaved call by call (:func:`rounds_order`) so that a noisy
    moment of the machine hits every call alike. Returns {name: (n,) seconds}."""
    names = list(calls)
    for _ in range(warmup):
        for name in names:
            calls[name]()
    out = {name: np.empty(n) for name in names}
    clock = time.perf_counter
    for i in range(n):
        for name in rounds_order(names, i):
            fn = calls[name]
            t0 = clock()
            fn()
            out[name][i] = clock() - t0
    return out


def throughput(start: Callable[[], object], n: int, in_flight: int, timeout: float = 60.0) -> float:
    """Calls per second for ``n`` calls with ``in_flight`` outstanding at any time. ``start`` begins one
    call and returns a future with ``add_done_callback`` and ``exception`` (a gRPC future)."""
    slots = threading.Semaphore(in_flight)
    finished = threading.Event()
    lock = threading.Lock()
    state = {"done": 0, "error": None}

    def on_done(f) -> None:
        error = f.exception()
        with lock:
            state["done"] += 1
            if error is not None and state["error"] is None:
                state["error"] = error
            if state["done"] == n:
                finished.set()
        slots.release()

    t0 = time.perf_counter()
    for _ in range(n):
        slots.acquire()
        start().add_done_callback(on_done)
    if not finished.wait(timeout):
        raise TimeoutError(f"{n - state['done']} of {n} calls still unfinished after {timeout} s")
    elapsed = time.perf_counter() - t0
    if state["error"] is not None:
        raise RuntimeError(f"a call failed during the throughput run: {state['error']}")
    return n / elapsed


def per_call(fn: Callable[[], object], n: int, warmup: int = 0, gap: float = 0.0) -> np.ndarray:
    """(n,) seconds, one sample per call of ``fn``; with ``gap``, each call follows a sleep of that long."""
    for _ in range(warmup):
        fn()
    out = np.empty(n)
    clock = time.perf_counter
    for i in range(n):
        if gap:
            time.sleep(gap)
        t0 = clock()
        fn()
        out[i] = clock() - t0
    return out


class InProcessContext:
    """The part of grpc.ServicerContext the servicer uses, for calling it without a server."""

    def cancelled(self) -> bool:
        return False

    def time_remaining(self):
        return None

    def abort(self, code, details):
        raise RuntimeError(f"{code.name}: {details}")


def in_process_adjust(servicer, request: pb.AdjustRequest) -> Callable[[], bytes]:
    """One Adjust through ``servicer`` as the server runs it minus gRPC's transport: request bytes ->
    AdjustRequest -> servicer (engine: parse, E_tau, D_tau) -> AdjustResponse -> bytes."""
    raw = request.SerializeToString()
    ctx = InProcessContext()
    parse, handle = pb.AdjustRequest.FromString, servicer.Adjust

    def one() -> bytes:
        return handle(parse(raw), ctx).SerializeToString()

    return one
