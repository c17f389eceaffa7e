#!/usr/bin/env bash
# Regenerates the committed Python stubs of proto/nudge/v1 into nudge/v1/ (or into $1 for drift checks).
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-.}"
python -m grpc_tools.protoc -I proto --python_out="$out" --pyi_out="$out" --grpc_python_out="$out" proto/nudge/v1/nudge.proto
