"""The one place where errors become gRPC status codes.

Every :class:`nudge.errors.NudgeError` is the caller's to fix and maps to a code by its class; a call the
client gave up on (deadline, cancellation) ends quietly; anything else is a bug: the client gets INTERNAL
with a fixed message and an id, the traceback goes to the server log only. Request bytes that do not
parse are answered through :func:`code_of` too (``service.transport.pipeline``).
"""

from __future__ import annotations

import logging
import uuid

import grpc

from nudge.errors import ArtifactError, InvalidInput, NotFound, NudgeError, TooLarge, UnknownDomain, UnknownWord
from service.engine import CallEnded, NotReady
from service.ops.admission import NOT_STARTED, CutOff, NoThread, NotStarted, StreamExpired
from service.ops.retention import RecordingsFull
from service.recording.errors import RecorderClosed, RecordingCutOff, RecordingStalled, TurnExpired

log = logging.getLogger("service")


CODES: tuple[tuple[type[BaseException], grpc.StatusCode], ...] = (
    # most specific first: the first matching class wins
    (UnknownWord, grpc.StatusCode.INVALID_ARGUMENT),
    (UnknownDomain, grpc.StatusCode.INVALID_ARGUMENT),
    (InvalidInput, grpc.StatusCode.INVALID_ARGUMENT),
    (ArtifactError, grpc.StatusCode.FAILED_PRECONDITION),
    (NotFound, grpc.StatusCode.NOT_FOUND),
    (TooLarge, grpc.StatusCode.RESOURCE_EXHAUSTED),
    (NudgeError, grpc.StatusCode.FAILED_PRECONDITION),
    (NotReady, grpc.StatusCode.UNAVAILABLE),
    (RecordingsFull, grpc.StatusCode.RESOURCE_EXHAUSTED),
    (RecorderClosed, grpc.StatusCode.UNAVAILABLE),
    (NoThread, grpc.StatusCode.DEADLINE_EXCEEDED),
    (TurnExpired, grpc.StatusCode.DEADLINE_EXCEEDED),
    (RecordingStalled, grpc.StatusCode.UNAVAILABLE),
    (StreamExpired, grpc.StatusCode.DEADLINE_EXCEEDED),
)
SHUT_DOWN = ("the server shut down before this call finished (cut off at the end of its --grace period); "
             "it was not completed and no recording was kept")
"""UNAVAILABLE message of a call cut off at shutdown: the one code such calls get (see docs/hardening.md)."""

DEADLINE_SLACK_S = 0.05
"""A call that ends this close to its deadline ended by the deadline (else: the client cancelled it)."""
INTERNAL_MESSAGE = "internal error (id {id}); the server log has the details"
MAX_DETAILS_BYTES = 1536
"""Longest status message sent (UTF-8 bytes). gRPC clients drop trailing metadata over 8 KiB by default
(RESOURCE_EXHAUSTED "received metadata size exceeds soft limit"), and the message travels percent-encoded,
up to 3x longer; so a message that echoes a huge word or text is cut in its middle, keeping its start and
its end (which names what was expected). Every message the service words itself is well below this."""


def code_of(error: BaseException) -> grpc.StatusCode:
    for cls, code in CODES:
        if isinstance(error, cls):
            return code
    return grpc.StatusCode.INTERNAL


def details(error: BaseException) -> str:
    """``str(error)``, cut in the middle to at most MAX_DETAILS_BYTES."""
    text = str(error)
    raw = text.encode()
    if len(raw) <= MAX_DETAILS_BYTES:
        return text
    keep = (MAX_DETAILS_BYTES - 48) // 2
    return (raw[:keep].decode(errors="ignore") + f" ... [{len(raw) - 2 * keep} bytes left out] ... "
            + raw[-keep:].decode(errors="ignore"))


def answer(error: BaseException, method: str, stopping: bool, remaining: float | None) -> tuple[grpc.StatusCode, str]:
    """The code and message a call that raised ``error`` ends with (``method``: its name, for the log;
    ``stopping``: the shutdown grace is over; ``remaining``: the call's seconds left, None = no deadline)."""
    if isinstance(error, (RecordingCutOff, CutOff)):
        return grpc.StatusCode.UNAVAILABLE, SHUT_DOWN
    if isinstance(error, NotStarted):
        return grpc.StatusCode.UNAVAILABLE, NOT_STARTED
    if isinstance(error, (NudgeError, NotReady, RecordingsFull, RecorderClosed, NoThread, TurnExpired,
                          RecordingStalled, StreamExpired)):
        return code_of(error), details(error)
    if isinstance(error, CallEnded):
        if stopping:
            return grpc.StatusCode.UNAVAILABLE, SHUT_DOWN
        # nobody is listening any more; the code only shows up in our own log line
        # the client cancels at its own deadline, a moment before the server's clock gets there
        code = (grpc.StatusCode.DEADLINE_EXCEEDED if remaining is not None and remaining < DEADLINE_SLACK_S
                else grpc.StatusCode.CANCELLED)
        return code, "the call ended before the server finished"
    error_id = uuid.uuid4().hex[:12]
    log.error("internal error %s in %s", error_id, method, exc_info=error)
    return grpc.StatusCode.INTERNAL, INTERNAL_MESSAGE.format(id=error_id)
