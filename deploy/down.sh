#!/usr/bin/env bash
# Stops the service that deploy/up.sh started (SIGTERM: health goes NOT_SERVING, in-flight calls finish).
set -euo pipefail
cd "$(dirname "$0")/.."
pidfile=${ARTIFACTS:-artifacts}/server.pid
[ -f "$pidfile" ] || { [ "${1:-}" = --quiet ] || echo "[down] no service started by deploy/up.sh"; exit 0; }
pid=$(cat "$pidfile")
if kill -0 "$pid" 2>/dev/null; then
  kill -TERM "$pid"
  for _ in $(seq 1 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
  kill -0 "$pid" 2>/dev/null && kill -KILL "$pid"
  echo "[down] stopped the service (pid $pid)"
fi
rm -f "$pidfile"
