"""Answers that fit the server's message limit: an Extrapolate whose answer cannot fit is refused before
it computes, and any answer over the limit is refused by the pipeline with a message naming the limit.

gRPC refuses to send a message over ``grpc.max_send_message_length`` after the handler returned: the
client got RESOURCE_EXHAUSTED ("Sent message larger than max") while the call log and metrics said OK,
after 0.7 s of work (64 trajectories x 64 λ, verified: about 10 MB against 4 MiB). Both refusals here are
:class:`nudge.errors.TooLarge` (RESOURCE_EXHAUSTED) raised inside the handler, so the log says what the
client got.
"""

from __future__ import annotations

import math

from nudge.errors import TooLarge

FLOAT_BYTES = 4
"""A trajectory's values travel as float32 (packed values or raw bytes): 4 bytes each, at least."""
LIMIT_NAME = "max_message_bytes (Info: limits.max_message_bytes, flag --max-message-bytes)"


def trajectories_per_answer(shape: tuple[int, ...], limit: int) -> int:
    """How many trajectories of ``shape`` one answer can hold at most (their values alone)."""
    return limit // (math.prod(shape) * FLOAT_BYTES)


def check_extrapolate(shape: tuple[int, ...], items: int, lambdas: int, verify: bool, limit: int) -> None:
    """Before the work: ``items`` trajectories x ``lambdas`` steps (and as many realized ones with
    ``verify``) must fit ``limit`` bytes, counting the trajectories' values only (a lower bound)."""
    per_step = 2 if verify else 1
    wanted = items * lambdas * per_step
    fit = trajectories_per_answer(shape, limit)
    if wanted > fit:
        raise TooLarge(
            f"the answer would hold {items} x {lambdas} trajectories{' and as many realized ones' if verify else ''}"
            f" ({wanted * math.prod(shape) * FLOAT_BYTES:,} bytes of values at least), over this server's "
            f"{LIMIT_NAME} of {limit:,} bytes; one answer holds at most {fit // per_step} trajectories x lambdas"
            f"{' when verified' if verify else ''}: send fewer trajectories or lambdas per call")


def check_answer(response, limit: int, method: str) -> None:
    """After the work: the serialized answer (a protobuf message, or bytes already serialized) must fit
    ``limit`` bytes."""
    size = response.ByteSize() if hasattr(response, "ByteSize") else len(response)
    if size > limit:
        raise TooLarge(f"the answer to this {method} call holds {size:,} bytes, over this server's {LIMIT_NAME} "
                       f"of {limit:,} bytes; ask for less per call (fewer trajectories, lambdas or texts)")
