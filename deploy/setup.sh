#!/usr/bin/env bash
# Creates .venv and installs nudge with its training, serving and test dependencies.
# Idempotent: a second run with unchanged pyproject.toml and C sources only checks the stamp.
set -euo pipefail
cd "$(dirname "$0")/.."

PY=${PYTHON:-python3}
VENV=.venv
STAMP=$VENV/.nudge-installed

if [ ! -x "$VENV/bin/python" ]; then
  echo "[setup] creating $VENV with $($PY --version)"
  "$PY" -m venv "$VENV"
fi

# the C extension is built at install time: a change to its source needs a reinstall too
want=$(cat pyproject.toml nudge/domains/*/*.c | sha256sum | cut -d' ' -f1)
if [ -f "$STAMP" ] && [ "$(cat "$STAMP")" = "$want" ]; then
  echo "[setup] $VENV is up to date"
  exit 0
fi

pip() { "$VENV/bin/python" -m pip --disable-pip-version-check -q "$@" 2> >(grep -v "^WARNING: Location" >&2); }
# torch first, pinned: 2.13.0 is a local CPU wheel here; letting a resolver pick any other torch pulls
# a multi-GB CUDA build.
if ! "$VENV/bin/python" -c 'import torch, sys; sys.exit(torch.__version__.split("+")[0] != "2.13.0")' 2>/dev/null; then
  echo "[setup] installing torch==2.13.0"
  pip install torch==2.13.0
fi
echo "[setup] installing nudge[serve,train,dev,mcp]"
pip install -e ".[serve,train,dev,mcp]"
echo "$want" > "$STAMP"
echo "[setup] done"
