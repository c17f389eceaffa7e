"""Opening and closing one `.rrd` file per call without leaking rerun-sdk threads (rerun-sdk 0.41).

Measured with ``python -m tools.recording_soak --naive`` (see that script): a ``RecordingStream`` per
call, saved with ``save(path, default_blueprint=...)``, flushed, disconnected and deleted, keeps 4 OS
threads and about 1.6 MB alive per file for the life of the process (rerun issue #2116). Two causes,
2 threads each:

1. The data stream is only torn down by ``flush_and_cleanup_orphaned_recordings()``; the
   ``disconnect_orphaned_recordings()`` that ``RecordingStream.__del__`` runs leaves its threads.
2. ``save(default_blueprint=...)`` and ``send_blueprint`` each build a fresh *blueprint* stream that no
   cleanup call ever frees.

So :func:`open_memory` keeps **one blueprint stream per application id** for the life of the process
and, for each file, logs the blueprint into a fresh in-memory sink of that stream (a sink is drained by the
file that takes it, so it cannot be reused). The **data stream is new per file**, so every file is its
own recording with its own recording id (files written by one re-pointed stream would share an id and
merge when opened together in one viewer), and it is freed right after the file is finalized.
Threads then stay flat at the blueprint streams' count, whatever the number of files.

Files are built one at a time, process-wide (``_lock``): freeing streams while another file is being
written deadlocks rerun-sdk 0.41 (see ``_lock``). A file is built in memory (a call's is well under a few
MB) and written to disk by :mod:`service.recording.recorder`, which then knows its exact size before the
first byte lands.
"""

from __future__ import annotations

import contextlib
import threading
import uuid
from typing import Iterator

import rerun as rr
import rerun.blueprint as rrb
import rerun_bindings
from rerun.recording_stream import RecordingStream

_lock = threading.RLock()
# one file is written at a time, process-wide. release_orphans() blocks in a flush while holding the GIL,
# and a file sink's writer thread needs the GIL to drop the numpy-backed arrays it has written: with a
# second file being written at the same time the two wait on each other for ever (seen in
# test_concurrent_recordings with 4 threads; gdb: `flush_and_cleanup_orphaned_recordings` ->
# `flush_blocking` against `file_writer` -> `arrow::py::NumPyBuffer::~NumPyBuffer` -> `PyGILState_Ensure`).
_blueprint_streams: dict[str, RecordingStream] = {}
# application id -> its one blueprint stream, for the life of the process. rerun-sdk 0.41 frees no
# blueprint stream (not even through release_orphans), so they are shared process-wide: 2 threads per
# application id, however many Recorders come and go.


class Built:
    """What :func:`open_memory` made: the complete file's bytes, set when its ``with`` block ends."""

    def __init__(self):
        self.data = b""


@contextlib.contextmanager
def open_memory(*, application_id: str, blueprint: rrb.Blueprint,
                name: str) -> Iterator[tuple[rr.RecordingStream, Built]]:
    """A fresh stream into memory with ``blueprint`` as the default layout; on exit ``Built.data`` holds
    the complete file (footer written) and the stream's threads are gone. No rerun thread touches a disk:
    the caller writes the bytes itself, so a full disk is an ``OSError`` in its own write (a rerun file
    sink whose writer thread met ENOSPC raised "File-writer thread shut down prematurely" and could leave
    a call blocked in it for good). Thread-safe: callers take turns."""
    with _lock:
        rec = rr.RecordingStream(application_id, recording_id=uuid.uuid4())
        built = Built()
        try:
            storage = rerun_bindings.memory_recording(rec.to_native())
            sink = _blueprint_sink(application_id, blueprint)
            rerun_bindings.send_blueprint(sink.storage, make_active=False, make_default=True,
                                          recording=rec.to_native())
            del sink
            rec.send_recording_name(name)
            # the wall clock would add a `log_time` time line to every entity logged with set_time
            rec.set_log_time_enabled(False)
            yield rec, built
            rec.flush()
            built.data = storage.drain_as_bytes()
        finally:
            rec.disconnect()
            del rec
            release_orphans()


def _blueprint_sink(application_id: str, blueprint: rrb.Blueprint) -> rr.MemoryRecording:
    """``blueprint`` logged into a fresh in-memory sink of the application's long-lived blueprint stream
    (what rerun.blueprint.api.create_in_memory_blueprint does, minus the new stream). Called under _lock."""
    stream = _blueprint_streams.get(application_id)
    if stream is None:
        stream = RecordingStream._from_native(rerun_bindings.new_blueprint(
            application_id=application_id, make_default=False, make_thread_default=False, default_enabled=True))
        _blueprint_streams[application_id] = stream
    sink = stream.memory_recording()
    stream.set_time("blueprint", sequence=0)
    blueprint.to_blueprint()._log_to_stream(stream)
    return sink


def release_orphans() -> None:
    """Free every stream no Python object refers to any more (process-wide, cheap when there are none).
    Only while no file is being written: see _lock."""
    with _lock:
        rerun_bindings.flush_and_cleanup_orphaned_recordings()


def os_threads() -> int:
    """Threads of this process as the kernel counts them (rerun's are not Python threads)."""
    return int(_proc_status("Threads"))


def rss_kib() -> int:
    """Resident set size of this process, KiB."""
    return int(_proc_status("VmRSS").split()[0])


def _proc_status(key: str) -> str:
    with open("/proc/self/status") as f:
        for line in f:
            k, _, v = line.partition(":")
            if k == key:
                return v.strip()
    raise KeyError(f"{key} is not in /proc/self/status")
