#!/usr/bin/env bash
# Builds nudge's images and proves the serving one works, with podman (preferred) or docker.
#
#   bash deploy/image.sh build    # base images (cached), localhost/nudge:VERSION and, from $ARTIFACTS,
#                                 # the model image localhost/nudge-models:MODELS_VERSION
#   bash deploy/image.sh smoke    # build, then run both as production does (init copy -> read-only /models),
#                                 # wait for SERVING, Info + a verified recorded Adjust + FetchRecording
#   bash deploy/image.sh models   # the model image alone
#   bash deploy/image.sh train    # the training image localhost/nudge-train:VERSION (torch CPU; large)
#
# Environment: ARTIFACTS (default artifacts: what `bash deploy/up.sh` trained), ENGINE (podman | docker; default
# podman when installed, else docker with a running daemon), PYTHON (for staging the models and the smoke
# client; default .venv/bin/python), TORCH_WHEELS / TORCH_INDEX (train: where torch 2.13.0 CPU comes from;
# default /opt/wheels when it exists), SMOKE_PORT (default: a free port), SMOKE_VERDICT (passed: the Adjust
# must pass verification, the default; any: it must give a verdict, for barely trained test models). Stages build one at a time (podman's default).
# As root on Debian without podman it installs podman, runc and mmdebstrap from Debian's packages.
#
# Without a registry for base images, the bases are made here from Debian's packages with mmdebstrap:
# localhost/nudge-base:bookworm (python3 alone: the runtime of the serving and model images) and
# localhost/nudge-build:bookworm (python3-venv, python3-dev, gcc: the build stage). Where a registry is
# reachable, `docker build --build-arg BASE=python:3.11-slim-bookworm --build-arg BUILD_BASE=python:3.11-slim-bookworm
# -f deploy/Dockerfile .` builds the same image from the official Python image instead.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD

VERSION=$(sed -n 's/^version = "\(.*\)"/\1/p' pyproject.toml | head -n1)
IMAGE=localhost/nudge:$VERSION
TRAIN_IMAGE=localhost/nudge-train:$VERSION
MODELS_REPO=localhost/nudge-models
BASE=localhost/nudge-base:bookworm
BUILD_BASE=localhost/nudge-build:bookworm
ARTIFACTS=${ARTIFACTS:-artifacts}
PYTHON=${PYTHON:-.venv/bin/python}
WORK=${ROOT}/build/image
CA_BUNDLE=/etc/ssl/certs/ca-certificates.crt

log() { echo "[image] $*" >&2; }
die() { echo "[image] $*" >&2; exit 1; }

install_podman() {
  [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null || return 1
  log "installing podman, runc and mmdebstrap (Debian packages)"
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq podman runc mmdebstrap >/dev/null
}

pick_engine() {
  if [ -n "${ENGINE:-}" ]; then :
  elif command -v podman >/dev/null; then ENGINE=podman
  elif command -v docker >/dev/null && docker info >/dev/null 2>&1; then ENGINE=docker
  elif install_podman; then ENGINE=podman
  else die "no container engine: install podman (apt-get install podman runc) or start a docker daemon"
  fi
  if [ "$ENGINE" = podman ]; then
    # crun refuses hybrid cgroups (as on the development machine): runc with cgroupfs runs everywhere as root;
    # no default ulimits (a sandbox may refuse to raise the file-descriptor limit). Used only by this script.
    mkdir -p "$WORK"
    printf '[containers]\ndefault_ulimits = []\n[engine]\nruntime = "runc"\ncgroup_manager = "cgroupfs"\nevents_logger = "file"\n' \
      > "$WORK/containers.conf"
    export CONTAINERS_CONF=$WORK/containers.conf
  fi
}

engine() { "$ENGINE" "$@"; }
have_image() { engine image inspect "$1" >/dev/null 2>&1; }

# the proxy's CA is in this machine's bundle, not in Debian's: lend it to the build, never bake it in
build_mounts() {
  if [ "$ENGINE" = podman ] && [ -f "$CA_BUNDLE" ]; then echo "-v $CA_BUNDLE:$CA_BUNDLE:ro"; fi
}

# podman writes OCI images by default, which have no HEALTHCHECK: the docker format keeps it
build_format() { if [ "$ENGINE" = podman ]; then echo "--format docker"; fi; }

debian_base() {  # TAG PACKAGES VARIANT: a Debian bookworm root filesystem imported as an image, made once
  local tag=$1 packages=$2 variant=$3
  # made again when the package list changed (it is the image's label)
  [ "$(engine image inspect -f '{{index .Config.Labels "nudge.packages"}}' "$tag" 2>/dev/null)" = "$packages" ] && return 0
  command -v mmdebstrap >/dev/null || install_podman || die "mmdebstrap is needed to make $tag"
  log "making $tag from Debian's packages ($packages)"
  local tar=$WORK/${tag##*/}.tar
  tar=${tar//:/-}
  # no man pages, docs or translations; the essential variant has no apt, and usrmerge would bring all of
  # perl (50 MB) for a conversion the image never runs
  mmdebstrap --variant="$variant" --include="$packages" \
    --dpkgopt='path-exclude=/usr/share/man/*' --dpkgopt='path-exclude=/usr/share/doc/*' \
    --dpkgopt='path-exclude=/usr/share/locale/*' --dpkgopt='path-exclude=/usr/share/info/*' \
    --customize-hook='chroot "$1" dpkg --purge --force-depends usrmerge libfile-find-rule-perl libnumber-compare-perl libtext-glob-perl perl perl-modules-5.36 libperl5.36 >/dev/null 2>&1 || true' \
    --customize-hook='rm -rf "$1"/var/cache/apt/* "$1"/var/lib/apt/lists/*' \
    bookworm "$tar" >"$tar.log" 2>&1 || { tail -n 20 "$tar.log" >&2; die "mmdebstrap failed for $tag"; }
  engine import --change "LABEL nudge.packages=$packages" "$tar" "$tag" >/dev/null
  rm -f "$tar"
}

bases() {
  # python3, and the C++ runtime that grpc, onnxruntime and MuJoCo link
  debian_base "$BASE" python3,libstdc++6 essential
  debian_base "$BUILD_BASE" python3,python3-venv,python3-dev,gcc,libc6-dev,ca-certificates minbase
}

build_serving() {
  bases
  log "building $IMAGE (deploy/Dockerfile)"
  # shellcheck disable=SC2046
  engine build --network=host $(build_mounts) $(build_format) -f deploy/Dockerfile --target serve \
    --build-arg BASE="$BASE" --build-arg BUILD_BASE="$BUILD_BASE" \
    -t "$IMAGE" . >&2
}

build_train() {
  bases
  log "building $TRAIN_IMAGE (deploy/Dockerfile --target train)"
  # torch's CPU wheel: from this machine's wheel directory when it has one (podman lends it to the build)
  local wheels=""
  if [ "$ENGINE" = podman ] && [ -d "${TORCH_WHEELS:-/opt/wheels}" ]; then
    wheels="-v ${TORCH_WHEELS:-/opt/wheels}:/opt/wheels:ro --build-arg TORCH_WHEELS=/opt/wheels"
  fi
  # shellcheck disable=SC2046,SC2086
  engine build --network=host $(build_mounts) $(build_format) $wheels ${TORCH_INDEX:+--build-arg TORCH_INDEX=$TORCH_INDEX} \
    -f deploy/Dockerfile --target train \
    --build-arg BASE="$BASE" --build-arg BUILD_BASE="$BUILD_BASE" \
    -t "$TRAIN_IMAGE" . >&2
}

# prints the model image's name: staged (verified) from $ARTIFACTS, tagged by the manifests' digest
build_models() {
  have_image "$BASE" || bases
  [ -x "$PYTHON" ] || command -v "$PYTHON" >/dev/null || die "$PYTHON not found: run bash deploy/setup.sh or set PYTHON"
  local stage=$STAGE
  rm -rf "$stage"
  local version
  version=$("$PYTHON" deploy/stage_models.py "$ARTIFACTS" "$stage" | tail -n1) \
    || die "the models in $ARTIFACTS/ do not verify (above); train with bash deploy/up.sh"
  local image=$MODELS_REPO:$version
  # built every time (layer-cached: seconds), so that it always sits on the current base
  log "building $image from $ARTIFACTS/ (deploy/models.Dockerfile)"
  engine build -f "$ROOT/deploy/models.Dockerfile" --build-arg BASE="$BASE" --build-arg MODELS_VERSION="$version" \
    -t "$image" "$stage" >&2
  echo "$image"
}

free_port() { "$PYTHON" -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }

# this run's staged models, and the smoke run's container and volumes: removed on exit whatever happened
# (globals, as the EXIT trap runs after the functions returned; per process, so that runs side by side
# do not meet)
STAGE=$WORK/models.$$
SMOKE=nudge-smoke-$$
SMOKING=
on_exit() {
  rm -rf "$STAGE"
  [ -n "$SMOKING" ] || return 0
  engine rm -f -t 5 "$SMOKE" >/dev/null 2>&1 || engine rm -f "$SMOKE" >/dev/null 2>&1 || true
  engine volume rm -f "$SMOKE-models" "$SMOKE-recordings" >/dev/null 2>&1 || true
}
trap on_exit EXIT

size_mb() { engine image inspect -f '{{.Size}}' "$1" | awk '{printf "%.0f", $1/1e6}'; }

smoke() {
  build_serving  # layer-cached: seconds when the sources did not change, and never a stale image
  local models port t0 code
  models=$(build_models)
  port=${SMOKE_PORT:-$(free_port)}
  SMOKING=1
  engine volume create "$SMOKE-models" >/dev/null
  engine volume create "$SMOKE-recordings" >/dev/null
  log "init: $models copies the models into a fresh volume (the pod's emptyDir)"
  engine run --rm --user 10001:10001 --read-only -v "$SMOKE-models:/mnt/models" "$models" >&2
  log "starting $IMAGE on 127.0.0.1:$port (read-only root, /models read-only, non-root)"
  t0=$(date +%s.%N)
  # --no-healthcheck: podman runs HEALTHCHECK through systemd timers, absent here; the check's command runs below
  engine run -d --name "$SMOKE" --network=host --read-only --tmpfs /tmp --no-healthcheck \
    -v "$SMOKE-models:/models:ro" -v "$SMOKE-recordings:/recordings" \
    -e NUDGE_PORT="$port" -e NUDGE_WORKERS=1 "$IMAGE" >/dev/null
  "$PYTHON" deploy/smoke_client.py --target "127.0.0.1:$port" --models "$STAGE" --started-at "$t0" \
    --alive "$ENGINE inspect -f {{.State.Running}} $SMOKE" --verdict "${SMOKE_VERDICT:-passed}" || {
      log "the smoke test failed; the server's log:"; engine logs "$SMOKE" 2>&1 | tail -n 30 >&2; exit 1; }
  engine exec "$SMOKE" python -m service.ops.healthcheck >/dev/null \
    || die "the image's HEALTHCHECK command (python -m service.ops.healthcheck) failed on a serving container"
  log "HEALTHCHECK command: healthy"
  log "stopping the container (SIGTERM)"
  engine stop -t 10 "$SMOKE" >/dev/null
  code=$(engine inspect -f '{{.State.ExitCode}}' "$SMOKE")
  [ "$code" = 0 ] || { engine logs "$SMOKE" 2>&1 | tail -n 20 >&2; die "the server exited $code on SIGTERM"; }
  log "image size: $(size_mb "$IMAGE") MB ($IMAGE); the model image adds $(( $(size_mb "$models") - $(size_mb "$BASE") )) MB" \
    "to the base it shares ($models)"
  log "smoke passed"
}

main() {
  local cmd=${1:-}
  pick_engine
  case "$cmd" in
    bases) bases;;
    build) build_serving; build_models >/dev/null; log "built $IMAGE";;
    models) build_models;;
    train) build_train; log "built $TRAIN_IMAGE";;
    smoke) smoke;;
    *) die "usage: bash deploy/image.sh build | smoke | models | train | bases";;
  esac
}

main "$@"
