"""Shared fixtures: tiny trained artifacts (built once per session) and real server processes.

A server runs as ``python -m service`` in its own process (:class:`tools.server_process.ServerProcess`, the
one the benchmark uses) on a free 127.0.0.1 port; it waits on the standard health service, never on
sleeps, and is stopped with SIGTERM afterwards.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from tools.server_process import ServerProcess

REPO = Path(__file__).resolve().parents[1]
START_TIMEOUT_S = 60.0
"""Generous: the suite runs on a busy 2-core machine; a healthy start takes well under a second."""


@pytest.fixture(scope="session")
def artifacts(tmp_path_factory) -> Path:
    """Tiny models of both domains, trained by the real pipeline into a temporary directory."""
    from training.pipeline import build_artifacts

    out = tmp_path_factory.mktemp("artifacts")
    build_artifacts(out, domains=("reacher", "nav2d"), preset="tiny", seed=0)
    return out


@pytest.fixture(scope="session")
def text_artifacts(artifacts, tmp_path_factory) -> Path:
    """The session's tiny models plus the sentence encoder (``artifacts/text/``), exported once (~15 s)
    from the pinned MiniLM package by the real export stage."""
    import shutil

    from training.text.export import export_text

    out = tmp_path_factory.mktemp("text_artifacts")
    for d in ("reacher", "nav2d"):
        shutil.copytree(artifacts / d, out / d)
    export_text(out)
    return out


@pytest.fixture(scope="session")
def start_server(tmp_path_factory):
    """Factory: ``start_server(artifacts, *flags)`` -> a SERVING ServerProcess, stopped at session end."""
    started: list[ServerProcess] = []

    def start(artifacts: Path, *args: str) -> ServerProcess:
        server = ServerProcess(artifacts, tmp_path_factory.mktemp("server") / "recordings", extra_args=args,
                               start_timeout=START_TIMEOUT_S)
        started.append(server)
        server.start()
        return server

    yield start
    for server in started:
        server.close()


@pytest.fixture(scope="session")
def server(artifacts, start_server) -> ServerProcess:
    """One server over the session's artifacts, shared by every test that only makes calls."""
    return start_server(artifacts)
