"""Keep memory from large requests returnable to the system (glibc only; elsewhere nothing is done).

glibc serves an allocation above its mmap threshold (128 KiB) with its own mapping, returned on free, but
raises the threshold to the size of each such block freed (up to 32 MiB): after one large request, the
next ones come from the heap, whose freed pieces are seldom given back. Measured with 30 distinct 3 MB
feedback texts (each refused at once): server RSS +70 MB with the moving threshold, +22 MB with it fixed.
"""

from __future__ import annotations

import ctypes
import ctypes.util

M_MMAP_THRESHOLD = -3
"""mallopt's parameter number (glibc malloc.h); setting it turns the moving threshold off."""
MMAP_THRESHOLD_BYTES = 128 * 1024


def fix_mmap_threshold(nbytes: int = MMAP_THRESHOLD_BYTES) -> bool:
    """-> whether glibc accepted the fixed threshold."""
    name = ctypes.util.find_library("c")
    if name is None:
        return False
    try:
        libc = ctypes.CDLL(name)
        return bool(libc.mallopt(M_MMAP_THRESHOLD, nbytes))
    except (OSError, AttributeError):  # not glibc
        return False
