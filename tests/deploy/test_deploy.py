"""deploy/: the Dockerfile is hadolint clean and serves without torch as a non-root user; the Kubernetes
manifests validate against the 1.37 schemas (strict) and agree with the server's flags and grace period."""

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


def test_dockerfile_is_hadolint_clean():
    hadolint = Path(sys.executable).parent / "hadolint"
    r = subprocess.run([str(hadolint), str(DOCKERFILE)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stdout + r.stderr


def test_dockerfile_serves_without_torch_as_a_non_root_user():
    text = DOCKERFILE.read_text()
    assert '".[serve]"' in text and "USER 10001:10001" in text
    assert 'HEALTHCHECK' in text and '"service.ops.healthcheck"' in text
    serve = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["optional-dependencies"]["serve"]
    assert not any(d.startswith("torch") for d in serve) and any(d.startswith("prometheus-client==") for d in serve)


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
