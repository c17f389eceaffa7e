#!/usr/bin/env bash
# The test command (README and .ci/run): set up if needed, then run the whole suite.
# The suite trains its own tiny models; it needs no artifacts from earlier runs.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/setup.sh
export MUJOCO_GL=${MUJOCO_GL:-egl}
# pytest exits 5 when it collected no tests: that is a failure here, like any non-zero code.
exec .venv/bin/python -m pytest -q "$@"
