"""The ``nudge`` command (pyproject's console script): one name for the whole product.

    nudge serve [FLAGS]          # the gRPC service: python -m service (needs the serve extra)
    nudge train [all|text|...]   # training: python -m training (needs the train extra)
    nudge info | health | encode | adjust | describe | extrapolate ...   # the client: clients/cli.py

``serve`` and ``train`` replace this process with ``python -m service`` / ``python -m training`` (same pid, so
signals reach the server directly, as PID 1 in a container): the client never imports the server or the
trainer, and a client-only install names the extra it lacks instead of failing on an import.
"""

from __future__ import annotations

import importlib.util
import os
import sys

PROGRAMS = {
    # subcommand -> (module run with -m, modules its extra brings, the extra)
    "serve": ("service", ("onnxruntime", "mujoco", "grpc_reflection", "rerun", "prometheus_client", "tokenizers"),
              "serve"),
    "train": ("training", ("torch", "mujoco", "onnx", "matplotlib"), "train"),
}

USAGE = """usage: nudge serve [FLAGS]    the gRPC service (nudge serve --help: every flag)
       nudge train [COMMAND]  training and export (nudge train --help)
       nudge COMMAND ...      the client: info, health, encode, adjust, describe, extrapolate (below)
"""


def missing(modules: tuple[str, ...]) -> list[str]:
    return [m for m in modules if importlib.util.find_spec(m) is None]


def run_program(name: str, argv: list[str]) -> int:
    module, needs, extra = PROGRAMS[name]
    absent = missing((module, *needs))
    if absent:
        print(f"nudge {name}: this install lacks {', '.join(absent)}; install the {extra} extra: "
              f"pip install 'nudge[{extra}]'", file=sys.stderr)
        return 2
    os.execv(sys.executable, [sys.executable, "-m", module, *argv])
    return 0  # not reached: execv replaced this process


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv and argv[0] in PROGRAMS:
        return run_program(argv[0], argv[1:])
    if not argv or argv[0] in ("-h", "--help"):
        print(USAGE)
    from clients.cli import main as client_main

    return client_main(argv)


if __name__ == "__main__":
    sys.exit(main())
