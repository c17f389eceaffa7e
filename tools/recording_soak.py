"""Soak test of the recordings: threads and memory before and after writing many `.rrd` files.

    python -m tools.recording_soak                 # 500 recordings through service.recording.recorder.Recorder
    python -m tools.recording_soak --naive -n 200  # the same scene, a RecordingStream + rr.save per file

Inputs are synthetic (random trajectories of each domain's layout, a random EmbeddingContext), cycling
through Adjust, Describe and Extrapolate on both domains. Prints OS threads (/proc/self/status, rerun's
threads are native), Python threads and RSS at start, after one warm-up round (each (domain, kind)
once: the Recorder's blueprint streams exist from then on) and after N more files, plus the median
wall time of one recording per kind.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import tempfile
import threading
import time
import uuid
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from nudge.domains import DOMAINS
from service.recording.recorder import Recorder
from service.recording.blueprint import KINDS
from service.recording.streams import os_threads, release_orphans, rss_kib
from tools.synthetic_recordings import call, random_context


@dataclass
class SoakConfig:
    # files to write after the warm-up round
    recordings: int = 500
    # D of the random EmbeddingContext
    embedding_dim: int = 32
    # write each file with a fresh RecordingStream and rr's own save(default_blueprint=...) instead
    naive: bool = False
    # where files go; empty: a temporary directory, removed afterwards
    directory: str = ""

    def __post_init__(self):
        if self.recordings < 1:
            raise ValueError(f"recordings is {self.recordings}; expected >= 1")
        if self.embedding_dim < 1:
            raise ValueError(f"embedding_dim is {self.embedding_dim}; expected >= 1")


class NaiveRecorder:
    """The per-call pattern that leaks: a new RecordingStream, rr's save(default_blueprint=...), disconnect,
    del. Writes the same scene through Recorder's drawing code by swapping in this stream factory."""

    def __init__(self, recorder: Recorder):
        import contextlib

        import rerun as rr

        from service.recording.streams import Built

        @contextlib.contextmanager
        def open_(*, application_id, blueprint, name):
            built = Built()
            with tempfile.TemporaryDirectory() as tmp:
                path = Path(tmp) / "naive.rrd"
                rec = rr.RecordingStream(application_id, recording_id=uuid.uuid4())
                rec.save(path, default_blueprint=blueprint)
                yield rec, built
                rec.flush()
                rec.disconnect()
                del rec
                built.data = path.read_bytes()

        recorder._open = open_


def status() -> str:
    return (f"os threads {os_threads():4d}  python threads {threading.active_count():3d}  "
            f"rss {rss_kib() / 1024:7.1f} MiB")


def run(cfg: SoakConfig) -> dict:
    rng = np.random.default_rng(0)
    directory = Path(cfg.directory) if cfg.directory else Path(tempfile.mkdtemp(prefix="nudge-soak-"))
    recorder = Recorder(directory, {name: random_context(rng, cfg.embedding_dim) for name in DOMAINS})
    if cfg.naive:
        NaiveRecorder(recorder)
    jobs = [(kind, d) for d in DOMAINS.values() for kind in KINDS]
    print(f"{'naive RecordingStream per file' if cfg.naive else 'service.recording.recorder.Recorder'}, files in {directory}")
    print(f"start           {status()}")
    for kind, d in jobs:
        call(recorder, kind, d, rng, cfg.embedding_dim)
    before = (os_threads(), rss_kib())
    print(f"after warm-up   {status()}")
    times: dict[str, list[float]] = {k: [] for k in KINDS}
    for i in range(cfg.recordings):
        kind, d = jobs[i % len(jobs)]
        t0 = time.perf_counter()
        call(recorder, kind, d, rng, cfg.embedding_dim)
        times[kind].append(time.perf_counter() - t0)
    after = (os_threads(), rss_kib())
    print(f"after {cfg.recordings:4d} more {status()}")
    recorder.close()
    release_orphans()
    print(f"after close     {status()}")
    for kind, t in times.items():
        if t:
            print(f"median {kind:11s} {statistics.median(t) * 1e3:7.2f} ms  (n={len(t)})")
    print(f"growth over {cfg.recordings} files: {after[0] - before[0]:+d} threads, "
          f"{(after[1] - before[1]) / 1024:+.1f} MiB rss")
    if not cfg.directory:
        shutil.rmtree(directory, ignore_errors=True)
    return {"threads": after[0] - before[0], "rss_kib": after[1] - before[1], "times": times}


def main(argv=None) -> None:
    p = argparse.ArgumentParser(prog="python -m tools.recording_soak", description=__doc__.splitlines()[0])
    p.add_argument("-n", "--recordings", type=int, default=SoakConfig.recordings)
    p.add_argument("--embedding-dim", type=int, default=SoakConfig.embedding_dim)
    p.add_argument("--naive", action="store_true", help="a RecordingStream per file, as the rerun docs suggest")
    p.add_argument("--directory", default="", help="keep the files here (default: a temporary directory)")
    a = p.parse_args(argv)
    run(SoakConfig(recordings=a.recordings, embedding_dim=a.embedding_dim, naive=a.naive, directory=a.directory))


if __name__ == "__main__":
    main()
