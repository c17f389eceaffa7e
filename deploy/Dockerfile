# nudge's images: the serving image (target serve, the default) and the training image (target train).
#
#   bash deploy/image.sh build          # here: makes the Debian bases with mmdebstrap, then builds `serve`
#   docker build -f deploy/Dockerfile --build-arg BASE=python:3.11-slim-bookworm \
#     --build-arg BUILD_BASE=python:3.11-slim-bookworm -t nudge:0.1.0 .     # where a registry is reachable
#   docker build -f deploy/Dockerfile --target train ... -t nudge-train:0.1.0 .   # torch CPU, training code
#
# serve: `nudge serve` (python -m service) with onnxruntime, grpc and MuJoCo, and nothing of training (the
# package is installed without training/, and without torch). No models inside: a pod's init container copies
# them from the model image (deploy/models.Dockerfile) into /models, mounted read-only here (docs/deploy.md).
# Runs as uid 10001 and writes only /recordings (a volume) and /tmp (a tmpfs: metrics of several workers).
# Configuration: every flag as NUDGE_<FLAG> (docs/deploy.md).

# BASE: the runtime root (python3 on the same path as in BUILD_BASE, so the venv's interpreter link holds)
ARG BASE=localhost/nudge-base:bookworm
# BUILD_BASE: python3 with venv, headers and a C compiler (or apt-get to install one)
ARG BUILD_BASE=localhost/nudge-build:bookworm

FROM ${BUILD_BASE} AS build-base
ENV PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_NO_CACHE_DIR=1
# a C compiler for nudge's optional extension (nudge/domains/reacher/_kernel.c, the reacher tracker's loop);
# it stays in the build stages, the runtime gets the built module. Unpinned: Debian's point releases replace
# these versions, and the extension needs only a C99 compiler and libm.
# hadolint ignore=DL3008
RUN if ! command -v gcc >/dev/null; then \
      apt-get update && apt-get install -y --no-install-recommends gcc libc6-dev && rm -rf /var/lib/apt/lists/*; \
    fi
WORKDIR /src
COPY pyproject.toml ./

FROM build-base AS build
# dependencies first, from pyproject.toml alone: a change to the sources rebuilds only the layers below
RUN python3 -m venv /opt/nudge \
    && python3 -c 'import tomllib; p = tomllib.load(open("pyproject.toml", "rb"))["project"]; \
print("\n".join(p["dependencies"] + p["optional-dependencies"]["serve"]))' > /tmp/requirements.txt \
    && /opt/nudge/bin/pip install --no-cache-dir -r /tmp/requirements.txt
COPY nudge nudge
COPY service service
COPY clients clients
# no training/ in the context of this install: setuptools finds only the packages present, so the wheel has
# nudge, service and clients. Then what serving never loads goes (deploy/prune.sh says what and why).
COPY deploy/prune.sh /tmp/prune.sh
RUN /opt/nudge/bin/pip install --no-cache-dir --no-deps . \
    && SITE=/opt/nudge/lib/python3.11/site-packages sh /tmp/prune.sh

FROM ${BASE} AS runtime
# uid and gid 10001 by number (the Debian base has no useradd); no home, no shell
RUN echo 'nudge:x:10001:10001::/nonexistent:/usr/sbin/nologin' >> /etc/passwd && echo 'nudge:x:10001:' >> /etc/group \
    && mkdir -p /models /recordings && chown 10001:10001 /recordings

FROM build-base AS train-build
# where torch's CPU build comes from: TORCH_WHEELS, a directory of wheels mounted into the build (bash
# deploy/image.sh train passes the machine's), or TORCH_INDEX, an index such as PyTorch's CPU one
ARG TORCH_WHEELS=
ARG TORCH_INDEX=
# torch first, pinned to the CPU build (the train extra pins the same version): a resolver left to pick
# another torch pulls a multi-GB CUDA build
RUN python3 -m venv /opt/nudge \
    && /opt/nudge/bin/pip install --no-cache-dir ${TORCH_WHEELS:+--find-links "$TORCH_WHEELS"} \
       ${TORCH_INDEX:+--index-url "$TORCH_INDEX"} torch==2.13.0 \
    && python3 -c 'import tomllib; p = tomllib.load(open("pyproject.toml", "rb"))["project"]; \
print("\n".join(p["dependencies"] + p["optional-dependencies"]["train"]))' > /tmp/requirements.txt \
    && /opt/nudge/bin/pip install --no-cache-dir -r /tmp/requirements.txt
COPY nudge nudge
COPY service service
COPY clients clients
COPY training training
COPY deploy/stage_models.py /opt/nudge/share/stage_models.py
RUN /opt/nudge/bin/pip install --no-cache-dir --no-deps . && /opt/nudge/bin/pip uninstall -y -q pip setuptools

FROM runtime AS train
LABEL org.opencontainers.image.title="nudge-train" org.opencontainers.image.description="nudge training (CPU)"
COPY --from=train-build /opt/nudge /opt/nudge
ENV PATH=/opt/nudge/bin:$PATH PYTHONUNBUFFERED=1 HOME=/tmp MPLCONFIGDIR=/tmp/matplotlib
WORKDIR /tmp
USER 10001:10001
ENTRYPOINT ["nudge", "train"]

FROM runtime AS serve
LABEL org.opencontainers.image.title="nudge" org.opencontainers.image.description="nudge gRPC service"
COPY --from=build /opt/nudge /opt/nudge
# a container listens beyond loopback; without TLS the server refuses that unless told it is meant (plaintext
# inside the pod network, TLS at the mesh or ingress). For TLS, mount a cert and key and set NUDGE_TLS_CERT and
# NUDGE_TLS_KEY (then the HEALTHCHECK needs a TLS-capable probe: docs/deploy.md)
ENV PATH=/opt/nudge/bin:$PATH PYTHONDONTWRITEBYTECODE=1 PYTHONUNBUFFERED=1 \
    NUDGE_HOST=0.0.0.0 NUDGE_PORT=50051 NUDGE_ARTIFACTS=/models NUDGE_RECORDINGS=/recordings \
    NUDGE_ALLOW_INSECURE_REMOTE=1
WORKDIR /tmp
USER 10001:10001
EXPOSE 50051 9090
VOLUME ["/recordings"]
HEALTHCHECK --interval=10s --timeout=3s --start-period=20s --retries=3 CMD ["python", "-m", "service.ops.healthcheck"]
ENTRYPOINT ["nudge", "serve"]
