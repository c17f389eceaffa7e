"""Fuzz every RPC of a real server process with structured and byte-level mutations (prints figures).

    python tools/fuzz.py                          # artifacts/, 10000 requests, 4 in flight
    python tools/fuzz.py --requests 300 --json    # the bounded run the test suite makes

Starts ``python -m service`` on a free loopback port (a temporary recordings directory capped at 20 MB),
then sends ``--requests`` requests over Info, Encode, Adjust, Describe, Extrapolate, Echo, FetchRecording
(names of a file planted in the recordings directory, and hostile ones: too long, outside it, NUL, ...),
health Check and Watch (its first update read, then the stream cancelled) and server reflection:

* structured: requests with one field (half of them) or any number of fields replaced by hostile values (negative, zero, huge and too many
  dimensions; wrong dtypes; data of the wrong length; NaN/inf; long, unicode and digit-laden feedback; long
  and odd domains; NaN/huge/too many lambdas and counts; unknown enum values; verify and record flags);
* byte-level: a valid request's bytes flipped, cut, spliced or padded, sent as they are.

It reports the count of answers by status code, the server's RSS at start, after a warm-up of
``--warmup`` fuzzed requests (another seed) and at the end, and whether the server still serves. Targets:
0 INTERNAL, 0 UNKNOWN, no traceback in the server's log, no crash, RSS growth <= 50 MB. Exit 1 when one
is missed.
"""

from __future__ import annotations

import sys
from pathlib import Path

if __package__ in (None, ""):  # run as a script: find the repository, and its .venv if this python lacks deps
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from clients.bootstrap import prepare
    prepare(__file__)

import argparse
import json
import random
import tempfile
import threading
from collections import Counter
from dataclasses import dataclass

import grpc
import numpy as np
from grpc_health.v1 import health_pb2
from grpc_reflection.v1alpha import reflection_pb2

from clients.examples import example_trajectory
from nudge import wire
from nudge.v1 import nudge_pb2 as pb
from tools.proc_stats import rss_mb
from tools.server_process import ServerProcess

METHODS = {
    # name: (full method, request class, response class)
    "Info": ("/nudge.v1.Nudge/Info", pb.InfoRequest, pb.InfoResponse),
    "Encode": ("/nudge.v1.Nudge/Encode", pb.EncodeRequest, pb.EncodeResponse),
    "Adjust": ("/nudge.v1.Nudge/Adjust", pb.AdjustRequest, pb.AdjustResponse),
    "Describe": ("/nudge.v1.Nudge/Describe", pb.DescribeRequest, pb.DescribeResponse),
    "Extrapolate": ("/nudge.v1.Nudge/Extrapolate", pb.ExtrapolateRequest, pb.ExtrapolateResponse),
    "Echo": ("/nudge.v1.Nudge/Echo", pb.EchoRequest, pb.EchoResponse),
    "FetchRecording": ("/nudge.v1.Nudge/FetchRecording", pb.FetchRecordingRequest, pb.RecordingPiece),
    "Check": ("/grpc.health.v1.Health/Check", health_pb2.HealthCheckRequest, health_pb2.HealthCheckResponse),
    "Watch": ("/grpc.health.v1.Health/Watch", health_pb2.HealthCheckRequest, health_pb2.HealthCheckResponse),
    "Reflection": ("/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo",
                   reflection_pb2.ServerReflectionRequest, reflection_pb2.ServerReflectionResponse),
}
STREAMING = {"FetchRecording"}
"""Server-streaming methods: every piece is read before the answer counts."""
OPEN_ENDED = {"Watch"}
"""Server-streaming methods that never end by themselves: the first piece is read, then the call cancelled."""
BIDI = {"Reflection"}
"""Bidirectional methods: the one request sent, every answer read."""
PLANTED = "fuzz-planted.rrd"
"""A file put in the recordings directory once the server serves (3 MiB: several pieces), so that some
FetchRecording names find a file; the server hands out any .rrd of its directory."""
PLANTED_BYTES = 3 << 20
TARGET_RSS_GROWTH_MB = 50.0
MIN_WARMUP_FOR_RSS = 200
"""Below this many warm-up requests the RSS growth is not judged: it then measures the first large
messages' allocator growth (tens of MB, once), not a leak."""
WORDS = ["move", "reach", "higher", "left", "right", "up", "down", "stay", "a", "bit", "3", "30", "31", "zero",
         "twenty", "and", "then", "xyzzy", "٣", "²", "9" * 5, "9" * 5000, "\n", "\x00", "🙂", "Ｒight"]


@dataclass
class FuzzConfig:
    # the exported models the server loads
    artifacts: Path = Path("artifacts")
    # requests sent in all
    requests: int = 10000
    # requests outstanding at once
    in_flight: int = 4
    # random seed: the same seed sends the same requests
    seed: int = 0
    # share of requests mutated at the byte level (the rest structurally)
    byte_share: float = 0.3
    # print one JSON object instead of lines
    json: bool = False
    # share of Adjust/Describe/Extrapolate requests that ask for a recording
    record_share: float = 0.05
    # fuzzed requests (another seed) sent before the RSS baseline is read: the first calls of each path
    # fill caches, thread stacks and allocator arenas once; growth after them is what would grow for ever
    warmup: int = 1000
    # extra flags for `python -m service`
    server_args: tuple[str, ...] = ()


class Mutator:
    def __init__(self, rng: random.Random, record_share: float = 0.05):
        self.rng = rng
        self.record_share = record_share
        self.trajectories = {d: example_trajectory(d).astype(np.float32) for d in ("reacher", "nav2d")}

    def pick(self, *options):
        return self.rng.choice(options)

    def domain(self) -> str:
        return self.pick("", "reacher", "nav2d", "nav2d", "foo", "x\nFORGED", "r" * self.rng.randint(60, 70000),
                         "REACHER", "reacher\x00")

    def text(self) -> str:
        r = self.rng.random()
        if r < 0.1:
            return "".join(chr(self.rng.randint(0, 0x10FFFF)) for _ in range(self.rng.randint(0, 40))
                           ).encode("utf-8", "surrogatepass").decode("utf-8", "replace")
        if r < 0.15:
            return "x" * self.rng.choice([255, 256, 257, 5000, 400_000])
        return " ".join(self.rng.choice(WORDS) for _ in range(self.rng.randint(0, 6)))

    def tensor(self, domain: str) -> pb.Tensor:
        x = self.trajectories.get(domain, self.trajectories["reacher"]).copy()
        r = self.rng.random()
        if r < 0.1:
            x[self.rng.randrange(x.shape[0]), self.rng.randrange(x.shape[1])] = self.pick(np.nan, np.inf, -np.inf, 1e30)
        t = wire.to_tensor(x, values=self.rng.random() < 0.3)
        r = self.rng.random()
        if r < 0.5:
            return t
        n = x.size
        shapes = [[-51, -4], [-4, -51], [-n, -1], [n], [0, 4], [2**62, 2**62], [-1] * 9, [1] * 9, [51, 4, 1],
                  [2**31, 2], [-(2**63), -1], list(x.shape)[::-1], []]
        if r < 0.75:
            del t.shape[:]
            t.shape.extend(self.rng.choice(shapes))
        elif r < 0.85:
            t.dtype = self.rng.choice([0, 2, 7, -1, 2**31 - 1])
        elif r < 0.95 and t.data:
            t.data = t.data[: self.rng.randrange(len(t.data))] if self.rng.random() < 0.5 else t.data + b"\0" * 4
        else:
            t.values.extend([1.0, float("nan")])
        return t

    def lambdas(self, req) -> None:
        if self.rng.random() < 0.4:  # a valid list: the call goes on to the feedback and the decoder
            req.lambdas.extend([0.0, 1.0, 2.0])
            return
        if self.rng.random() < 0.5:
            req.lambdas.extend(self.rng.choice([[0.0, 1.0], [float("nan")], [1e308], [1.0] * 65, [-10.0, 10.0], []]))
        if self.rng.random() < 0.5:
            req.range.CopyFrom(pb.LambdaRange(start=self.pick(0.0, float("nan"), -1e9), stop=self.pick(2.0, float("inf")),
                                              count=self.pick(0, 1, 3, 64, 65, -1, 2**31 - 1)))

    def valid(self, name: str):
        """A request that succeeds (when its flags do), with verify/record as random as in :meth:`hostile`."""
        d = self.pick("", "reacher", "nav2d")
        x = wire.to_tensor(self.trajectories.get(d, self.trajectories["reacher"]), values=self.rng.random() < 0.3)
        text = self.pick("move 2 right", "up", "stay", "go 3 down and 1 left") if d == "nav2d" else \
            self.pick("reach higher", "move left", "go lower and right", "stay")
        flags = dict(verify=self.rng.random() < 0.2, record=self.rng.random() < self.record_share)
        if name == "Encode":
            return pb.EncodeRequest(domain=d, feedback=text) if self.rng.random() < 0.5 else \
                pb.EncodeRequest(domain=d, trajectory=x)
        if name == "Adjust":
            return pb.AdjustRequest(domain=d, trajectory=x, feedback=text, decoding=self.pick(0, 1, 2), **flags)
        if name == "Describe":
            return pb.DescribeRequest(domain=d, before=x, after=x, record=flags["record"])
        if name == "Extrapolate":
            return pb.ExtrapolateRequest(domain=d, trajectory=x, feedback=text, lambdas=[0.0, 1.0, 2.0],
                                         decoding=self.pick(0, 1, 2), **flags)
        return self.hostile(name)

    def one_field(self, name: str):
        """A valid request with exactly one field made hostile: reaches deeper than :meth:`hostile`."""
        req = self.valid(name)
        fields = [f.name for f in req.DESCRIPTOR.fields]
        if not fields:
            return req
        field = self.rng.choice(fields)
        domain = getattr(req, "domain", "reacher")
        if field == "domain":
            req.domain = self.domain()
        elif field in ("trajectory", "before", "after"):
            getattr(req, field).CopyFrom(self.tensor(domain))
        elif field == "feedback" and isinstance(getattr(req, "feedback"), str):
            req.feedback = self.text()
        elif field == "decoding":
            req.decoding = self.pick(3, -5, 2**31 - 1)
        elif field in ("lambdas", "range"):
            del req.lambdas[:]
            self.lambdas(req)
        elif field in ("verify", "record"):
            setattr(req, field, True)
        return req

    def request(self, name: str):
        """Half the requests break one field of a valid request, half break any number of fields."""
        return self.one_field(name) if self.rng.random() < 0.5 else self.hostile(name)

    def hostile(self, name: str):
        d = self.domain() if self.rng.random() < 0.3 else self.pick("", "reacher", "nav2d")
        flags = dict(verify=self.rng.random() < 0.2, record=self.rng.random() < self.record_share)
        decoding = self.pick(0, 1, 2, 3, -5, 2**31 - 1)
        if name == "Encode":
            return pb.EncodeRequest(domain=d, feedback=self.text()) if self.rng.random() < 0.5 else \
                pb.EncodeRequest(domain=d, trajectory=self.tensor(d))
        if name == "Adjust":
            return pb.AdjustRequest(domain=d, trajectory=self.tensor(d), feedback=self.text(), decoding=decoding, **flags)
        if name == "Describe":
            return pb.DescribeRequest(domain=d, before=self.tensor(d), after=self.tensor(d), record=flags["record"])
        if name == "Extrapolate":
            req = pb.ExtrapolateRequest(domain=d, trajectory=self.tensor(d), feedback=self.text(), decoding=decoding,
                                        **flags)
            self.lambdas(req)
            return req
        if name == "Echo":
            return pb.EchoRequest(payload=self.rng.randbytes(self.rng.choice([0, 10, 100_000])))
        if name in ("Check", "Watch"):
            return health_pb2.HealthCheckRequest(service=self.pick("", "nudge.v1.Nudge", "foo", "\n"))
        if name == "Reflection":
            return self.pick(reflection_pb2.ServerReflectionRequest(list_services=""),
                             reflection_pb2.ServerReflectionRequest(file_containing_symbol=self.pick(
                                 "nudge.v1.Nudge", "nudge.v1.AdjustRequest", "no.such.Symbol", self.text())),
                             reflection_pb2.ServerReflectionRequest(file_by_filename=self.pick(
                                 "nudge/v1/nudge.proto", "../etc/passwd", self.text())))
        if name == "FetchRecording":
            return pb.FetchRecordingRequest(name=self.recording_name())
        return pb.InfoRequest()

    def recording_name(self) -> str:
        """A FetchRecording name: the planted file (several ways of naming it), or one that must be refused."""
        return self.pick(PLANTED, PLANTED, f"./{PLANTED}", f"sub/../{PLANTED}", "", ".", "..", "/", "/etc/passwd",
                         "../../etc/passwd", "a" * 300 + ".rrd", "a" * self.rng.choice([255, 256, 4096, 70000]),
                         "x.rrd", f".{PLANTED}.partial", "x\x00.rrd", "\n.rrd", "🙂.rrd", "a/" * 2000 + "b.rrd",
                         "%2e%2e/x.rrd", self.text() + ".rrd")

    def bytes_of(self, message) -> bytes:
        raw = bytearray(message.SerializeToString())
        for _ in range(self.rng.randint(1, 4)):
            op = self.rng.random()
            if op < 0.4 and raw:
                raw[self.rng.randrange(len(raw))] ^= 1 << self.rng.randrange(8)
            elif op < 0.6 and raw:
                del raw[self.rng.randrange(len(raw)):]
            elif op < 0.8:
                at = self.rng.randrange(len(raw) + 1)
                raw[at:at] = self.rng.randbytes(self.rng.randint(1, 16))
            else:
                raw += bytes([self.rng.randrange(256) for _ in range(self.rng.randint(1, 8))])
        return bytes(raw)


def run(cfg: FuzzConfig) -> dict:
    rng = random.Random(cfg.seed)
    mutator = Mutator(rng, cfg.record_share)
    names = list(METHODS)
    def make_jobs(n, r, m):
        out = []
        for _ in range(n):
            name = r.choice(names)
            message = m.request(name)
            out.append((name, m.bytes_of(message) if r.random() < cfg.byte_share else message.SerializeToString()))
        return out

    jobs = make_jobs(cfg.requests, rng, mutator)
    warm_rng = random.Random(cfg.seed + 10_000)
    warm_jobs = make_jobs(cfg.warmup, warm_rng, Mutator(warm_rng, cfg.record_share))
    codes: Counter = Counter()
    by_method: dict[str, Counter] = {n: Counter() for n in names}
    with tempfile.TemporaryDirectory(prefix="nudge-fuzz-") as rec:
        with ServerProcess(cfg.artifacts, rec, extra_args=("--recordings-max-bytes", str(20 << 20),
                                                           "--no-call-log", *cfg.server_args)) as server:
            channel = grpc.insecure_channel(server.target, options=[("grpc.max_send_message_length", 64 << 20),
                                                                    ("grpc.max_receive_message_length", 64 << 20)])
            # bytes in, bytes out; a stream's pieces are read to the end
            calls = {n: (channel.unary_stream(m) if n in STREAMING | OPEN_ENDED else
                         channel.stream_stream(m) if n in BIDI else channel.unary_unary(m))
                     for n, (m, _, _) in METHODS.items()}
            lock = threading.Lock()
            rss_start = rss_mb(server.proc.pid)
            (Path(rec) / PLANTED).write_bytes(np.random.default_rng(cfg.seed).bytes(PLANTED_BYTES))

            def send(batch, counts: Counter, per_method: dict | None):
                it = iter(batch)
                threads = [threading.Thread(target=worker, args=(it, counts, per_method)) for _ in range(cfg.in_flight)]
                for t in threads:
                    t.start()
                for t in threads:
                    t.join()

            def worker(it, counts, per_method):
                while True:
                    with lock:
                        job = next(it, None)
                    if job is None:
                        return
                    name, raw = job
                    try:
                        answer = calls[name](iter([raw]) if name in BIDI else raw, timeout=30)
                        if name in OPEN_ENDED:
                            next(answer)  # the current status; the stream would then wait for the next change
                            answer.cancel()
                        elif name in STREAMING | BIDI:
                            for _ in answer:
                                pass
                        code = "OK"
                    except grpc.RpcError as e:
                        code = e.code().name
                    with lock:
                        counts[code] += 1
                        if per_method is not None:
                            per_method[name][code] += 1

            warm_codes: Counter = Counter()
            send(warm_jobs, warm_codes, None)
            rss0 = rss_mb(server.proc.pid)
            send(jobs, codes, by_method)
            rss1 = rss_mb(server.proc.pid)
            alive = server.proc.poll() is None and server.health() == "SERVING"
            log = server.output.splitlines()
            internal_lines = sum("internal error" in line for line in log)
            tracebacks = sum(line.startswith("Traceback") for line in log)
            channel.close()
    codes_all = codes + warm_codes
    out = {"requests": cfg.requests, "warmup": cfg.warmup, "codes": dict(codes.most_common()),
           "warmup_codes": dict(warm_codes.most_common()), "rss_start_mb": round(rss_start, 1),
           "by_method": {n: dict(c.most_common()) for n, c in by_method.items()},
           "rss_before_mb": round(rss0, 1), "rss_after_mb": round(rss1, 1), "rss_growth_mb": round(rss1 - rss0, 1),
           "server_alive": alive, "internal_errors_logged": internal_lines, "tracebacks_logged": tracebacks}
    out["rss_judged"] = cfg.warmup >= MIN_WARMUP_FOR_RSS
    out["ok"] = (codes_all["INTERNAL"] == 0 and codes_all["UNKNOWN"] == 0 and alive and tracebacks == 0
                 and (not out["rss_judged"] or out["rss_growth_mb"] <= TARGET_RSS_GROWTH_MB))
    return out


def parse_args(argv=None) -> FuzzConfig:
    d = FuzzConfig()
    p = argparse.ArgumentParser(prog="tools/fuzz.py", description=__doc__.split("\n\n")[0])
    p.add_argument("--artifacts", type=Path, default=d.artifacts)
    p.add_argument("--requests", type=int, default=d.requests)
    p.add_argument("--in-flight", type=int, default=d.in_flight)
    p.add_argument("--seed", type=int, default=d.seed)
    p.add_argument("--byte-share", type=float, default=d.byte_share)
    p.add_argument("--json", action="store_true")
    p.add_argument("--record-share", type=float, default=d.record_share)
    p.add_argument("--warmup", type=int, default=d.warmup, help=f"requests before the RSS baseline (default {d.warmup})")
    p.add_argument("--server-arg", action="append", default=[], dest="server_args",
                   help="extra flag for python -m service (repeat)")
    a = p.parse_args(argv)
    if not (a.artifacts / "reacher" / "manifest.json").is_file():
        p.error(f"artifacts is {str(a.artifacts)!r}, which has no reacher/manifest.json; train first")
    if a.requests < 1 or a.in_flight < 1 or not 0 <= a.byte_share <= 1:
        p.error("--requests and --in-flight must be >= 1, --byte-share in 0..1")
    return FuzzConfig(a.artifacts, a.requests, a.in_flight, a.seed, a.byte_share, a.json, a.record_share, a.warmup,
                      tuple(a.server_args))


def main(argv=None) -> int:
    cfg = parse_args(argv)
    out = run(cfg)
    if cfg.json:
        print(json.dumps(out))
    else:
        print(f"requests          {out['requests']} ({cfg.in_flight} in flight, seed {cfg.seed})")
        print("codes             " + ", ".join(f"{k} {v}" for k, v in out["codes"].items()))
        for name, c in out["by_method"].items():
            print(f"  {name:<15} " + ", ".join(f"{k} {v}" for k, v in c.items()))
        print(f"warm-up           {out['warmup']} requests: " + ", ".join(f"{k} {v}" for k, v in out["warmup_codes"].items()))
        print(f"server RSS        {out['rss_start_mb']} at start, {out['rss_before_mb']} after the warm-up -> "
              f"{out['rss_after_mb']} MB (growth {out['rss_growth_mb']} MB; target <= {TARGET_RSS_GROWTH_MB:g}"
              + ("" if out["rss_judged"] else f", not judged: warm-up under {MIN_WARMUP_FOR_RSS}") + ")")
        print(f"server alive      {out['server_alive']}; internal errors logged {out['internal_errors_logged']}; "
              f"tracebacks logged {out['tracebacks_logged']}")
        print("PASS" if out["ok"] else "FAIL")
    return 0 if out["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
