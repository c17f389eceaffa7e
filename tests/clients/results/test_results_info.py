"""Info as the client reports it: the served domains, looked up by name, and the limits."""

from __future__ import annotations

import pytest

from clients.results.familiarity import FamiliarityCalibration
from clients.results.info import Info, info_of
from clients.results.reading import Understanding
from nudge.layout import StateField
from nudge.v1 import nudge_pb2 as pb
from nudge.vocab import WordGroup


def domain(name: str, **fields) -> pb.DomainInfo:
    return pb.DomainInfo(
        name=name, description=f"the {name}", trajectory_length=50, dt=0.02,
        state_fields=[pb.StateField(name="x", unit="m", description="x", low=-1.0, high=1.0),
                      pb.StateField(name="vx", unit="m/s", description="x rate", low=-9.0, high=9.0, rate_of="x")],
        word_groups=[pb.WordGroup(name="x", words=["left", "none", "right"])], example_feedback=["move left"],
        model_version=f"{name}-abc", model_sha256="0" * 64, embedding_dim=16, metrics={"mse": 0.5}, **fields)


def test_domains_limits_and_lookup():
    r = pb.InfoResponse(domains=[domain("reacher", familiarity=pb.FamiliarityCalibration(threshold_percentile=99.0),
                                        understanding=pb.FeedbackUnderstanding(encoder=True)),
                                 domain("nav2d")],
                        default_domain="reacher", server_version="1.2.3",
                        limits=pb.Limits(max_lambdas=32, max_abs_lambda=4.0, max_message_bytes=1 << 22, max_batch=64))
    info = info_of(r)
    assert isinstance(info, Info) and (info.default_domain, info.server_version) == ("reacher", "1.2.3")
    assert [d.name for d in info.domains] == ["reacher", "nav2d"]
    d = info.domain("reacher")
    assert d.state_shape == (50, 2) and d.dt == 0.02 and d.description == "the reacher"
    assert d.state_fields == (StateField("x", "m", "x", -1.0, 1.0), StateField("vx", "m/s", "x rate", -9.0, 9.0, "x"))
    assert d.word_groups == (WordGroup("x", ("left", "none", "right")),)
    assert d.example_feedback == ("move left",) and d.metrics == {"mse": 0.5}
    assert (d.model_version, d.model_sha256, d.embedding_dim) == ("reacher-abc", "0" * 64, 16)
    assert isinstance(d.familiarity, FamiliarityCalibration) and isinstance(d.understanding, Understanding)
    assert (info.limits.max_lambdas, info.limits.max_abs_lambda, info.limits.max_message_bytes,
            info.limits.max_batch) == (32, 4.0, 1 << 22, 64)
    with pytest.raises(KeyError, match="'pendulum' is not served; served: \\['reacher', 'nav2d'\\]"):
        info.domain("pendulum")


def test_a_server_that_does_not_say():
    info = info_of(pb.InfoResponse(domains=[domain("nav2d")]))
    d = info.domain("nav2d")
    assert d.familiarity is None and d.understanding is None
    assert info.limits.max_batch == 0  # a server from before batches
