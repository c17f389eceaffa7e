"""A typed Python client of the nudge.v1 service: numpy arrays in, frozen dataclasses out.

    with NudgeClient("127.0.0.1:50051") as c:
        r = c.adjust(trajectory, "reach higher", verify=True)
        r.trajectory, r.words, r.verification.passed
        r = c.adjust(trajectory, ask=(-2.0, 0.0), verify=True)   # 2 cm left, met in execution
        r.reading.ask, r.realization.met

Every call has a deadline (``timeout`` seconds). A call that fails with UNAVAILABLE (no server yet, a
restart) or CANCELLED (this client never cancels its own calls: a server that shuts down drops the calls it
had received but not started) is retried ``retries`` more times with exponential backoff; any other failure
raises :class:`NudgeClientError` at once, carrying the gRPC code and the server's message.

Retries are safe: a call with a side effect (``record=True`` writes a file on the server) is retried only
when it provably never ran (no connection was made, or the server answered that it did not start it);
a call cut off mid-way by a server shutdown raises instead of running twice. Calls without side effects
(everything else: the answers are pure functions of the request) are retried on any UNAVAILABLE or
CANCELLED.

Security: ``root_certificates`` (PEM bytes or a path) makes the channel TLS; ``client_certificate`` and
``client_key`` add a client certificate (mutual TLS); ``token`` sends ``authorization: Bearer TOKEN``
with every call (over TLS, or over loopback plaintext).

Several replicas: a target such as ``dns:///nudge.default.svc.cluster.local:50051`` (a headless Service) or
``ipv4:10.0.0.1:50051,10.0.0.2:50051`` is resolved to every address, and calls are spread over them
round-robin (:func:`service_config`): a replica that is shutting down (health NOT_SERVING) or gone is
skipped, and the retry of a call that failed UNAVAILABLE goes to the next replica. Retries are this
client's alone (gRPC's own retry policy stays off): two layers would multiply the attempts, and gRPC's would
replay a call with a side effect that this client refuses to repeat.

Batches: :meth:`NudgeClient.adjust_batch` and its siblings send a (batch, length, state_dim) array as one
call (at most ``Info().limits.max_batch`` items) and return one result per item.

Your own trajectories: every call that sends trajectories takes ``dt=`` (seconds between your states; 0:
the model's) and ``unit=`` (e.g. ``"cells"`` for nav2d positions); with either, a trajectory may hold any
number of states, and the server brings it into the model's layout (:mod:`nudge.inputs`: resampled in
time, unwrapped, converted) or refuses it saying why. The answer's ``input_report.note`` says what was
done; its trajectories are in the model's layout. Reacher-v5 observations convert first with
:func:`nudge.domains.reacher.from_gymnasium`.
"""

from __future__ import annotations

import dataclasses
import json
import random
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import grpc
from grpc_health.v1 import health_pb2, health_pb2_grpc

from clients import results as R
from clients.arrays import TensorError, to_tensor
from nudge.v1 import nudge_pb2 as pb
from nudge.wire import DECODINGS
from nudge.v1 import nudge_pb2_grpc

if TYPE_CHECKING:
    from clients.session import Session

DEFAULT_TARGET = "127.0.0.1:50051"


def service_config() -> str:
    """gRPC's service config for the channel (a JSON document by gRPC's own definition): round-robin over
    every resolved address, and client-side health checking (a replica answering NOT_SERVING gets no calls)."""
    return json.dumps({"loadBalancingConfig": [{"round_robin": {}}], "healthCheckConfig": {"serviceName": ""}})



RETRIED = (grpc.StatusCode.UNAVAILABLE, grpc.StatusCode.CANCELLED)
"""Codes a call is retried on (see the module docstring)."""

_TRANSPORT_WORDS = ("connect", "resolv", "socket", "dns")
_NEVER_RAN = ("failed to connect", "did not start this call", "errors resolving", "dns resolution")
# UNAVAILABLE messages after which a call certainly did not run on a server: no connection was made, or
# the server refused it at shutdown before starting it (service.ops.admission.NOT_STARTED)
# words of gRPC's own UNAVAILABLE messages ("failed to connect to all addresses", "errors resolving", "Socket
# closed"); the server's own UNAVAILABLE ("still loading its models") has none of them


class NudgeClientError(Exception):
    """A call failed: ``code`` is the gRPC status code, ``details`` the server's message."""

    def __init__(self, code: grpc.StatusCode, details: str, *, method: str = "", target: str = "", attempts: int = 1):
        self.code = code
        self.details = details
        self.method = method
        self.target = target
        self.attempts = attempts
        super().__init__(f"{code.name}: {details}")

    @property
    def unreachable(self) -> bool:
        """No server answered at all (nothing listening, unknown host, connection lost), as opposed to a
        server that answered UNAVAILABLE itself (e.g. while it loads its models)."""
        text = self.details.lower()
        return self.code == grpc.StatusCode.UNAVAILABLE and (not text or any(w in text for w in _TRANSPORT_WORDS))


class NudgeClient:
    def __init__(self, target: str = DEFAULT_TARGET, *, timeout: float = 10.0, retries: int = 3,
                 backoff: float = 0.1, max_backoff: float = 1.0, encoding: str = "data",
                 max_message_bytes: int = 64 * 1024 * 1024, root_certificates: bytes | str | Path | None = None,
                 client_certificate: bytes | str | Path | None = None, client_key: bytes | str | Path | None = None,
                 token: str | None = None):
        if timeout <= 0:
            raise ValueError(f"timeout must be > 0 seconds, got {timeout}")
        if retries < 0:
            raise ValueError(f"retries must be >= 0, got {retries}")
        self.target = target
        # seconds each attempt may take (the gRPC deadline)
        self.timeout = timeout
        # extra attempts after an UNAVAILABLE failure
        self.retries = retries
        # first pause between attempts, doubled each time up to max_backoff (seconds)
        self.backoff = backoff
        self.max_backoff = max_backoff
        # how trajectories travel: "data" (raw float32 bytes) or "values" (packed floats)
        self.encoding = encoding
        to_tensor([], encoding)  # fail now on an unknown encoding
        options = [
            ("grpc.max_send_message_length", max_message_bytes),
            ("grpc.max_receive_message_length", max_message_bytes),
            # reconnect as fast as we retry: gRPC's default 1 s reconnect backoff would make the channel
            # fail our retries instantly without dialling again
            ("grpc.initial_reconnect_backoff_ms", int(backoff * 1000)),
            ("grpc.min_reconnect_backoff_ms", int(backoff * 1000)),
            ("grpc.max_reconnect_backoff_ms", int(max_backoff * 1000)),
            ("grpc.enable_retries", 0),
            ("grpc.service_config", service_config()),
        ]
        # sent with every call (health checks too: harmless, and a server without a token ignores it)
        self._metadata = (("authorization", f"Bearer {token}"),) if token else None
        if root_certificates is not None or client_certificate is not None:
            creds = grpc.ssl_channel_credentials(root_certificates=_pem(root_certificates),
                                                 private_key=_pem(client_key), certificate_chain=_pem(client_certificate))
            self._channel = grpc.secure_channel(target, creds, options=options)
        else:
            self._channel = grpc.insecure_channel(target, options=options)
        self._stub = nudge_pb2_grpc.NudgeStub(self._channel)
        self._health = health_pb2_grpc.HealthStub(self._channel)

    # ---- lifecycle ---------------------------------------------------------------------------------------

    def close(self) -> None:
        self._channel.close()

    def __enter__(self) -> "NudgeClient":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ---- calls -------------------------------------------------------------------------------------------

    def info(self) -> R.Info:
        """The served domains, their layouts, vocabularies and models, and the request limits."""
        return self._call("Info", self._stub.Info, pb.InfoRequest(), R.info_of)

    def health(self, service: str = "") -> str:
        """The grpc.health.v1 status name: "SERVING", "NOT_SERVING", ... ("" = the whole server)."""
        r = self._call("Health.Check", self._health.Check, health_pb2.HealthCheckRequest(service=service))
        return health_pb2.HealthCheckResponse.ServingStatus.Name(r.status)

    def echo(self, payload: bytes = b"") -> bytes:
        """The server's do-nothing call, the baseline of benchmarks."""
        return self._call("Echo", self._stub.Echo, pb.EchoRequest(payload=payload)).payload

    def encode_trajectory(self, trajectory, *, domain: str = "reacher", dt: float | None = None,
                          unit: str | None = None) -> R.EncodeResult:
        """A trajectory (length, state_dim) -> its point E_tau(tau). ``dt``, ``unit``: your own layout (module
        docstring)."""
        req = pb.EncodeRequest(domain=domain, trajectory=self._tensor(trajectory, "trajectory"),
                               **input_layout(dt, unit))
        return self._call("Encode", self._stub.Encode, req, R.encode_of)

    def encode_feedback(self, text: str, *, domain: str = "reacher") -> R.EncodeResult:
        """A feedback text -> its vector E_l(f) and the words it parsed to."""
        return self._call("Encode", self._stub.Encode, pb.EncodeRequest(domain=domain, feedback=text), R.encode_of)

    def adjust(self, trajectory, feedback: str | None = None, *, ask: R.Ask | tuple[float, float] | None = None,
               strict: bool = False, domain: str = "reacher", verify: bool = False, record: bool = False,
               decoding: str = "anchored", dt: float | None = None, unit: str | None = None,
               open_loop: bool = False) -> R.AdjustResult:
        """``trajectory`` changed as ``feedback`` says: anchored at its first state (``decoding="plain"``: the
        paper's D_tau(E_tau(tau) + E_l(f))); ``verify`` executes it from that state (MuJoCo / the grid),
        ``record`` writes a .rrd.

        ``ask`` instead of text (never both): an :class:`~clients.results.Ask`, or ``(dx, dy)`` meaning the
        sized ask for that change in the domain's display unit (reacher cm, nav2d whole cells), which the
        server meets in execution within tolerance (the answer's ``realization``). ``strict``: the server
        refuses text it did not read exactly (its grammar's or rules' own words), short of a sure reading by
        its sentence encoder; the refusal names what it read. ``dt``, ``unit``: ``trajectory`` in your own
        layout (any length; the module docstring). With ``verify``, an unsized feedback whose first decoding
        fails verification is corrected in execution (the answer's ``realization.corrected``);
        ``open_loop`` keeps the first decoding instead."""
        req = pb.AdjustRequest(domain=domain, trajectory=self._tensor(trajectory, "trajectory"), verify=verify,
                               record=record, decoding=_decoding(decoding), strict=strict, open_loop=open_loop,
                               **_text_or_ask(feedback, ask), **input_layout(dt, unit))
        return self._call("Adjust", self._stub.Adjust, req, R.adjust_of, side_effect=record)

    def session(self, trajectory=None, *, domain: str = "reacher", verify: bool = True, dt: float | None = None,
                unit: str | None = None) -> "Session":
        """A conversation starting from ``trajectory`` (None: the domain's built-in example): each
        ``session.adjust("a bit more")`` is a turn read against the earlier ones, and moves the session on
        (:class:`clients.session.Session`; the server keeps nothing between turns). ``dt``, ``unit``: the
        start in your own layout, brought into the model's here (:func:`nudge.inputs.prepare`, as the server
        would; a refusal raises :class:`nudge.errors.InvalidInput`), since the turns are the model's."""
        from clients.session import Session

        if trajectory is not None and (dt is not None or unit is not None):
            from nudge.domains import get_domain
            from nudge.inputs import InputLayout, prepare

            trajectory = prepare(get_domain(domain), trajectory, InputLayout(dt or 0.0, unit or "")).trajectory
        return Session(self, trajectory, domain=domain, verify=verify)

    def describe(self, before, after, *, domain: str = "reacher", record: bool = False, dt: float | None = None,
                 unit: str | None = None) -> R.DescribeResult:
        """The feedback that takes ``before`` to ``after``: D_l(E_tau(after) - E_tau(before)). ``dt``, ``unit``:
        both in your own layout (each of any length)."""
        req = pb.DescribeRequest(domain=domain, before=self._tensor(before, "before"),
                                 after=self._tensor(after, "after"), record=record, **input_layout(dt, unit))
        return self._call("Describe", self._stub.Describe, req, R.describe_of, side_effect=record)

    def extrapolate(self, trajectory, feedback: str | None = None, *, lambdas: Sequence[float] | None = None,
                    range: tuple[float, float, int] | None = None, ask: R.Ask | tuple[float, float] | None = None,
                    strict: bool = False, domain: str = "reacher", verify: bool = False, record: bool = False,
                    decoding: str = "anchored", dt: float | None = None, unit: str | None = None
                    ) -> R.ExtrapolateResult:
        """The feedback applied lambda times for each lambda (a list, or ``range=(start, stop, count)``),
        decoded as in :meth:`adjust`. ``ask`` and ``strict`` as in :meth:`adjust`: each lambda asks for lambda
        times the ask (a verified step of a sized ask is judged against that)."""
        if (lambdas is None) == (range is None):
            raise ValueError("pass exactly one of lambdas=[...] or range=(start, stop, count)")
        req = pb.ExtrapolateRequest(domain=domain, trajectory=self._tensor(trajectory, "trajectory"), verify=verify,
                                    record=record, decoding=_decoding(decoding), strict=strict,
                                    **_text_or_ask(feedback, ask), **input_layout(dt, unit))
        if lambdas is not None:
            req.lambdas.extend(float(v) for v in lambdas)
        else:
            start, stop, count = range
            req.range.CopyFrom(pb.LambdaRange(start=float(start), stop=float(stop), count=int(count)))
        return self._call("Extrapolate", self._stub.Extrapolate, req, R.extrapolate_of, side_effect=record)

    # ---- batches: one call, one result per item -----------------------------------------------------------

    def encode_trajectories(self, trajectories, *, domain: str = "reacher", dt: float | None = None,
                            unit: str | None = None) -> list[R.EncodeResult]:
        """(batch, length, state_dim) -> each trajectory's point."""
        req = pb.EncodeRequest(domain=domain, trajectory=self._tensor(trajectories, "trajectories"),
                               **input_layout(dt, unit))
        return self._call("Encode", self._stub.Encode, req, _items(R.encode_of))

    def encode_feedbacks(self, texts: Sequence[str], *, domain: str = "reacher") -> list[R.EncodeResult]:
        """Several feedback texts -> each one's vector and words."""
        req = pb.EncodeRequest(domain=domain, feedbacks=list(texts))
        return self._call("Encode", self._stub.Encode, req, _items(R.encode_of))

    def adjust_batch(self, trajectories, feedback: str | Sequence[str], *, domain: str = "reacher",
                     verify: bool = False, record: bool = False, decoding: str = "anchored", dt: float | None = None,
                     unit: str | None = None) -> list[R.AdjustResult]:
        """:meth:`adjust` of each item of ``trajectories`` (batch, length, state_dim): ``feedback`` one text for
        all, or one per item."""
        req = pb.AdjustRequest(domain=domain, trajectory=self._tensor(trajectories, "trajectories"), verify=verify,
                               record=record, decoding=_decoding(decoding), **_feedback(feedback),
                               **input_layout(dt, unit))
        return self._call("Adjust", self._stub.Adjust, req, _items(R.adjust_of), side_effect=record)

    def describe_batch(self, befores, afters, *, domain: str = "reacher", record: bool = False,
                       dt: float | None = None, unit: str | None = None) -> list[R.DescribeResult]:
        """:meth:`describe` of each pair, ``befores`` and ``afters`` (batch, length, state_dim)."""
        req = pb.DescribeRequest(domain=domain, before=self._tensor(befores, "befores"),
                                 after=self._tensor(afters, "afters"), record=record, **input_layout(dt, unit))
        return self._call("Describe", self._stub.Describe, req, _items(R.describe_of), side_effect=record)

    def extrapolate_batch(self, trajectories, feedback: str | Sequence[str], *, lambdas: Sequence[float],
                          domain: str = "reacher", verify: bool = False, record: bool = False,
                          decoding: str = "anchored", dt: float | None = None, unit: str | None = None
                          ) -> list[R.ExtrapolateResult]:
        """:meth:`extrapolate` of each item with the same ``lambdas``."""
        req = pb.ExtrapolateRequest(domain=domain, trajectory=self._tensor(trajectories, "trajectories"),
                                    lambdas=[float(v) for v in lambdas], verify=verify, record=record,
                                    decoding=_decoding(decoding), **_feedback(feedback), **input_layout(dt, unit))
        return self._call("Extrapolate", self._stub.Extrapolate, req, _items(R.extrapolate_of), side_effect=record)

    def fetch_recording(self, name: str, path, *, max_bytes: int = 256 * 1024 * 1024) -> int:
        """Copy the recording ``name`` (a response's ``recording``) from the server to the local file
        ``path``; returns its size. The file is written whole or not at all (a temporary name, renamed
        when every piece has come), and the server's stated size must match what came."""
        return fetch_to_file(self, name, path, max_bytes)

    def stream_recording(self, name: str, url: str | None = None, *, max_bytes: int = 256 * 1024 * 1024):
        """Show the recording ``name`` live in a running Rerun viewer: fetched as :meth:`fetch_recording`
        does, then forwarded to ``url`` (None: the default viewer, ``rerun+http://127.0.0.1:9876/proxy``; a
        port; or a ``rerun+http://HOST:PORT/proxy`` URL). Returns :class:`clients.live.Streamed`; raises
        :class:`clients.live.ViewerError` when no viewer listens there. The server connects nowhere: see
        :mod:`clients.live`."""
        import tempfile

        from clients.live import send_to_viewer, viewer_url

        url = viewer_url(url)  # a bad address fails before the fetch
        with tempfile.TemporaryDirectory(prefix="nudge-live-") as tmp:
            local = Path(tmp) / "recording.rrd"
            self.fetch_recording(name, local, max_bytes=max_bytes)
            return send_to_viewer(local, url)

    # ---- plumbing ----------------------------------------------------------------------------------------

    def _turn(self, request: pb.AdjustRequest) -> tuple[R.AdjustResult, pb.Turn]:
        """A conversation's Adjust (``request.conversation`` set) -> its result and the wire Turn to send back."""
        return self._call("Adjust", self._stub.Adjust, request, lambda r: (R.adjust_of(r), r.turn),
                          side_effect=request.record)

    def _tensor(self, array, what: str) -> pb.Tensor:
        try:
            return to_tensor(array, self.encoding)
        except TensorError as e:
            raise NudgeClientError(grpc.StatusCode.INVALID_ARGUMENT, f"{what}: {e}", target=self.target) from None

    def _call(self, method: str, rpc, request, convert=lambda response: response, *, side_effect: bool = False):
        """One RPC under a deadline, retried with backoff while the server is UNAVAILABLE (a call with a
        ``side_effect`` only when it never ran); the response goes through ``convert`` (wire message ->
        result)."""
        attempts = self.retries + 1
        for attempt in range(1, attempts + 1):
            try:
                response = rpc(request, timeout=self.timeout, metadata=self._metadata)
            except grpc.RpcError as e:
                code, details = e.code(), e.details() or ""
                retry = not side_effect or any(w in details.lower() for w in _NEVER_RAN)
                if code in RETRIED and attempt < attempts and retry:
                    # jitter (each pause is 50-100% of its step) keeps many clients from retrying in lockstep
                    pause = min(self.max_backoff, self.backoff * 2 ** (attempt - 1))
                    time.sleep(pause * (0.5 + 0.5 * random.random()))
                    continue
                raise NudgeClientError(code, details, method=method, target=self.target, attempts=attempt) from None
            try:
                return convert(response)
            except TensorError as e:
                raise NudgeClientError(grpc.StatusCode.INTERNAL, f"the server's {method} answer is malformed: {e}",
                                       method=method, target=self.target, attempts=attempt) from None
        raise AssertionError("unreachable: the last attempt returns or raises")


def _pem(value: bytes | str | Path | None) -> bytes | None:
    """PEM bytes as given, or read from a path."""
    if value is None or isinstance(value, bytes):
        return value
    return Path(value).read_bytes()


def fetch_to_file(client: NudgeClient, name: str, path, max_bytes: int) -> int:
    """:meth:`NudgeClient.fetch_recording`: one server-streaming call under the client's deadline (not
    retried: a half-received file is not resumed)."""
    path = Path(path)
    partial = path.with_name(f".{path.name}.part")

    def failed(code: grpc.StatusCode, details: str) -> NudgeClientError:
        return NudgeClientError(code, details, method="FetchRecording", target=client.target)

    received, total = 0, None
    try:
        with partial.open("wb") as f:
            try:
                for piece in client._stub.FetchRecording(pb.FetchRecordingRequest(name=name), timeout=client.timeout):
                    total = piece.total_bytes if total is None else total
                    if total > max_bytes:
                        raise failed(grpc.StatusCode.RESOURCE_EXHAUSTED,
                                     f"recording {name} holds {total} bytes; at most {max_bytes} are accepted")
                    if piece.offset != received or received + len(piece.data) > total:
                        raise failed(grpc.StatusCode.DATA_LOSS, f"recording {name}: a piece at byte {piece.offset} "
                                     f"after {received} of {total} bytes")
                    f.write(piece.data)
                    received += len(piece.data)
            except grpc.RpcError as e:
                raise failed(e.code(), e.details() or "") from None
        if total is None or received != total:
            raise failed(grpc.StatusCode.DATA_LOSS, f"recording {name}: {received} of {total} bytes came")
        partial.replace(path)
        return received
    finally:
        partial.unlink(missing_ok=True)


def _decoding(name: str) -> int:
    try:
        return DECODINGS[name]
    except KeyError:
        raise ValueError(f"decoding {name!r}; expected one of {sorted(DECODINGS)}") from None


def _text_or_ask(feedback: str | None, ask) -> dict:
    """A single call's feedback fields: the text, or the structured ask instead (exactly one of them)."""
    if ask is None:
        if feedback is None:
            raise ValueError("pass feedback text (e.g. \"reach higher\") or ask=(dx, dy), a change in the "
                             "domain's display unit")
        return {"feedback": feedback}
    if feedback:
        raise ValueError(f"pass feedback text or ask=, not both: got {feedback!r} and {ask!r}")
    return {"ask": ask_message(ask)}


def ask_message(ask) -> pb.Ask:
    """An :class:`~clients.results.Ask`, or ``(dx, dy)`` (the sized ask for that change) -> the wire's Ask."""
    if not isinstance(ask, R.Ask):
        try:
            dx, dy = ask
            ask = R.Ask.change(float(dx), float(dy))
        except (TypeError, ValueError):
            raise ValueError(f"ask is {ask!r}; expected an Ask or (dx, dy), numbers in the domain's display "
                             "unit") from None
    return pb.Ask(dx=float(ask.dx), dy=float(ask.dy), sized=bool(ask.sized), steps=float(ask.steps))


def _feedback(feedback: str | Sequence[str]) -> dict:
    return {"feedback": feedback} if isinstance(feedback, str) else {"feedbacks": list(feedback)}


def _items(convert):
    """A batched answer -> one result per item (the batch's input_report, where there is one, on each)."""
    def items(response):
        report = R.input_report_in(response)
        out = [convert(item) for item in response.items]
        return out if report is None else [dataclasses.replace(r, input_report=report) for r in out]

    return items


def input_layout(dt: float | None, unit: str | None) -> dict:
    """A request's ``input_layout`` when the caller states its own (``dt`` seconds, ``unit``), else nothing:
    the trajectory is then the model's layout exactly, as before such layouts existed."""
    if dt is None and unit is None:
        return {}
    return {"input_layout": pb.InputLayout(dt=float(dt or 0.0), unit=unit or "")}
