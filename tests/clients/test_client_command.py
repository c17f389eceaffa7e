"""The ``nudge`` command (clients/command.py) and the light client install it belongs to: ``serve`` and ``train``
become ``python -m service`` / ``python -m training`` or name the extra that is missing; every other subcommand
is the CLI's; the client's whole path, a verified recorded Adjust included, runs with MuJoCo, onnxruntime,
torch and the server's packages unimportable, from a directory outside the repository."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import tomllib
from pathlib import Path

import pytest

from clients import command

REPO = Path(__file__).resolve().parents[2]
PYPROJECT = tomllib.loads((REPO / "pyproject.toml").read_text())
HEAVY = ("mujoco", "onnxruntime", "torch", "tokenizers", "rerun", "pyarrow", "service", "training", "tools")
"""What a client-only install lacks (or must not need)."""


class Replaced(Exception):
    """Stands for os.execv replacing the process."""


@pytest.fixture
def execv(monkeypatch):
    calls = []

    def fake(path, argv):
        calls.append((path, argv))
        raise Replaced

    monkeypatch.setattr(command.os, "execv", fake)
    return calls


@pytest.mark.parametrize("sub, module", [("serve", "service"), ("train", "training")])
def test_serve_and_train_replace_the_process_with_the_program(sub, module, execv):
    with pytest.raises(Replaced):
        command.main([sub, "--port", "0"])
    assert execv == [(sys.executable, [sys.executable, "-m", module, "--port", "0"])]


def test_a_missing_extra_is_named_not_imported(monkeypatch, execv, capsys):
    real = command.importlib.util.find_spec
    monkeypatch.setattr(command.importlib.util, "find_spec",
                        lambda name: None if name in ("onnxruntime", "rerun") else real(name))
    assert command.main(["serve"]) == 2
    err = capsys.readouterr().err
    assert "lacks onnxruntime, rerun" in err and "pip install 'nudge[serve]'" in err
    assert execv == []


def test_other_subcommands_are_the_clients(server, capsys):
    assert command.main(["--target", server.address, "health"]) == 0
    assert capsys.readouterr().out.strip() == "SERVING"


def test_the_client_path_needs_none_of_the_server_or_simulator(server, tmp_path):
    """As a client-only install runs: those modules cannot be imported at all, and the cwd is not the repo."""
    code = textwrap.dedent(f"""
        import sys
        sys.path = [p for p in sys.path if p not in ('', '.')]
        sys.path.insert(0, {str(REPO)!r})
        BLOCKED = {HEAVY!r}

        class Block:
            def find_spec(self, name, path=None, target=None):
                if name.split('.')[0] in BLOCKED:
                    raise ImportError(f'{{name}} is not installed (client-only)')

        sys.meta_path.insert(0, Block())
        from clients.command import main
        sys.exit(main(['--target', {server.address!r}, 'adjust', '--feedback', 'reach higher',
                       '--save', 'adjust.rrd']))
    """)
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "verified" in r.stdout and (tmp_path / "adjust.rrd").stat().st_size > 0


def test_the_light_install_is_grpc_protobuf_and_numpy():
    project = PYPROJECT["project"]
    names = {d.split("=")[0].split(">")[0].split("[")[0] for d in project["dependencies"]}
    assert names == {"numpy", "grpcio", "grpcio-health-checking", "protobuf"}
    serve = " ".join(project["optional-dependencies"]["serve"])
    assert "mujoco==" in serve and "onnxruntime" in serve
    assert project["scripts"]["nudge"] == "clients.command:main"


def test_the_examples_are_package_data():
    # the CLI falls back to them from any directory; without them an installed CLI knows no domain
    globs = PYPROJECT["tool"]["setuptools"]["package-data"]["clients"]
    shipped = {p.name for g in globs for p in (REPO / "clients").glob(g)}
    assert {"reacher_before.npy", "reacher_after.npy", "nav2d_before.npy", "nav2d_after.npy"} <= shipped
