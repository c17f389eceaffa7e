"""The recordings directory's limits: retention (bytes, files, age; oldest removed first), free-space
checks, and the clean-up of files a crash left behind.

Recordings are written under a temporary name (``.NAME.rrd.partial``, see
:mod:`service.recording.recorder`) and renamed when complete, so a ``*.rrd`` is complete by construction;
anything else found at start (partials, and ``.rrd`` files that do not verify, written by older builds)
is removed and reported by :func:`clean_leftovers`.
"""

from __future__ import annotations

import logging
import os
import shutil
import threading
import time
from dataclasses import dataclass
from pathlib import Path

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
        raise RecordingsFull(f"the recordings disk has {free / 1e6:.0f} MB free (under {min_free / 1e6:.0f} MB); "
                             "no recording was written; retry without record, or free space on the server")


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
    published, so the directory never holds more than its limits."""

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
