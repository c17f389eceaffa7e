"""The server fixes glibc's mmap and trim thresholds at start (service/ops/memory.py says why and what it measured)."""

import platform

import pytest

from service.ops.memory import fix_malloc_thresholds


@pytest.mark.skipif(platform.libc_ver()[0] != "glibc", reason="mallopt is glibc's")
def test_glibc_accepts_the_fixed_threshold():
    assert fix_malloc_thresholds() is True
