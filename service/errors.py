"""The one place where errors become gRPC status codes.

Every :class:`nudge.errors.NudgeError` is the caller's to fix and maps to a code by its class; a call the
client gave up on (deadline, cancellation) ends quietly; anything else is a bug: the client gets INTERNAL
with a fixed message and an id, the traceback goes to the server log only. Bytes that are no request
message at all never reach a handler: :class:`UndecodableRequests` answers them INVALID_ARGUMENT (grpc's
own answer would be INTERNAL "Exception deserializing request!", with a traceback in the log).
"""

from __future__ import annotations

import functools
import logging
import uuid

import grpc
from google.protobuf.message import DecodeError

from nudge.errors import ArtifactError, InvalidInput, NudgeError, UnknownDomain, UnknownWord
from service.core import CallEnded, NotReady
from service.interceptors import UnaryInterceptor

log = logging.getLogger("service")


CODES: tuple[tuple[type[BaseException], grpc.StatusCode], ...] = (
    # most specific first: the first matching class wins
    (UnknownWord, grpc.StatusCode.INVALID_ARGUMENT),
    (UnknownDomain, grpc.StatusCode.INVALID_ARGUMENT),
    (InvalidInput, grpc.StatusCode.INVALID_ARGUMENT),
    (ArtifactError, grpc.StatusCode.FAILED_PRECONDITION),
    (NudgeError, grpc.StatusCode.FAILED_PRECONDITION),
    (NotReady, grpc.StatusCode.UNAVAILABLE),
)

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


def status_handler(method):
    """Wrap a servicer method so that every exception leaves as a status code with a readable message."""

    @functools.wraps(method)
    def wrapper(self, request, context: grpc.ServicerContext):
        try:
            return method(self, request, context)
        except (NudgeError, NotReady) as e:
            context.abort(code_of(e), details(e))
        except CallEnded:
            # nobody is listening any more; the code only shows up in our own log line
            # the client cancels at its own deadline, a moment before the server's clock gets there
            remaining = context.time_remaining()
            code = (grpc.StatusCode.DEADLINE_EXCEEDED if remaining is not None and remaining < DEADLINE_SLACK_S
                    else grpc.StatusCode.CANCELLED)
            context.abort(code, "the call ended before the server finished")
        except Exception:
            error_id = uuid.uuid4().hex[:12]
            log.exception("internal error %s in %s", error_id, method.__name__)
            context.abort(grpc.StatusCode.INTERNAL, INTERNAL_MESSAGE.format(id=error_id))

    return wrapper


class _Undecodable:
    """Stands in for a request whose bytes did not parse, so that the handler can answer for it."""

    def __init__(self, message_type: str, error: DecodeError):
        self.message_type, self.error = message_type, error


class UndecodableRequests(UnaryInterceptor):
    """Wraps every unary-unary handler: request bytes that do not parse get INVALID_ARGUMENT naming the
    message type expected."""

    def wrap(self, method: str, handler: grpc.RpcMethodHandler) -> grpc.RpcMethodHandler:
        if handler.request_deserializer is None:
            return handler
        parse, inner = handler.request_deserializer, handler.unary_unary
        # the generated stubs pass MessageClass.FromString
        cls = getattr(parse, "__self__", None)
        message_type = cls.DESCRIPTOR.full_name if hasattr(cls, "DESCRIPTOR") else "request"

        def deserialize(raw: bytes):
            try:
                return parse(raw)
            except DecodeError as e:
                return _Undecodable(message_type, e)

        def behaviour(request, context):
            if isinstance(request, _Undecodable):
                e = InvalidInput(f"the request bytes are not a valid {request.message_type} ({request.error}); "
                                 f"expected a serialized {request.message_type} message")
                context.abort(code_of(e), details(e))
            return inner(request, context)

        return grpc.unary_unary_rpc_method_handler(behaviour, request_deserializer=deserialize,
                                                   response_serializer=handler.response_serializer)
