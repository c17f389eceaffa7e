"""Arrays in a tool's answer: inline when small, else kept here and served as ``nudge://arrays/ID``.

An agent's context is the scarce thing: a long trajectory inline would crowd out everything else, so past
``inline_values`` numbers the answer carries a URI the agent reads only if it needs the numbers. The store
is bounded (the oldest array goes first) and lives as long as this MCP server.
"""

from __future__ import annotations

import json
import threading
import uuid
from collections import OrderedDict

import numpy as np

from clients.mcp.outputs import StateArray

URI_PREFIX = "nudge://arrays/"


class ArrayGone(KeyError):
    """An array URI that this server never issued or has dropped."""


class ArrayStore:
    def __init__(self, inline_values: int, capacity: int):
        self.inline_values = inline_values
        self.capacity = capacity
        self._arrays: OrderedDict[str, np.ndarray] = OrderedDict()
        # tools run on worker threads
        self._lock = threading.Lock()

    def out(self, array: np.ndarray | None) -> StateArray | None:
        """``array`` as an answer's field: inline, or stored and named by URI."""
        if array is None:
            return None
        a = np.asarray(array, dtype=np.float32)
        if a.ndim == 1:
            a = a[:, None]
        shape = list(a.shape)
        if a.size <= self.inline_values:
            return StateArray(shape=shape, values=rows(a), uri=None)
        key = uuid.uuid4().hex
        with self._lock:
            self._arrays[key] = a
            while len(self._arrays) > self.capacity:
                self._arrays.popitem(last=False)
        return StateArray(shape=shape, values=None, uri=URI_PREFIX + key)

    def json(self, key: str) -> str:
        """The stored array ``key`` as ``{"shape": [...], "values": [[...], ...]}``."""
        with self._lock:
            a = self._arrays.get(key)
        if a is None:
            raise ArrayGone(f"{URI_PREFIX}{key} is not held here: this server keeps the last {self.capacity} "
                            f"large arrays; call the tool again")
        return json.dumps({"shape": list(a.shape), "values": rows(a)})


def rows(a: np.ndarray) -> list[list[float]]:
    """A float32 array's rows, each number the shortest decimal that reads back as the same float32
    (0.02, not 0.019999999552965164): a third of the characters, nothing lost."""
    return [[float(str(v)) for v in row] for row in a]
