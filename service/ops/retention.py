"""The recordings directory's limits: retention (bytes, files, age; oldest removed first), free-space
checks, and the clean-up of files a crash left behind.

Recordings are written under a temporary name (``.NAME.rrd.partial``, see
:mod:`service.recording.recorder`) and renamed when complete, so a ``*.rrd`` is complete by construction;
anything else found at start (partials, and ``.rrd`` files that do not verify, written by older builds)
is removed and reported by :func:`clean_leftovers`.
"""

from __future__ import annotations

import contextlib
import fcntl
import logging
import math
import os
import shutil
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

log = logging.getLogger("service.recordings")

PARTIAL_SUFFIX = ".partial"
"""A file being written: ``.<final name>.partial``; never served, removed at the next start."""
FOOTER = b"RRF2FOOT"
"""rerun-sdk 0.41's .rrd footer magic, followed by 4 bytes; a file cut short lacks it."""
MIN_FREE_BYTES = 64 * 1024 * 1024
"""Free space below which no recording is started (the disk is "full" for recordings)."""


class RecordingsFull(Exception):
    """No recording can be written now: the disk is (nearly) full (gRPC RESOURCE_EXHAUSTED)."""


@dataclass(frozen=True)
class Retention:
    # 0 = no limit, for each of the three
    max_bytes: int = 0
    max_files: int = 0
    max_age_s: float = 0.0


def is_complete(path: Path) -> bool:
    """The file ends in the .rrd footer (cheap: its last 12 bytes) and rerun's reader finds a recording."""
    try:
        with open(path, "rb") as f:
            f.seek(0, os.SEEK_END)
            if f.tell() < 64:
                return False
            f.seek(-12, os.SEEK_END)
            if not f.read().startswith(FOOTER):
                return False
        import warnings

        import rerun.chunk

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return len(rerun.chunk.RrdReader(path).recordings()) >= 1
    except (OSError, RuntimeError, ValueError):
        return False


def check_free(directory: Path, min_free: int | None = None) -> None:
    min_free = MIN_FREE_BYTES if min_free is None else min_free
    free = shutil.disk_usage(directory).free
    if free < min_free:
        raise RecordingsFull(f"the recordings disk has {mib(free, math.floor)} MiB free, under the "
                             f"{mib(min_free, math.ceil)} MiB it keeps free; no recording was written; retry "
                             "without record, or free space on the server")


def disk_full(directory: Path) -> bool:
    """Whether :func:`check_free` would refuse a recording now."""
    try:
        return shutil.disk_usage(directory).free < MIN_FREE_BYTES
    except OSError:
        return True


def mib(n: int, rounding) -> str:
    """``n`` bytes in MiB to one decimal, rounded down (math.floor) or up (math.ceil): a free figure rounded
    down and a threshold rounded up can never print equal while one is under the other."""
    return f"{rounding(n / 2**20 * 10) / 10:.1f}"


class DirectoryTurn:
    """One writer at a time in a recordings directory, across the processes sharing it (the workers of
    ``--workers N``): an exclusive ``flock`` on the directory itself (no lock file to serve, count or
    clean up) held from the room made for a file to its final name, so that the room one worker made is
    not taken by another's file (two workers, each making room for its own file only, kept 20.06 MB
    against a 20 MB cap)."""

    def __init__(self, directory: Path):
        self.path = Path(directory)

    @contextlib.contextmanager
    def held(self, waiting: Callable[[], None], poll_s: float = 0.002):
        """Hold the directory's turn; while it is taken, ``waiting()`` is called every ``poll_s`` and may
        raise to give up."""
        fd = os.open(self.path, os.O_RDONLY | os.O_DIRECTORY)
        try:
            while True:
                try:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                    break
                except BlockingIOError:
                    waiting()
                    time.sleep(poll_s)
            yield
        finally:
            os.close(fd)  # closing the descriptor releases the lock


def clean_leftovers(directory: Path) -> list[str]:
    """Remove what an interrupted server left: partial files, and .rrd files that are not complete.
    -> the names removed (also logged)."""
    removed = []
    for p in sorted(Path(directory).iterdir()):
        if not p.is_file():
            continue
        if p.name.endswith(PARTIAL_SUFFIX) or (p.suffix == ".rrd" and not is_complete(p)):
            p.unlink(missing_ok=True)
            removed.append(p.name)
    if removed:
        log.warning("removed %d incomplete recording(s) left by an interrupted run: %s", len(removed),
                    ", ".join(removed[:20]) + (" ..." if len(removed) > 20 else ""))
    else:
        log.info("recordings directory %s: no incomplete files", directory)
    return removed


class RetentionPolicy:
    """Keeps the directory's ``*.rrd`` within the limits; :meth:`make_room` runs before each file is
    written, for its exact size, under the directory's :class:`DirectoryTurn`, so that the directory (the
    file being written included) never holds more than its limits, whatever the number of processes
    writing to it."""

    def __init__(self, directory: Path, limits: Retention):
        self.directory = Path(directory)
        self.limits = limits
        self._lock = threading.Lock()

    def make_room(self, incoming_bytes: int = 0) -> list[str]:
        """Remove the oldest files until one more of ``incoming_bytes`` fits every limit -> names removed."""
        lim = self.limits
        with self._lock:
            files = []
            for p in self.directory.glob("*.rrd"):
                try:
                    st = p.stat()
                except FileNotFoundError:  # removed meanwhile (another server sharing the directory)
                    continue
                files.append((st.st_mtime, st.st_size, p))
            files.sort()
            total = sum(size for _, size, _ in files)
            now = time.time()
            removed = []
            for mtime, size, p in files:
                too_old = lim.max_age_s > 0 and now - mtime > lim.max_age_s
                too_many = lim.max_files > 0 and len(files) - len(removed) + 1 > lim.max_files
                too_big = lim.max_bytes > 0 and total + incoming_bytes > lim.max_bytes
                if not (too_old or too_many or too_big):
                    break  # oldest first: every later file is younger, and the counts now fit
                p.unlink(missing_ok=True)
                total -= size
                removed.append(p.name)
            if removed:
                log.info("retention removed %d recording(s), oldest first: %s", len(removed), ", ".join(removed[:5]))
            return removed
