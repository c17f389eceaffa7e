"""Watching calls live: a recording fetched from the server (FetchRecording) is forwarded to a running Rerun
viewer, as Rerun's own ``connect_grpc`` reaches one (``rerun`` on the desktop, ``rerun --serve-web`` for
the browser).

The client streams what it fetched; the server never connects anywhere. A server that opened connections
to addresses its callers name would be a relay into its own network (any host and port it can reach, the
cluster's internal services included) for whoever may call it, and each recording would leave through a
second channel besides the authenticated one. Here the file comes over the same authorised, size-checked
FetchRecording as ``--save``, and the viewer is the caller's, on the caller's side: no trust on the server
changes.

The viewer gets the file's own recording (its application and recording ids, so two calls are two
recordings) as its chunks, and the file's layout as the connection's default blueprint (what
``connect_grpc(default_blueprint=...)`` sends). Rerun's importer for ``.rrd`` files (``log_file_from_path``)
would do both, but it streams on a thread of its own that a flush does not wait for: the end of the file
was lost. Needs ``rerun-sdk`` (the ``viewer`` extra, or the serve install); it is imported only here.
"""

from __future__ import annotations

import socket
import urllib.parse
from dataclasses import dataclass
from pathlib import Path

DEFAULT_VIEWER = "rerun+http://127.0.0.1:9876/proxy"
"""Where ``rerun`` (desktop or ``--serve-web``) listens for SDKs by default."""
SCHEMES = ("rerun", "rerun+http", "rerun+https")
"""The URL schemes ``connect_grpc`` takes; its path must be ``/proxy``."""
REACH_TIMEOUT_S = 3.0
"""How long to try reaching the viewer before saying that none listens there."""


class ViewerError(Exception):
    """No viewer could be reached at the address, or the address is not one Rerun's connect_grpc takes."""


@dataclass(frozen=True)
class Streamed:
    # the viewer's address, as connect_grpc took it
    url: str
    # the recording's application id (its layout in the viewer), e.g. "nudge-reacher-adjust"
    application_id: str
    # the recording's id: each call is its own recording in the viewer
    recording_id: str


def viewer_url(url: str | None = None) -> str:
    """``url`` as connect_grpc takes it: None for the default viewer, a port number for the default host,
    or a ``rerun+http://HOST:PORT/proxy`` URL (schemes: rerun, rerun+http, rerun+https)."""
    if url is None or url == "":
        return DEFAULT_VIEWER
    if url.isdigit():
        return f"rerun+http://127.0.0.1:{int(url)}/proxy"
    parts = urllib.parse.urlsplit(url)
    if parts.scheme not in SCHEMES or not parts.hostname or parts.path != "/proxy":
        raise ViewerError(f"viewer address {url!r} is not one Rerun connects to; expected a port or "
                          f"{' / '.join(s + '://HOST:PORT/proxy' for s in SCHEMES)}, e.g. {DEFAULT_VIEWER}")
    return url


def _reachable(url: str) -> None:
    parts = urllib.parse.urlsplit(url)
    port = parts.port or (443 if parts.scheme == "rerun+https" else 9876)
    try:
        with socket.create_connection((parts.hostname, port), timeout=REACH_TIMEOUT_S):
            return
    except OSError as e:
        raise ViewerError(f"no Rerun viewer listens at {url} ({e.strerror or e}); start one with `rerun` "
                          f"(desktop) or `rerun --serve-web` (browser), or name another with --connect URL") from None


def send_to_viewer(path: str | Path, url: str | None = None) -> Streamed:
    """Forward the ``.rrd`` at ``path`` to the viewer at ``url`` (see :func:`viewer_url`); returns once every
    chunk has been handed to the connection and flushed."""
    url = viewer_url(url)
    _reachable(url)
    try:
        import rerun as rr
        import rerun_bindings
        from rerun.chunk import RrdReader
        from rerun.recording_stream import RecordingStream
    except ImportError:
        raise ViewerError("streaming to a viewer needs rerun-sdk (pip install 'nudge[viewer]')") from None
    try:
        reader = RrdReader(Path(path))
        store, layouts = reader.recordings()[0], reader.blueprints()
    except (ValueError, IndexError) as e:
        raise ViewerError(f"{path} holds no Rerun recording to stream: {e}") from None
    rec = rr.RecordingStream(store.application_id, recording_id=store.recording_id)
    try:
        rec.set_log_time_enabled(False)
        default = None
        if layouts:
            # the file's blueprint, copied into a memory sink of a blueprint stream: what connect_grpc sends
            # the viewer first, as the recording's default layout
            stream = RecordingStream._from_native(rerun_bindings.new_blueprint(
                application_id=store.application_id, make_default=False, make_thread_default=False,
                default_enabled=True))
            sink = stream.memory_recording()
            stream.send_chunks(reader.stream(store=layouts[0]))
            stream.flush()
            default = sink.storage
        rerun_bindings.connect_grpc(url=url, default_blueprint=default, recording=rec.to_native())
        rec.send_chunks(reader.stream(store=store))
        rec.flush()
    finally:
        rec.disconnect()
    return Streamed(url, store.application_id, store.recording_id)
