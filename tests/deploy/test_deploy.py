"""deploy/: the Dockerfiles are hadolint clean and the serving image has no torch and no training code and runs
as a non-root user; the Kubernetes manifests validate against the 1.37 schemas (strict), agree with the
server's flags and grace period, and bring the models into the pod (init container from the model image,
read-only at the server's artifacts path; the training Job writes what that image is built from)."""

from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

import kubernetes_validate
import pytest
import yaml

from service.__main__ import parser
from service.ops.envflags import env_name
from service.ops.healthcheck import main as healthcheck
from tools.server_process import free_port

REPO = Path(__file__).resolve().parents[2]
K8S = REPO / "deploy" / "k8s"
DOCKERFILE = REPO / "deploy" / "Dockerfile"
MODELS_DOCKERFILE = REPO / "deploy" / "models.Dockerfile"
KUBERNETES = "1.37.0"
def manifests() -> dict[str, dict]:
    docs = {}
    for path in sorted(K8S.glob("*.yaml")):
        for doc in yaml.safe_load_all(path.read_text()):
            docs[doc["kind"]] = doc
    return docs


@pytest.mark.parametrize("path", sorted(K8S.glob("*.yaml")), ids=lambda p: p.name)
def test_manifest_validates_against_the_kubernetes_schemas(path):
    for doc in yaml.safe_load_all(path.read_text()):
        kubernetes_validate.validate(doc, KUBERNETES, strict=True)


def test_every_configmap_key_is_a_server_flag():
    flags = {env_name(o) for a in parser()._actions for o in a.option_strings if o.startswith("--")}
    keys = set(manifests()["ConfigMap"]["data"])
    assert keys <= flags, keys - flags


def test_grace_probes_and_ports_agree():
    docs = manifests()
    flags = docs["ConfigMap"]["data"]
    pod = docs["Deployment"]["spec"]["template"]["spec"]
    (c,) = pod["containers"]
    pre_stop = c["lifecycle"]["preStop"]["sleep"]["seconds"]
    # the supervisor kills a worker grace + 5 s after forwarding SIGTERM (service.ops.workers)
    assert pod["terminationGracePeriodSeconds"] >= pre_stop + float(flags["NUDGE_GRACE"]) + 5
    port = int(flags["NUDGE_PORT"])
    for probe in ("startupProbe", "readinessProbe", "livenessProbe"):
        assert c[probe]["grpc"]["port"] == port
    assert {p["name"]: p["containerPort"] for p in c["ports"]} == {"grpc": port,
                                                                  "metrics": int(flags["NUDGE_METRICS_PORT"])}
    assert docs["Service"]["spec"]["clusterIP"] == "None"
    assert c["securityContext"]["readOnlyRootFilesystem"] and pod["securityContext"]["runAsNonRoot"]
    mounts = {m["mountPath"] for m in c["volumeMounts"]}
    assert {flags["NUDGE_RECORDINGS"], flags["NUDGE_ARTIFACTS"], "/tmp"} <= mounts
    assert int(flags["NUDGE_WORKERS"]) <= int(c["resources"]["limits"]["cpu"])


@pytest.mark.parametrize("path", [DOCKERFILE, MODELS_DOCKERFILE], ids=lambda p: p.name)
def test_dockerfile_is_hadolint_clean(path):
    hadolint = Path(sys.executable).parent / "hadolint"
    r = subprocess.run([str(hadolint), str(path)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stdout + r.stderr


def stage(name: str) -> str:
    """The lines of one stage of deploy/Dockerfile (from its FROM to the next)."""
    text = DOCKERFILE.read_text()
    start = next(i for i, line in enumerate(text.splitlines()) if line.startswith("FROM ") and line.endswith(f" AS {name}"))
    lines = text.splitlines()[start:]
    end = next((i for i, line in enumerate(lines[1:], 1) if line.startswith("FROM ")), len(lines))
    return "\n".join(lines[:end])


def test_the_serving_image_has_no_torch_and_no_training_and_runs_as_a_non_root_user():
    build, serve = stage("build"), stage("serve")
    # its dependencies are the base's and the serve extra's, and the sources copied are not training's
    assert '["dependencies"] + p["optional-dependencies"]["serve"]' in build
    assert "COPY training" not in build and "COPY nudge nudge" in build
    assert DOCKERFILE.read_text().rstrip().splitlines()[-1].startswith("ENTRYPOINT"), "serve must be the last stage"
    assert "FROM runtime AS serve" in serve and "USER 10001:10001" in serve
    assert "HEALTHCHECK" in serve and '"service.ops.healthcheck"' in serve
    assert 'ENTRYPOINT ["nudge", "serve"]' in serve
    serve_deps = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["optional-dependencies"]["serve"]
    assert not any(d.startswith("torch") for d in serve_deps)
    assert any(d.startswith("prometheus-client==") for d in serve_deps)


def test_the_build_context_leaves_out_venv_models_and_git():
    ignored = (REPO / ".dockerignore").read_text().splitlines()
    rules = [line for line in ignored if line and not line.startswith("#")]
    assert rules[0] == "*", "everything is ignored first, then the sources are let in"
    allowed = {line[1:].rstrip("/") for line in rules if line.startswith("!")}
    assert allowed == {"pyproject.toml", "nudge", "service", "clients", "training", "deploy/stage_models.py",
                       "deploy/prune.sh"}
    copied = {line.split()[1] for line in DOCKERFILE.read_text().splitlines() if line.startswith("COPY ") and "--from" not in line}
    assert copied <= allowed, copied - allowed


def test_the_init_container_fills_the_servers_models_read_only():
    docs = manifests()
    pod = docs["Deployment"]["spec"]["template"]["spec"]
    (init,) = pod["initContainers"]
    (server,) = pod["containers"]
    volumes = {v["name"]: v for v in pod["volumes"]}
    assert init["image"].startswith("nudge-models:") and "command" not in init, "the model image's own copy runs"
    (init_mount,) = init["volumeMounts"]
    # the model image copies into /mnt/models (its ENTRYPOINT); the server reads that volume at NUDGE_ARTIFACTS
    assert init_mount["mountPath"] == "/mnt/models" in MODELS_DOCKERFILE.read_text()
    served = next(m for m in server["volumeMounts"] if m["name"] == init_mount["name"])
    assert served["mountPath"] == docs["ConfigMap"]["data"]["NUDGE_ARTIFACTS"] and served["readOnly"] is True
    assert "emptyDir" in volumes[init_mount["name"]], "no storage class needed (ReadOnlyMany is rare)"
    assert init["securityContext"]["readOnlyRootFilesystem"] and not init["securityContext"]["allowPrivilegeEscalation"]


def test_the_training_job_keeps_the_verified_serving_subset():
    job = manifests()["Job"]
    pod = job["spec"]["template"]["spec"]
    (c,) = pod["containers"]
    assert c["image"].startswith("nudge-train:") and pod["restartPolicy"] == "Never"
    script = "\n".join(c["args"])
    # staged (and so verified) by the same program the model image is built from, written under its version
    assert "/opt/nudge/share/stage_models.py" in script and "COPY deploy/stage_models.py /opt/nudge/share/stage_models.py" \
        in stage("train-build")
    assert '"/out/$version"' in script and "/out/LATEST" in script
    out = next(m for m in c["volumeMounts"] if m["mountPath"] == "/out")
    claim = next(v for v in pod["volumes"] if v["name"] == out["name"])["persistentVolumeClaim"]["claimName"]
    assert claim == manifests()["PersistentVolumeClaim"]["metadata"]["name"]
    assert manifests()["PersistentVolumeClaim"]["spec"]["accessModes"] == ["ReadWriteOnce"]


def test_healthcheck_exit_status(server, capsys):
    assert healthcheck([server.target]) == 0
    assert healthcheck([f"127.0.0.1:{free_port()}"]) == 1


def _dockerfile_env() -> dict[str, str]:
    """The NUDGE_* variables the image's ENV lines set."""
    text = DOCKERFILE.read_text().replace("\\\n", " ")
    pairs = [w.split("=", 1) for line in text.splitlines() if line.startswith("ENV ") for w in line.split()[1:]]
    return {k: v for k, v in pairs if k.startswith("NUDGE_")}


@pytest.mark.parametrize("source", ["Dockerfile", "ConfigMap"])
def test_the_shipped_configuration_is_accepted_by_the_server(source, monkeypatch):
    """The image listens on 0.0.0.0: a configuration the server refuses (beyond loopback without TLS) would
    crash-loop every pod."""
    from service.__main__ import parse_args

    env = _dockerfile_env() if source == "Dockerfile" else dict(manifests()["ConfigMap"]["data"])
    assert env["NUDGE_HOST"] == "0.0.0.0"
    for k, v in env.items():
        monkeypatch.setenv(k, str(v))
    config = parse_args([])
    assert config.host == "0.0.0.0" and config.allow_insecure_remote
