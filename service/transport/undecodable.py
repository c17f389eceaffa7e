"""Request bytes that are no request message at all: they never reach a handler as a message.

grpc's own answer to a deserializer that raises is INTERNAL "Exception deserializing request!", with a
traceback in the log. :func:`tolerant` wraps a method's deserializer so that bytes that do not parse become
an :class:`Undecodable`, which ``service.transport.pipeline`` answers INVALID_ARGUMENT naming the message type
expected.
"""

from __future__ import annotations

from collections.abc import Callable

from nudge.errors import InvalidInput


class Undecodable:
    """Stands in for a request whose bytes did not parse, so that the pipeline can answer for it."""

    def __init__(self, message_type: str, error: Exception):
        self.message_type, self.error = message_type, error

    def problem(self) -> InvalidInput:
        return InvalidInput(f"the request bytes are not a valid {self.message_type} ({self.error}); "
                            f"expected a serialized {self.message_type} message")


def tolerant(parse: Callable[[bytes], object] | None) -> Callable[[bytes], object] | None:
    """``parse`` (the generated stubs pass ``MessageClass.FromString``) -> one that returns an
    :class:`Undecodable` instead of raising."""
    if parse is None:
        return None
    cls = getattr(parse, "__self__", None)
    message_type = cls.DESCRIPTOR.full_name if hasattr(cls, "DESCRIPTOR") else "request"

    def deserialize(raw: bytes):
        try:
            return parse(raw)
        except Exception as e:  # noqa: BLE001 - DecodeError, or whatever else the parser raises: no request
            return Undecodable(message_type, e)

    return deserialize
