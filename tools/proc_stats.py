"""Another process's resident memory and thread count, from /proc (Linux): what the hardening scripts
watch in the server they start."""

from __future__ import annotations

from pathlib import Path


def _status(pid: int, key: str) -> str:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        k, _, v = line.partition(":")
        if k == key:
            return v.strip()
    raise KeyError(f"{key} is not in /proc/{pid}/status")


def rss_mb(pid: int) -> float:
    return int(_status(pid, "VmRSS").split()[0]) / 1024


def threads(pid: int) -> int:
    return int(_status(pid, "Threads"))


def dir_bytes(directory: Path) -> int:
    total = 0
    for p in Path(directory).iterdir():
        try:
            total += p.stat().st_size
        except FileNotFoundError:  # removed by retention meanwhile
            pass
    return total
