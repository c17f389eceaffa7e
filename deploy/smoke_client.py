"""The caller's half of ``bash deploy/image.sh smoke``: waits for a started container to serve, then calls it
as a user would, through :class:`clients.NudgeClient`, and exits 0 only when every step worked.

    python deploy/smoke_client.py --target 127.0.0.1:PORT --models build/image/models \
        --started-at "$(date +%s.%N)" --alive "podman inspect -f {{.State.Running}} NAME"

Steps: health SERVING (the cold start, from ``--started-at``, is printed); Info serves every domain of the
model directory with the very model versions its manifests define; a verified, recorded Adjust of the
built-in reacher example ("reach higher") passes verification (``--verdict any``: gives a verdict);
FetchRecording copies its .rrd, which must be a Rerun file of the size the server stated.
"""

from __future__ import annotations

import argparse
import shlex
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

if __package__ in (None, ""):  # run as a script from anywhere: the repository's packages first
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from clients import NudgeClient, NudgeClientError
from clients.examples import example_trajectory
from nudge import manifest as mf

RRD_MAGIC = b"RRF2"
"""The first bytes of a Rerun 0.41 recording file."""


@dataclass(frozen=True)
class SmokeConfig:
    # host:port of the container's gRPC port
    target: str
    # the staged model directory the container's /models was copied from (deploy/stage_models.py)
    models: Path
    # time.time() when the container was started: the cold start is measured from it
    started_at: float
    # a shell command printing "true" while the container runs: a crashed server fails at once, not on timeout
    alive: str | None = None
    # seconds the container may take to serve
    start_timeout: float = 120.0
    # "passed": the Adjust's verification must pass (real models); "any": it must have run and given a
    # verdict (the test suite's tiny models are not trained well enough to pass it)
    verdict: str = "passed"

    def __post_init__(self):
        if not (self.models / "reacher" / mf.MANIFEST).is_file():
            raise ValueError(f"--models {self.models} holds no reacher/{mf.MANIFEST}; expected a staged model directory")
        if self.verdict not in ("passed", "any"):
            raise ValueError(f"--verdict must be passed or any, got {self.verdict!r}")
        if not self.start_timeout > 0:
            raise ValueError(f"--start-timeout must be > 0 seconds, got {self.start_timeout}")


class SmokeFailure(Exception):
    """One step did not do what it must."""


def running(config: SmokeConfig) -> bool:
    if not config.alive:
        return True
    out = subprocess.run(shlex.split(config.alive), capture_output=True, text=True, timeout=30)
    return out.stdout.strip() == "true"


def wait_serving(client: NudgeClient, config: SmokeConfig) -> float:
    """Seconds from the container's start to health SERVING."""
    deadline = config.started_at + config.start_timeout
    while time.time() < deadline:
        try:
            if client.health() == "SERVING":
                return time.time() - config.started_at
        except NudgeClientError:
            pass
        if not running(config):
            raise SmokeFailure("the container exited before it served (its log follows)")
        time.sleep(0.1)
    raise SmokeFailure(f"no SERVING within {config.start_timeout:.0f} s of the start")


def check_info(client: NudgeClient, models: Path) -> None:
    served = {d.name: d.model_version for d in client.info().domains}
    shipped = {d.name: mf.load(d).model_version for d in sorted(models.iterdir()) if (d / mf.MANIFEST).is_file()}
    if served != shipped:
        raise SmokeFailure(f"Info serves {served}; the model image holds {shipped}")
    print(f"info: serves {', '.join(f'{k} {v}' for k, v in served.items())} (the model image's versions)")


def check_adjust(client: NudgeClient, verdict: str) -> str:
    r = client.adjust(example_trajectory("reacher"), "reach higher", domain="reacher", verify=True, record=True)
    if r.verification is None or not r.verification.summary:
        raise SmokeFailure("Adjust 'reach higher' asked to verify came back without a verification")
    if verdict == "passed" and not r.verification.passed:
        raise SmokeFailure(f"Adjust 'reach higher' did not pass verification: {r.verification.summary}")
    if not r.recording:
        raise SmokeFailure("Adjust asked to record named no recording")
    print(f"adjust: 'reach higher' verified: {r.verification.summary}")
    return r.recording


def check_fetch(client: NudgeClient, name: str) -> None:
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "adjust.rrd"
        size = client.fetch_recording(name, path)
        head = path.read_bytes()[: len(RRD_MAGIC)]
        if size <= 0 or path.stat().st_size != size or head != RRD_MAGIC:
            raise SmokeFailure(f"FetchRecording {name}: {size} bytes stated, {path.stat().st_size} came, "
                               f"starting {head!r} (a Rerun file starts {RRD_MAGIC!r})")
    print(f"fetch: {name}, {size} bytes")


def smoke(config: SmokeConfig) -> None:
    with NudgeClient(config.target, timeout=30.0, retries=0) as client:
        cold = wait_serving(client, config)
        print(f"cold start: SERVING {cold:.1f} s after the container was started")
        check_info(client, config.models)
        check_fetch(client, check_adjust(client, config.verdict))


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--target", required=True)
    p.add_argument("--models", type=Path, required=True)
    p.add_argument("--started-at", type=float, required=True)
    p.add_argument("--alive")
    p.add_argument("--start-timeout", type=float, default=120.0)
    p.add_argument("--verdict", default="passed", help="passed (default) or any")
    a = p.parse_args(argv)
    try:
        smoke(SmokeConfig(a.target, a.models, a.started_at, a.alive, a.start_timeout, a.verdict))
    except ValueError as e:
        p.error(str(e))
    except (SmokeFailure, NudgeClientError) as e:
        print(f"smoke: FAILED: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
