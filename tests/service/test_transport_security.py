"""TLS, mutual TLS and bearer-token authentication, for real over a socket with throwaway certificates,
including every refusal (the server once had an insecure port only, and accepted --host 0.0.0.0)."""

from __future__ import annotations

import grpc
import pytest

from clients.client import NudgeClient, NudgeClientError
from tests.support.certs import make_pki
from tests.support.rpc import REPO
from tools.server_process import ServerProcess

import subprocess
import sys


@pytest.fixture(scope="module")
def pki(tmp_path_factory):
    return make_pki(tmp_path_factory.mktemp("pki"))


def _creds(pki, client: bool = False, ca=None):
    return grpc.ssl_channel_credentials(
        root_certificates=(ca or pki.ca).read_bytes(),
        private_key=pki.client_key.read_bytes() if client else None,
        certificate_chain=pki.client_cert.read_bytes() if client else None)


def _refused(target: str, **kw) -> NudgeClientError:
    with NudgeClient(target, timeout=3, retries=0, **kw) as c, pytest.raises(NudgeClientError) as info:
        c.info()
    return info.value


@pytest.fixture(scope="module")
def tls_server(artifacts, pki, tmp_path_factory):
    with ServerProcess(artifacts, tmp_path_factory.mktemp("tls") / "rec", credentials=_creds(pki),
                       extra_args=("--tls-cert", str(pki.server_cert), "--tls-key", str(pki.server_key))) as s:
        yield s


@pytest.fixture(scope="module")
def mtls_server(artifacts, pki, tmp_path_factory):
    token = tmp_path_factory.mktemp("token") / "token"
    token.write_text("s3cret-token\n")
    with ServerProcess(artifacts, tmp_path_factory.mktemp("mtls") / "rec", credentials=_creds(pki, client=True),
                       extra_args=("--tls-cert", str(pki.server_cert), "--tls-key", str(pki.server_key),
                                   "--tls-client-ca", str(pki.ca), "--token-file", str(token))) as s:
        yield s


def test_tls_serves_a_client_that_trusts_the_ca(tls_server, pki):
    with NudgeClient(tls_server.target, root_certificates=pki.ca) as c:
        assert c.health() == "SERVING" and c.info().domains


def test_tls_refuses_plaintext_and_untrusted_clients(tls_server, pki):
    assert _refused(tls_server.target).code == grpc.StatusCode.UNAVAILABLE
    assert _refused(tls_server.target, root_certificates=pki.other_ca).code == grpc.StatusCode.UNAVAILABLE


def test_mtls_and_token_serve_a_client_with_both(mtls_server, pki):
    with NudgeClient(mtls_server.target, root_certificates=pki.ca, client_certificate=pki.client_cert,
                     client_key=pki.client_key, token="s3cret-token") as c:
        assert c.info().domains


def test_mtls_refuses_a_client_without_a_certificate(mtls_server, pki):
    error = _refused(mtls_server.target, root_certificates=pki.ca, token="s3cret-token")
    assert error.code == grpc.StatusCode.UNAVAILABLE


@pytest.mark.parametrize("token", [None, "wrong", "s3cret-token-but-longer"])
def test_token_refusals_are_unauthenticated_and_health_is_exempt(mtls_server, pki, token):
    kw = dict(root_certificates=pki.ca, client_certificate=pki.client_cert, client_key=pki.client_key)
    error = _refused(mtls_server.target, token=token, **kw)
    assert error.code == grpc.StatusCode.UNAUTHENTICATED and "bearer token" in error.details
    with NudgeClient(mtls_server.target, token=token, **kw) as c:
        assert c.health() == "SERVING"  # probes carry no secrets


def test_token_from_the_environment(artifacts, tmp_path):
    with ServerProcess(artifacts, tmp_path / "rec", env={"NUDGE_TOKEN": "from-env"}) as s:
        assert _refused(s.target).code == grpc.StatusCode.UNAUTHENTICATED
        with NudgeClient(s.target, token="from-env") as c:
            assert c.info().domains
        assert "from-env" not in s.output  # never logged


def _service(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "service", *args], cwd=REPO, capture_output=True, text=True,
                          timeout=60)


def test_binding_beyond_loopback_without_tls_is_refused(pki):
    r = _service("--host", "0.0.0.0", "--port", "0")
    assert r.returncode == 2 and "beyond loopback, without TLS" in r.stderr and "--allow-insecure-remote" in r.stderr


def test_tls_flags_are_checked(pki, tmp_path):
    r = _service("--tls-cert", str(pki.server_cert))
    assert r.returncode == 2 and "give both or neither" in r.stderr
    r = _service("--tls-client-ca", str(pki.ca))
    assert r.returncode == 2 and "mutual TLS is TLS first" in r.stderr
    (tmp_path / "empty").write_text("\n")
    r = _service("--token-file", str(tmp_path / "empty"))
    assert r.returncode == 2 and "is empty" in r.stderr


def test_reflection_can_be_turned_off(artifacts, tmp_path):
    from grpc_reflection.v1alpha import reflection_pb2, reflection_pb2_grpc

    request = reflection_pb2.ServerReflectionRequest(list_services="")
    for flag, code in (("--reflection", None), ("--no-reflection", grpc.StatusCode.UNIMPLEMENTED)):
        with ServerProcess(artifacts, tmp_path / flag, extra_args=(flag,)) as s:
            stub = reflection_pb2_grpc.ServerReflectionStub(s.channel())
            try:
                names = [x.name for r in stub.ServerReflectionInfo(iter([request]), timeout=10)
                         for x in r.list_services_response.service]
                assert code is None and "nudge.v1.Nudge" in names
            except grpc.RpcError as e:
                assert e.code() == code
