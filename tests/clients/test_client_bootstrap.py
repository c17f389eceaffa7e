"""clients/bootstrap.prepare: re-exec under <repo>/.venv when this python lacks the client's packages."""

from __future__ import annotations

import sys

import pytest

from clients import bootstrap


class Execed(Exception):
    """Stands in for os.execv, which never returns."""


@pytest.fixture
def fake_repo(tmp_path, monkeypatch):
    venv_python = tmp_path / ".venv" / "bin" / "python"
    venv_python.parent.mkdir(parents=True)
    venv_python.write_text("#!/bin/sh\n")
    monkeypatch.setattr(bootstrap, "ROOT", tmp_path)
    # set (empty = not re-executed yet) so that monkeypatch restores the real environment afterwards
    monkeypatch.setenv(bootstrap._GUARD, "")
    calls = []

    def execv(path, argv):
        calls.append((path, argv))
        raise Execed()

    monkeypatch.setattr(bootstrap.os, "execv", execv)
    monkeypatch.setattr(sys, "argv", ["cli.py", "adjust", "--feedback", "reach higher"])
    return tmp_path, venv_python, calls


def test_nothing_happens_when_the_packages_are_there(fake_repo):
    _, _, calls = fake_repo
    bootstrap.prepare("cli.py")
    assert calls == []


def test_missing_packages_re_exec_under_the_repos_venv(fake_repo, monkeypatch):
    root, venv_python, calls = fake_repo
    monkeypatch.setattr(bootstrap, "NEEDED", ("numpy", "surely_not_a_module.sub"))
    with pytest.raises(Execed):
        bootstrap.prepare("/x/clients/cli.py")
    assert calls == [(str(venv_python), [str(venv_python), "/x/clients/cli.py", "adjust", "--feedback", "reach higher"])]
    assert bootstrap.os.environ[bootstrap._GUARD] == "1"


def test_without_a_venv_it_says_how_to_set_up(fake_repo, monkeypatch):
    root, venv_python, calls = fake_repo
    venv_python.unlink()
    monkeypatch.setattr(bootstrap, "NEEDED", ("surely_not_a_module",))
    with pytest.raises(SystemExit, match="lacks surely_not_a_module; run `bash deploy/setup.sh`"):
        bootstrap.prepare("cli.py")
    assert calls == []


def test_the_guard_stops_a_loop(fake_repo, monkeypatch):
    _, _, calls = fake_repo
    monkeypatch.setattr(bootstrap, "NEEDED", ("surely_not_a_module",))
    monkeypatch.setenv(bootstrap._GUARD, "1")
    with pytest.raises(SystemExit):
        bootstrap.prepare("cli.py")
    assert calls == []
