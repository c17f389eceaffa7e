#!/usr/bin/env bash
# The main job, end to end: set up, train and export both domains if no models are there, start the
# service on 127.0.0.1:$PORT (default 50051) in the background, and run the CLI demo against it.
#   bash deploy/up.sh            # as above
#   PORT=50061 bash deploy/up.sh # another port (the printed hints follow it)
#   RETRAIN=1 bash deploy/up.sh  # train again even if models exist
# Stop the service with: bash deploy/down.sh
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/setup.sh
export MUJOCO_GL=${MUJOCO_GL:-egl}
PY=.venv/bin/python
ARTIFACTS=${ARTIFACTS:-artifacts}
PORT=${PORT:-50051}

if [ -n "${RETRAIN:-}" ] || [ ! -f "$ARTIFACTS/reacher/manifest.json" ] || [ ! -f "$ARTIFACTS/nav2d/manifest.json" ]; then
  echo "[up] training both domains (python -m training all)"
  "$PY" -m training all --out "$ARTIFACTS"
else
  echo "[up] models found in $ARTIFACTS/ (RETRAIN=1 to train again); metrics:"
  "$PY" -m training show --out "$ARTIFACTS"
fi
if [ ! -f "$ARTIFACTS/text/text_manifest.json" ]; then
  echo "[up] exporting the sentence encoder for free-text feedback (python -m training text)"
  "$PY" -m training text --out "$ARTIFACTS"
fi

bash deploy/down.sh --quiet
mkdir -p "$ARTIFACTS"
echo "[up] starting the service on 127.0.0.1:$PORT (log: $ARTIFACTS/server.log)"
setsid "$PY" -m service --port "$PORT" --artifacts "$ARTIFACTS" >"$ARTIFACTS/server.log" 2>&1 < /dev/null &
echo $! > "$ARTIFACTS/server.pid"
for _ in $(seq 1 100); do
  if "$PY" clients/cli.py --target "127.0.0.1:$PORT" health >/dev/null 2>&1; then break; fi
  if ! kill -0 "$(cat "$ARTIFACTS/server.pid")" 2>/dev/null; then
    echo "[up] the service exited at start:"; tail -n 20 "$ARTIFACTS/server.log"; exit 1
  fi
  sleep 0.1
done
"$PY" clients/cli.py --target "127.0.0.1:$PORT" health

echo "[up] demo: .venv/bin/python clients/cli.py --target 127.0.0.1:$PORT adjust --feedback \"reach higher\""
"$PY" clients/cli.py --target "127.0.0.1:$PORT" adjust --feedback "reach higher"
echo
T="--target 127.0.0.1:$PORT"
echo "[up] the service keeps running on 127.0.0.1:$PORT; try:"
echo "       .venv/bin/python clients/cli.py $T info"
echo "       .venv/bin/python clients/cli.py $T adjust --feedback \"move down and to the left\" --save adjust.rrd"
echo "       .venv/bin/python clients/cli.py $T adjust --feedback \"could you lift it a little\""
echo "     view a recording: .venv/bin/rerun adjust.rrd (with a display), or headless:"
echo "       .venv/bin/rerun --web-viewer --bind 127.0.0.1 --web-viewer-port 9090 adjust.rrd   # open the URL it prints"
echo "     stop the service: bash deploy/down.sh"
