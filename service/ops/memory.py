"""Keep memory from large requests returnable to the system without paying for it on every batch (glibc
only; elsewhere nothing is done), and keep Python's garbage collector off what the start loaded.

glibc serves an allocation above its mmap threshold (128 KiB at start) with its own mapping, returned on
free, but raises the threshold to the size of each such block freed (up to 32 MiB): after one large
request, the next ones come from the heap, whose freed pieces are seldom given back. Measured with 30
distinct 3 MB feedback texts (each refused at once): server RSS +70 MB with the moving threshold, +22 MB
with it fixed.

Fixed at 128 KiB, though, every batch's larger arrays (a batch of 64's distances to the 4000 training points
is 1 MB) were mapped and unmapped, page by page, on each call: an Adjust of 64 trajectories took 2.10 ms in
process against 1.60 ms at 2 MiB and 1.55 ms with glibc's moving threshold (``OMP_NUM_THREADS=1 taskset -c 0
python -m tools.profile_stages --calls 5000 --mmap-threshold N`` for N = 131072, 2097152, 0). Fixed at :data:`MMAP_THRESHOLD_BYTES`
with the trim threshold at twice that (glibc's own ratio), batches stay on the heap and request-sized
blocks (megabytes) are still mapped and returned.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import gc

M_TRIM_THRESHOLD = -1
M_MMAP_THRESHOLD = -3
"""mallopt's parameter numbers (glibc malloc.h); setting them turns the moving thresholds off."""
MMAP_THRESHOLD_BYTES = 2 << 20
"""Allocations above this get their own mapping, returned to the system on free."""


def fix_malloc_thresholds(nbytes: int = MMAP_THRESHOLD_BYTES) -> bool:
    """Fix the mmap threshold at ``nbytes`` and the trim threshold at twice that; -> whether glibc took both."""
    name = ctypes.util.find_library("c")
    if name is None:
        return False
    try:
        libc = ctypes.CDLL(name)
        return bool(libc.mallopt(M_MMAP_THRESHOLD, nbytes)) and bool(libc.mallopt(M_TRIM_THRESHOLD, 2 * nbytes))
    except (OSError, AttributeError):  # not glibc
        return False


def freeze_startup_objects() -> int:
    """Move every object alive now (modules, models, protobuf descriptors, the vocabulary: ~58000 tracked
    objects once loaded) out of the collector's reach; -> how many. Called once the server is loaded.

    Every call allocates (grpc.aio's tasks and futures, messages, arrays), so the collector runs often, and
    each of its full passes walked the whole start-up heap: under 3000 Adjusts at 8 in flight one full pass
    took 147 ms and the gen-1 passes 25 ms more, about 60 µs per call and a 147 ms stall of every call in
    flight (gc.callbacks timing in the server, ad hoc). Frozen, the passes see only what calls allocated."""
    gc.collect()
    gc.freeze()
    return gc.get_freeze_count()
