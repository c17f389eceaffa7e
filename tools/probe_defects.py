"""Probe a few defects the hardening fixed, against a real server of this tree (prints what it sees; not a test).

    python tools/probe_defects.py [--artifacts artifacts]

A tensor shaped [-51, -4], a nav2d number of 5000 digits, a 3 MB unknown word, 30 distinct 3 MB texts (the
server's RSS before and after), a domain with a newline (whether the server log then holds a forged line).
Run from an older checkout (with this file copied into its tools/) to see the 'before'.
"""

from __future__ import annotations

import sys
from pathlib import Path

if __package__ in (None, ""):  # run as a script: find the repository, and its .venv if this python lacks deps
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from clients.bootstrap import prepare
    prepare(__file__)

import argparse
import time

import grpc
import numpy as np

from clients.examples import example_trajectory
from nudge import wire
from nudge.v1 import nudge_pb2 as pb
from nudge.v1 import nudge_pb2_grpc as pb_grpc
from tools.proc_stats import rss_mb
from tools.server_process import ServerProcess


def outcome(call, request) -> str:
    try:
        call(request, timeout=30)
        return "OK"
    except grpc.RpcError as e:
        return f"{e.code().name}: {e.details()[:100]}"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="tools/probe_defects.py", description=__doc__.split("\n\n")[0])
    p.add_argument("--artifacts", type=Path, default=Path("artifacts"))
    a = p.parse_args(argv)
    with ServerProcess(a.artifacts) as s:
        channel = grpc.insecure_channel(s.target, options=[("grpc.max_send_message_length", 64 << 20)])
        nudge = pb_grpc.NudgeStub(channel)
        t = wire.to_tensor(example_trajectory("reacher").astype(np.float32))
        del t.shape[:]
        t.shape.extend([-51, -4])
        print("shape [-51, -4]         ->", outcome(nudge.Encode, pb.EncodeRequest(trajectory=t)))
        text = "move " + "9" * 5000 + " right"
        print("nav2d 5000-digit number ->", outcome(nudge.Encode, pb.EncodeRequest(domain="nav2d", feedback=text)))
        print("3 MB unknown word       ->", outcome(nudge.Encode, pb.EncodeRequest(feedback="x" * 3_000_000))[:80])
        before = rss_mb(s.proc.pid)
        for i in range(30):
            outcome(nudge.Encode, pb.EncodeRequest(feedback="move right " * 300_000 + "up" * (i + 1)))
        print(f"30 distinct 3 MB texts  -> server RSS {before:.0f} -> {rss_mb(s.proc.pid):.0f} MB")
        print("domain with a newline   ->", outcome(nudge.Encode, pb.EncodeRequest(domain="x\nFORGED line", feedback="up")))
        channel.close()
        time.sleep(0.3)
        print("forged line in the log  ->", any(line.startswith("FORGED") for line in s.output.splitlines()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
