"""Handing a recording's bytes to a caller who is not on the server (the FetchRecording call).

A caller names a recording as a response gave it; :func:`resolve` admits only ``.rrd`` files inside the
recordings directory, after following ``..`` and symbolic links, so no name reaches any other file.
:func:`pieces` then reads the file in bounded pieces: no whole file is held in memory, and no message is
larger than the server's message limit.
"""

from __future__ import annotations

from pathlib import Path
from typing import Iterator

from nudge.errors import InvalidInput, NotFound, TooLarge

MAX_BYTES = 256 * 1024 * 1024
"""The largest recording handed out; a training run's recording is well under 1 MiB, a call's under 1 MiB."""
MAX_NAME_BYTES = 255
"""Longest name accepted (UTF-8 bytes): a file name's limit on Linux (NAME_MAX); the server's names are ~50."""
PIECE_BYTES = 1024 * 1024
"""Bytes per streamed piece, at most (and at most half the server's message limit)."""


def resolve(root: Path, name: str) -> Path:
    """The file ``name`` stands for, which must be a ``.rrd`` file inside ``root``."""
    if not name:
        raise InvalidInput("name is empty; expected the `recording` of a response, e.g. "
                           "adjust-reacher-20261212T231501-000042.rrd")
    if "\x00" in name or len(name.encode()) > MAX_NAME_BYTES:
        raise InvalidInput(f"name {shown(name)} is not a recording's name (a NUL, or longer than "
                           f"{MAX_NAME_BYTES} bytes); expected the `recording` of a response")
    root = Path(root).resolve()
    given = Path(name)
    try:
        path = (given if given.is_absolute() else root / given).resolve()
        inside = root in path.parents
        if inside and path.suffix == ".rrd" and path.is_file():
            return path
    except OSError as e:  # a name the file system cannot take (too long a part, a loop of links)
        raise InvalidInput(f"name {shown(name)} is not a recording's name ({e.strerror}); expected the "
                           "`recording` of a response") from None
    if not inside:
        raise InvalidInput(f"recording {shown(name)} is outside the server's recordings directory; expected a "
                           "file name a response gave")
    if path.suffix != ".rrd":
        raise InvalidInput(f"recording {shown(name)} is not a .rrd file")
    raise NotFound(f"no recording {shown(str(path.relative_to(root)))} on this server (it may have been removed)")


def shown(name: str) -> str:
    """A client's name as messages and logs show it: quoted, and cut to its first 80 characters."""
    return repr(name) if len(name) <= 80 else f"{name[:80]!r}... ({len(name)} characters)"


def pieces(path: Path, max_bytes: int = MAX_BYTES, piece_bytes: int = PIECE_BYTES
           ) -> tuple[int, Iterator[tuple[int, bytes]]]:
    """(size, iterator of (offset, data)) for ``path``; the size is checked before anything is read."""
    size = path.stat().st_size
    if size == 0:  # reserved by a call that is still writing it
        raise NotFound(f"recording {path.name} is still being written; ask again when its call has answered")
    if size > max_bytes:
        raise TooLarge(f"recording {path.name} holds {size} bytes; this server hands out at most {max_bytes}")

    def read() -> Iterator[tuple[int, bytes]]:
        with path.open("rb") as f:
            offset = 0
            while offset < size:
                data = f.read(min(piece_bytes, size - offset))
                if not data:  # truncated while being read: end with what there was
                    return
                yield offset, data
                offset += len(data)

    return size, read()
