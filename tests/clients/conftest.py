"""Fixtures of the client tests, on top of tests/conftest.py's ``artifacts`` and ``server``."""

from __future__ import annotations

import pytest

from clients.client import NudgeClient


@pytest.fixture(scope="session")
def target(server) -> str:
    """Address of the session's real server process."""
    return server.address


@pytest.fixture(scope="session")
def client(target):
    with NudgeClient(target, timeout=30.0) as c:
        yield c
