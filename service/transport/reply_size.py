"""Answers that fit the server's message limit: an Extrapolate whose answer cannot fit is refused before
it computes, and any answer over the limit is refused by the pipeline with a message naming the limit.

gRPC refuses to send a message over ``grpc.max_send_message_length`` after the handler returned: the
client got RESOURCE_EXHAUSTED ("Sent message larger than max") while the call log and metrics said OK,
after 0.7 s of work (64 trajectories x 64 λ, verified: about 10 MB against 4 MiB). Both refusals here are
:class:`nudge.errors.TooLarge` (RESOURCE_EXHAUSTED) raised inside the handler, so the log says what the
client got.

An Extrapolate answer is one step per trajectory and λ, and one item per trajectory. :func:`step_bytes`
sizes a step from what every step has (the trajectory, the point, the final position, λ: fixed sizes,
exact) plus, with ``verify``, the realized trajectory and :data:`VERIFICATION_ALLOWANCE` for the rest of
the verification (actions and texts: measured at most 894 bytes over a realized reacher trajectory, 304
for nav2d); each item is allowed :data:`ITEM_ALLOWANCE` (feedback, reading, familiarity: measured 330-400
bytes). Info reports, per domain, the steps that fit with ``max_batch`` items
(:func:`max_steps`): a call within them is answered. A verification text longer than its allowance
could still make an answer too large after the work: :func:`check_answer` then refuses it, naming the limit.
"""

from __future__ import annotations

import numpy as np

from nudge import wire
from nudge.errors import TooLarge
from nudge.v1 import nudge_pb2 as pb

LIMIT_NAME = "max_message_bytes (Info: limits.max_message_bytes, flag --max-message-bytes)"
VERIFICATION_ALLOWANCE = 1536
"""Bytes allowed per verification beyond its realized trajectory (actions, summary, figures)."""
ITEM_ALLOWANCE = 2048
"""Bytes allowed per answer item beyond its steps (domain, parsed feedback, reading, familiarity)."""


def step_bytes(shape: tuple[int, ...], embedding_dim: int, verify: bool) -> int:
    """Serialized bytes allowed for one Extrapolate step (see the module's docstring)."""
    step = pb.ExtrapolationStep()
    setattr(step, "lambda", 1.0)
    wire.fill(step.trajectory, np.ones(shape, np.float32), False)
    wire.fill(step.point, np.ones(embedding_dim, np.float32), False)
    step.final_position.x, step.final_position.y = 1.0, 1.0
    if verify:
        wire.fill(step.verification.realized, np.ones(shape, np.float32), False)
    size = step.ByteSize() + (VERIFICATION_ALLOWANCE if verify else 0)
    # the tag and length that put the step into the answer's `steps`
    return size + 1 + len(_varint(size))


def answer_bytes(shape: tuple[int, ...], embedding_dim: int, items: int, lambdas: int, verify: bool) -> int:
    """Bytes allowed for an Extrapolate answer of ``items`` trajectories x ``lambdas``."""
    return items * ITEM_ALLOWANCE + items * lambdas * step_bytes(shape, embedding_dim, verify)


def max_steps(shape: tuple[int, ...], embedding_dim: int, verify: bool, limit: int, max_batch: int) -> int:
    """The most steps (trajectories x lambdas) an answer of up to ``max_batch`` items holds within ``limit``."""
    return max(0, limit - max_batch * ITEM_ALLOWANCE) // step_bytes(shape, embedding_dim, verify)


def check_extrapolate(shape: tuple[int, ...], embedding_dim: int, items: int, lambdas: int, verify: bool,
                      limit: int, max_batch: int) -> None:
    """Before the work: ``items`` trajectories x ``lambdas`` steps must fit ``limit`` bytes."""
    wanted = answer_bytes(shape, embedding_dim, items, lambdas, verify)
    if wanted > limit:
        kind = "verified " if verify else ""
        raise TooLarge(
            f"the answer would hold {items} x {lambdas} {kind}steps, about {wanted:,} bytes, over this server's "
            f"{LIMIT_NAME} of {limit:,} bytes; one answer holds {max_steps(shape, embedding_dim, verify, limit, max_batch)}"
            f" {kind}steps (trajectories x lambdas; Info: domains[].max_{'verified_' if verify else ''}extrapolate_steps)"
            ": send fewer trajectories or lambdas per call")


def check_answer(response, limit: int, method: str) -> None:
    """After the work: the serialized answer (a protobuf message, or bytes already serialized) must fit
    ``limit`` bytes."""
    size = response.ByteSize() if hasattr(response, "ByteSize") else len(response)
    if size > limit:
        raise TooLarge(f"the answer to this {method} call holds {size:,} bytes, over this server's {LIMIT_NAME} "
                       f"of {limit:,} bytes; ask for less per call (fewer trajectories, lambdas or texts)")


def _varint(n: int) -> bytes:
    out = bytearray()
    while True:
        out.append((n & 0x7F) | (0x80 if n > 0x7F else 0))
        n >>= 7
        if not n:
            return bytes(out)
