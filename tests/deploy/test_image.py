"""``bash deploy/image.sh smoke`` end to end: the serving image started with the models copied from the model
image (as the init container does) into a volume mounted read-only, SERVING, Info with the shipped model
versions, a verified recorded Adjust, its recording fetched, the container stopped cleanly.

It needs podman (or a docker daemon). Building the images from nothing takes minutes (Debian bases, the
serving dependencies), so by default it runs only where the serving image was built before on this machine
(`bash deploy/image.sh build`): then the smoke's own build is layer-cached and the run takes about a minute.
NUDGE_IMAGE_TESTS=1 runs it regardless (building what is missing); NUDGE_IMAGE_TESTS=0 skips it.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
VERSION = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["version"]
IMAGE = f"localhost/nudge:{VERSION}"


def engine() -> str | None:
    if shutil.which("podman"):
        return "podman"
    if shutil.which("docker") and subprocess.run(["docker", "info"], capture_output=True, timeout=30).returncode == 0:
        return "docker"
    return None


def why_not() -> str | None:
    """None when the smoke should run here, else the reason it is skipped."""
    wanted = os.environ.get("NUDGE_IMAGE_TESTS", "")
    if wanted == "0":
        return "NUDGE_IMAGE_TESTS=0"
    found = engine()
    if found is None:
        return "no container engine (podman, or docker with a running daemon): bash deploy/image.sh smoke needs one"
    if wanted != "1" and subprocess.run([found, "image", "inspect", IMAGE], capture_output=True,
                                        timeout=60).returncode != 0:
        return (f"{IMAGE} was never built on this machine (a first build takes minutes): run "
                "`bash deploy/image.sh build` once, or set NUDGE_IMAGE_TESTS=1")
    return None


@pytest.mark.timeout(1800)
def test_the_image_serves_the_shipped_models(text_artifacts):
    reason = why_not()
    if reason:
        pytest.skip(reason)
    # the suite's tiny models are barely trained: the Adjust must be verified (a verdict), not pass
    env = {**os.environ, "ARTIFACTS": str(text_artifacts), "PYTHON": sys.executable, "ENGINE": engine(),
           "SMOKE_VERDICT": "any"}
    r = subprocess.run(["bash", "deploy/image.sh", "smoke"], cwd=REPO, env=env, capture_output=True, text=True,
                       timeout=1700)
    steps = [line for line in r.stderr.splitlines() if line.startswith(("[image]", "smoke:"))]
    said = r.stdout + "\n".join(steps) + "\n--- last of stderr:\n" + r.stderr[-2000:]
    assert r.returncode == 0, said
    for step in ("cold start: SERVING", "info: serves", "adjust: 'reach higher' verified", "fetch: ",
                 "HEALTHCHECK command: healthy", "smoke passed"):
        assert step in r.stdout + r.stderr, f"{step!r} missing from the smoke's output:\n{said}"
