# The model image: the verified serving subset of a training run (deploy/stage_models.py), for a pod's init
# container to copy into the emptyDir that the server mounts read-only at /models (deploy/k8s/deployment.yaml).
#
#   python deploy/stage_models.py artifacts build/image/models          # prints MODELS_VERSION
#   docker build -f deploy/models.Dockerfile --build-arg MODELS_VERSION=... -t nudge-models:MODELS_VERSION build/image/models
#   (bash deploy/image.sh models does both)
#
# Its base is the serving image's, so a node that runs the server pulls only the models' layer (26 MB). The
# server verifies every manifest and sha256 at start, whatever copied the files: a bad copy fails the pod.

# BASE: any root with cp, best the serving image's own base (layers shared)
ARG BASE=localhost/nudge-base:bookworm
FROM ${BASE}
# MODELS_VERSION: the staged manifests' digest (deploy/stage_models.py), also the image's tag
ARG MODELS_VERSION=unversioned
LABEL org.opencontainers.image.title="nudge-models" org.opencontainers.image.version="${MODELS_VERSION}" \
      org.opencontainers.image.description="nudge's exported models (serving subset), copied by an init container"
COPY --chown=10001:10001 . /models
# the mount point of the pod's emptyDir; owned by 10001 so that a fresh podman volume is writable too
RUN mkdir -p /mnt/models && chown 10001:10001 /mnt/models
USER 10001:10001
ENTRYPOINT ["cp", "-R", "/models/.", "/mnt/models/"]
