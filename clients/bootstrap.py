"""Lets the client scripts run from any directory and under any python (standard library only).

``clients/cli.py`` and ``tools/bench.py`` are run as scripts. :func:`prepare` puts the repository root on
``sys.path`` (so ``import clients`` works without an install) and, when this python lacks the client's
dependencies but the README's setup made ``<repo>/.venv``, re-executes the script under ``.venv/bin/python``.
"""

from __future__ import annotations

import importlib.util
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NEEDED = ("numpy", "grpc", "grpc_health", "google.protobuf")
_GUARD = "NUDGE_CLIENT_REEXEC"
# set in the environment of the re-executed process, so a broken .venv cannot loop


def _missing() -> list[str]:
    out = []
    for name in NEEDED:
        try:
            found = importlib.util.find_spec(name) is not None
        except ModuleNotFoundError:  # a missing parent package of a dotted name
            found = False
        if not found:
            out.append(name)
    return out


def prepare(script: str) -> None:
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    missing = _missing()
    if not missing:
        return
    venv_python = ROOT / ".venv" / "bin" / "python"
    in_venv = Path(sys.prefix).resolve() == (ROOT / ".venv").resolve()
    if venv_python.exists() and not in_venv and not os.environ.get(_GUARD):
        os.environ[_GUARD] = "1"
        os.execv(str(venv_python), [str(venv_python), script, *sys.argv[1:]])
    sys.exit(f"{Path(script).name}: this python ({sys.executable}) lacks {', '.join(missing)}; "
             f"run `bash deploy/setup.sh` (creates {ROOT / '.venv'}) or `pip install -e '.[serve]'`")
