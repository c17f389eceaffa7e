"""Two processes writing recordings to one directory (the workers of --workers 2) keep it within its byte
cap together: each made room for its own file only, and the directory once held 20.06 MB against 20 MB.

The directory is sampled by a third process while both write; each sample is taken under the directory's
lock (``flock`` on the directory, what a writer holds from the room it makes to its file's final name), so
that it is one consistent view: the bytes of every file there, temporary ones included, each inode once
(a file being published has two names for a moment)."""

from __future__ import annotations

import fcntl
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from nudge.domains import get_domain
from service.recording.recorder import Recorder
from tests.support.rpc import REPO
from tools.synthetic_recordings import call, random_context

WRITER = r"""
import sys
from pathlib import Path
import numpy as np
from nudge.domains import get_domain
from service.ops.retention import Retention, RetentionPolicy
from service.recording.recorder import Recorder
from tools.synthetic_recordings import call, random_context

directory, cap, n, seed = Path(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
rng = np.random.default_rng(seed)
recorder = Recorder(directory, {"reacher": random_context(np.random.default_rng(0), 8)},
                    RetentionPolicy(directory, Retention(max_bytes=cap)))
for _ in range(n):
    call(recorder, "extrapolate", get_domain("reacher"), rng, 8)
recorder.close()
"""


def _sample(directory: Path) -> int:
    fd = os.open(directory, os.O_RDONLY | os.O_DIRECTORY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        sizes = {}
        for entry in os.scandir(directory):
            try:
                st = entry.stat(follow_symlinks=False)
            except FileNotFoundError:
                continue
            sizes[st.st_ino] = st.st_size
        return sum(sizes.values())
    finally:
        os.close(fd)


def test_two_writers_keep_the_directory_within_its_cap(tmp_path):
    probe = tmp_path / "probe"
    size = call(Recorder(probe, {"reacher": random_context(np.random.default_rng(0), 8)}), "extrapolate",
                get_domain("reacher"), np.random.default_rng(1), 8).stat().st_size
    directory = tmp_path / "shared"
    directory.mkdir()
    cap = int(3.5 * size)
    writers = [subprocess.Popen([sys.executable, "-c", WRITER, str(directory), str(cap), "25", str(seed)], cwd=REPO,
                                stderr=subprocess.PIPE, text=True) for seed in (1, 2)]
    peak, samples = 0, 0
    while any(w.poll() is None for w in writers):
        peak = max(peak, _sample(directory))
        samples += 1
        time.sleep(0.0005)
    for w in writers:
        assert w.wait(60) == 0, w.stderr.read()[-2000:]
    files = list(directory.glob("*.rrd"))
    assert samples > 20 and 2 <= len(files) <= 3
    assert peak <= cap, f"the directory held {peak} bytes against a cap of {cap} (one file: ~{size})"
