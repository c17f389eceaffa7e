"""The resources: the service's recordings, fetched through FetchRecording, and the large arrays of
earlier answers (:mod:`clients.mcp.arrays`).

A read that fails is an MCP error carrying the service's message: "no such" (NOT_FOUND, or an array this
server no longer holds) as invalid params, anything else as an internal error with the message.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import grpc
from mcp.server.mcpserver.exceptions import ResourceError, ResourceNotFoundError

from clients.cli import error_line
from clients.client import NudgeClient, NudgeClientError
from clients.mcp import descriptions
from clients.mcp.arrays import URI_PREFIX, ArrayGone, ArrayStore
from clients.mcp.convert import RECORDING_PREFIX

RRD_MIME = "application/octet-stream"
"""Rerun registers no media type for .rrd; the bytes are opened with ``rerun FILE.rrd``."""


class Resources:
    def __init__(self, client: NudgeClient, arrays: ArrayStore, max_recording_bytes: int):
        self.client = client
        self.arrays = arrays
        self.max_recording_bytes = max_recording_bytes

    def recording(self, name: str) -> bytes:
        """The recording ``name`` (an answer's ``recording.name``), whole."""
        with tempfile.TemporaryDirectory(prefix="nudge-mcp-") as tmp:
            path = Path(tmp) / "recording.rrd"
            try:
                self.client.fetch_recording(name, path, max_bytes=self.max_recording_bytes)
            except NudgeClientError as e:
                line = error_line(e, e.target)
                if e.code in (grpc.StatusCode.NOT_FOUND, grpc.StatusCode.INVALID_ARGUMENT):
                    raise ResourceNotFoundError(line) from None
                raise ResourceError(line) from None
            return path.read_bytes()

    def array(self, key: str) -> str:
        try:
            return self.arrays.json(key)
        except ArrayGone as e:
            raise ResourceNotFoundError(e.args[0]) from None

    def register(self, server) -> None:
        server.resource(RECORDING_PREFIX + "{name}", name="recording", title="Rerun recording of a call",
                        description=descriptions.RECORDINGS, mime_type=RRD_MIME)(self.recording)
        server.resource(URI_PREFIX + "{key}", name="array", title="A large array of an answer",
                        description=descriptions.ARRAYS, mime_type="application/json")(self.array)
