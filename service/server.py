"""The gRPC server: Nudge, grpc.health.v1 and (optionally) server reflection on one port, with graceful
shutdown.

It is a grpc.aio server on an event loop of its own thread (uvloop's by default, ``--event-loop``): every
handler runs on that loop
(:mod:`service.transport.pipeline`), light calls to the end, heavy ones handed to the compute pool
(:mod:`service.ops.admission`). Measured against grpc's thread-pool server (one more thread hop per call and a
pool of threads taking turns with the GIL): see docs/scale.md. The class's own methods are synchronous and
may be called from any other thread.

Start order: bind the port (TLS when configured) and answer health NOT_SERVING at once, load and check
every model (a bad file stops the start with an :class:`ArtifactError`), clean the recordings directory
of what an interrupted run left, then flip health to SERVING and print ``serving on HOST:PORT``.

Shutdown (:meth:`Server.stop`): health NOT_SERVING and new Nudge calls UNAVAILABLE ("did not start": safe
to retry); calls in flight get ``grace_s`` to finish; then every call still on the compute pool is answered
UNAVAILABLE at once (``status.SHUT_DOWN``; one still waiting for a thread: "did not start") and its thread
stops at its next check; new calls go on getting "did not start" for ``DRAIN_S`` more, then grpc closes
the port; the recorder is closed only once no handler runs. All within grace + 0.6 s.
"""

from __future__ import annotations

import asyncio
import threading
import time

import grpc
from grpc_health.v1 import _async as health_async
from grpc_health.v1 import health_pb2, health_pb2_grpc

from nudge.errors import NudgeError
from nudge.text import encoder as text_encoder
from nudge.v1 import nudge_pb2, nudge_pb2_grpc
from service import models
from service.config import ServerConfig
from service.engine import Engine, Limits
from service.ops import admission, auth, metrics
from service.ops.readiness import Readiness
from service.ops.retention import Retention, RetentionPolicy, clean_leftovers
from service.recording.deferred import DeferredRecorder
from service.transport import reflection_v1
from service.transport.call_log import CallLog
from service.transport.pipeline import Pipeline, Registry
from service.transport.servicer import NudgeServicer
from service.verify import verify, verify_many

STOP_WAIT_S = 0.1
"""After the grace: how long compute threads get to reach their next check (their calls are answered at
once, see Admission.cut_off); one still inside a step is left running, and the recorder is not closed."""
GRPC_STOP_S = 0.25
"""The grace of grpc's own stop: answers already given are on their way out; it returns once they are."""
DRAIN_S = 0.25
"""After the last call in flight ended, how long new calls still get the documented UNAVAILABLE ("did not
start this call") before grpc closes the port: a client whose call just ended sends its next one within
milliseconds, and one that reached grpc's own shutdown was answered a bare CANCELLED (seen in 3 of 4
SIGTERM runs of tools/load.py on grpc.aio, 4 of 20 before)."""
SERVICE_NAME = nudge_pb2.DESCRIPTOR.services_by_name["Nudge"].full_name
"""nudge.v1.Nudge: the name health and reflection know the service by."""
HEALTH_NAME = health_pb2.DESCRIPTOR.services_by_name["Health"].full_name
STATUS = health_pb2.HealthCheckResponse


class Health(health_async.HealthServicer):
    """The standard asyncio health service, whose Watch streams end (OK) at shutdown: grpc's stop(grace)
    waits for every open call, and the base class's Watch never ends by itself. Reads the base class's
    status table and hooks its ``_set`` (grpcio-health-checking 1.85.1, pinned); the SIGTERM test covers it."""

    def __init__(self):
        super().__init__()
        self._changed = asyncio.Condition()
        self._ended = False

    async def _set(self, service: str, status) -> None:
        await super()._set(service, status)
        async with self._changed:
            self._changed.notify_all()

    async def Watch(self, request, context):
        last = None
        while True:
            status = self._server_status.get(request.service, STATUS.SERVICE_UNKNOWN)
            if status != last:
                # written without the lock: a client that does not read must not hold up set() (the shutdown)
                await context.write(STATUS(status=status))
                last = status
            async with self._changed:
                if self._ended:
                    return
                if self._server_status.get(request.service, STATUS.SERVICE_UNKNOWN) == last:
                    await self._changed.wait()

    async def end_watches(self) -> None:
        self._ended = True
        async with self._changed:
            self._changed.notify_all()


def channel_options(config: ServerConfig) -> list[tuple[str, int]]:
    """grpc server options: message limits, port sharing (only for a supervisor's workers: elsewhere a second
    server on a taken port must fail, not share it silently) and the connection age after which clients are
    sent GOAWAY, so that long-lived clients re-resolve and spread over replicas added since."""
    limit = config.max_message_bytes
    options = [("grpc.max_receive_message_length", limit), ("grpc.max_send_message_length", limit),
               ("grpc.so_reuseport", 1 if config.reuse_port else 0)]
    if config.max_connection_age_s > 0:
        age_ms = int(config.max_connection_age_s * 1000)
        # calls in flight on an aged connection get the shutdown grace to finish before it is closed
        options += [("grpc.max_connection_age_ms", age_ms),
                    ("grpc.max_connection_age_grace_ms", int(config.grace_s * 1000) + 1000)]
    return options


class StartError(NudgeError):
    """The server cannot start as configured (port taken, bad address)."""


def new_event_loop(kind: str) -> asyncio.AbstractEventLoop:
    """A fresh event loop of ``kind`` (:data:`service.config.EVENT_LOOPS`). uvloop's runs grpc.aio's calls with
    less CPU of its own than asyncio's (docs/scale.md, ``tools/bench_percall.py``); both run the same handlers,
    and the tests run on both."""
    if kind == "asyncio":
        return asyncio.new_event_loop()
    try:
        import uvloop
    except ImportError:
        raise StartError("--event-loop uvloop needs the uvloop package (pip install -e '.[serve]'); or serve "
                         "with --event-loop asyncio") from None
    return uvloop.new_event_loop()


class Server:
    def __init__(self, config: ServerConfig):
        self.config = config.validate()
        self.admission = admission.Admission(config.max_concurrent_rpcs, config.threads,
                                             max_streams=config.max_fetch_streams)
        self.servicer = NudgeServicer(config.max_message_bytes, self.admission.stopping, config.max_batch,
                                       recordings=config.recordings, max_recorded_batch=config.max_recorded_batch,
                                       max_fetch_streams=config.max_fetch_streams,
                                       fetch_stream_s=config.fetch_stream_s)
        self._readiness: asyncio.Future | None = None
        self.recorder: DeferredRecorder | None = None
        self.stopped = threading.Event()
        self.metrics = metrics.for_server(config)
        self._loop = new_event_loop(self.config.event_loop)
        self._thread = threading.Thread(target=self._loop.run_forever, name="nudge-loop", daemon=True)
        self._thread.start()
        try:
            self.port = self._run(self._build())
        except BaseException:
            self._end_loop()
            raise

    def _run(self, coroutine):
        """Run ``coroutine`` on the server's loop and wait for its result (from any other thread)."""
        return asyncio.run_coroutine_threadsafe(coroutine, self._loop).result()

    async def _build(self) -> int:
        c = self.config
        self.health = Health()
        finishers = ([CallLog().finisher] if c.log_calls else []) + ([self.metrics.finisher] if self.metrics else [])
        pipeline = Pipeline(self.admission, self.servicer.heavy, self.admission.stopping,
                            auth.TokenCheck(c.token) if c.token else None, tuple(finishers),
                            max_answer_bytes=c.max_message_bytes, stream_limit_s=c.fetch_stream_s)
        registry = Registry()
        nudge_pb2_grpc.add_NudgeServicer_to_server(self.servicer, registry)
        health_pb2_grpc.add_HealthServicer_to_server(self.health, registry)
        if c.reflection:
            reflection_v1.enable(registry, SERVICE_NAME, HEALTH_NAME)
        self.grpc = grpc.aio.server(options=channel_options(c))
        pipeline.install(registry, self.grpc)
        for name in ("", SERVICE_NAME):
            await self.health.set(name, STATUS.NOT_SERVING)
        address = f"{c.host}:{c.port}"
        try:
            if c.tls_cert is not None:
                port = self.grpc.add_secure_port(address, auth.server_credentials(c.tls_cert, c.tls_key,
                                                                                  c.tls_client_ca))
            else:
                port = self.grpc.add_insecure_port(address)
        except RuntimeError as e:
            raise StartError(f"cannot listen on {address}: {e}; is another server running there?") from None
        if port == 0:
            raise StartError(f"cannot listen on {address}; is another server running there?")
        return port

    @property
    def address(self) -> str:
        return f"{self.config.host}:{self.port}"

    def start(self) -> "Server":
        """Listen, load the models, then serve. Raises ArtifactError (after stopping) on bad model files."""
        return self.listen().load()

    def listen(self) -> "Server":
        """Accept calls: health answers NOT_SERVING and the Nudge calls UNAVAILABLE until :meth:`load`."""
        self._run(self.grpc.start())
        return self

    def load(self) -> "Server":
        """Load and check every model (on the calling thread: the loop answers meanwhile), then answer:
        health SERVING."""
        try:
            engine = self._load()
        except BaseException:
            self._run(self.grpc.stop(None))
            self._end_loop()
            raise
        self.servicer.ready(engine, self.config.max_concurrent_rpcs)
        if self.metrics is not None:
            self.metrics.serve(self.recorder)
        for name in ("", SERVICE_NAME):
            self._run(self.health.set(name, STATUS.SERVING))
        ready = Readiness(self.recorder.stalled_for, self.config.recordings, self.config.record_all)
        self._readiness = asyncio.run_coroutine_threadsafe(ready.watch(self._set_serving), self._loop)
        return self

    async def _set_serving(self, serving: bool) -> None:
        """Health of this server as it can do its work (service.ops.readiness); ignored once it stops."""
        for name in ("", SERVICE_NAME):
            await self.health.set(name, STATUS.SERVING if serving else STATUS.NOT_SERVING)

    def _load(self) -> Engine:
        c = self.config
        served = models.load_all(c.artifacts)
        encoder = text_encoder.load_optional(c.artifacts, models.session_options())
        c.recordings.mkdir(parents=True, exist_ok=True)
        self.cleaned = clean_leftovers(c.recordings)
        retention = RetentionPolicy(c.recordings, Retention(c.recordings_max_bytes, c.recordings_max_files,
                                                            c.recordings_max_age_s))
        retention.make_room()  # files past their age (or a lowered limit) go now, not at the first recording
        self.recorder = DeferredRecorder(c.recordings, {name: m.context for name, m in served.items()}, retention,
                                         self.admission.stopping)
        return Engine(served, verify=verify, recorder=self.recorder, record_all=c.record_all,
                      allow_recording=c.allow_recording,
                      limits=Limits(max_feedback_chars=c.max_feedback_chars, max_batch=c.max_batch),
                      observer=self.metrics, text_encoder=encoder, verify_many=verify_many)

    def stop(self, grace: float | None = None) -> int:
        """Health NOT_SERVING and new calls refused; calls in flight get ``grace`` seconds, then stop at
        their next check (UNAVAILABLE); -> how many handlers were still running when this returned (each
        is inside one step that Python cannot interrupt; its client already has its answer, or will)."""
        if self.stopped.is_set():
            return 0
        grace = self.config.grace_s if grace is None else grace
        if self._readiness is not None:
            self._readiness.cancel()
        self._run(self.health.enter_graceful_shutdown())  # watchers hear NOT_SERVING now
        self.admission.close()  # new Nudge calls: UNAVAILABLE "did not start"
        self._run(self.health.end_watches())  # open Watch streams would otherwise hold the whole grace period
        self.admission.wait_idle(grace)
        self.admission.stopping.set()  # the grace is over: handlers stop at their next check
        # and the calls awaiting the compute pool are answered now (UNAVAILABLE, cut off), not cancelled later
        self._loop.call_soon_threadsafe(self.admission.cut_off)
        left = self.admission.wait_idle(STOP_WAIT_S)
        if grace > 0:
            time.sleep(DRAIN_S)
        # a grace even when no handler runs: an answered call's status may still be on its way out, and
        # stop(0) would cancel it; stop returns as soon as every call has ended
        self._run(self.grpc.stop(GRPC_STOP_S))
        if left == 0 and self.recorder is not None:
            self.recorder.close()  # never under a running handler: it would fail that call
        if self.metrics is not None:
            self.metrics.close()
        self.admission.shutdown()
        self._end_loop()
        self.stopped.set()
        return self.admission.in_flight

    def _end_loop(self) -> None:
        self._loop.call_soon_threadsafe(self._loop.stop)
        self._thread.join(5)
        if not self._thread.is_alive():
            self._loop.close()

    def wait(self) -> None:
        self.stopped.wait()
