"""What every result module shares: a wire message's optional fields read into Python values, and any
result turned into plain JSON values.

A field a server did not set (an older server, or an answer without it) reads as None, never as the
message's default, so a caller can tell "not said" from zero.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from clients.arrays import from_tensor
from nudge.wire import DECODING_NAMES

Point2 = tuple[float, float]
"""A point on the plane, ``(x, y)`` in the domain's plane units (reacher: metres, nav2d: arena units)."""


# ---- wire -> results -------------------------------------------------------------------------------------

def point2(msg, field: str) -> Point2 | None:
    if not msg.HasField(field):
        return None
    p = getattr(msg, field)
    return (p.x, p.y)


def tensor(msg, field: str) -> np.ndarray | None:
    return from_tensor(getattr(msg, field)) if msg.HasField(field) else None


def recording(msg) -> str | None:
    """The response's recording path on the server; None unless it recorded."""
    return msg.recording or None


def decoding(msg) -> str:
    """The response's decoding, "anchored" or "plain"; a server that does not say (UNSPECIFIED) decoded plainly."""
    return DECODING_NAMES.get(msg.decoding, "plain")


# ---- results -> JSON -------------------------------------------------------------------------------------

def as_json(value):
    """Any result (or nesting of them) -> JSON-ready values: arrays become nested lists of floats."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: as_json(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return {str(k): as_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [as_json(v) for v in value]
    return value
