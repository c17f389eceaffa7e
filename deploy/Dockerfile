# The serving image: python -m service with onnxruntime, grpc and MuJoCo; no torch, no training code paths.
#
#   docker build -f deploy/Dockerfile -t nudge:0.1.0 .                         # models mounted at /models
#   docker build -f deploy/Dockerfile --target with-models -t nudge:0.1.0-models .   # artifacts/ baked in
#   docker run --rm -p 50051:50051 -v "$PWD/artifacts:/models:ro" --read-only --tmpfs /tmp \
#     -v nudge-recordings:/recordings nudge:0.1.0
#
# Runs as uid 10001 and writes only /recordings (a volume) and /tmp (a tmpfs: metrics of several workers).
# Configuration: every flag as NUDGE_<FLAG> (docs/deploy.md).
ARG PYTHON_IMAGE=python:3.11.7-slim-bookworm

FROM ${PYTHON_IMAGE} AS build
WORKDIR /src
ENV PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_NO_CACHE_DIR=1
# a C compiler for nudge's optional extension (nudge/domains/reacher/_kernel.c, the reacher tracker's loop);
# it stays in this stage, the runtime gets the built module. Unpinned: Debian's point releases replace
# these versions, and the extension needs only a C99 compiler and libm.
# hadolint ignore=DL3008
RUN apt-get update && apt-get install -y --no-install-recommends gcc libc6-dev && rm -rf /var/lib/apt/lists/*
COPY pyproject.toml README.md ./
COPY nudge nudge
COPY service service
COPY clients clients
COPY training training
# the [serve] extra pins what serving needs; torch is only in [train]
RUN python -m venv /opt/nudge && /opt/nudge/bin/pip install --no-cache-dir ".[serve]"

FROM ${PYTHON_IMAGE} AS runtime
LABEL org.opencontainers.image.title="nudge" org.opencontainers.image.description="nudge gRPC service"
COPY --from=build /opt/nudge /opt/nudge
RUN groupadd --gid 10001 nudge && useradd --uid 10001 --gid 10001 --no-create-home --shell /usr/sbin/nologin nudge \
    && mkdir -p /models /recordings && chown 10001:10001 /recordings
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
ENTRYPOINT ["python", "-m", "service"]

FROM runtime AS with-models
COPY --chown=10001:10001 artifacts /models

FROM runtime AS serve
