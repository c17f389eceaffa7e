"""The gRPC servicer: protobuf -> domain types -> :mod:`service.core` -> protobuf, nothing more.

Errors leave through :func:`service.errors.status_handler`; until the models are loaded every call but
Echo answers UNAVAILABLE.
"""

from __future__ import annotations

import grpc

import nudge
from nudge.domains import DEFAULT_DOMAIN
from nudge.errors import InvalidInput
from nudge.v1 import nudge_pb2 as pb
from nudge.v1 import nudge_pb2_grpc as pb_grpc
from service import convert
from service.core import Core, NotReady
from service.errors import status_handler


class NudgeServicer(pb_grpc.NudgeServicer):
    def __init__(self, max_message_bytes: int):
        self.core: Core | None = None
        self.info: pb.InfoResponse | None = None
        self.max_message_bytes = max_message_bytes

    def ready(self, core: Core) -> None:
        """Start answering: called once the models are loaded."""
        self.info = info_response(core, self.max_message_bytes)
        self.core = core

    def _core(self) -> Core:
        if self.core is None:
            raise NotReady("the server is still loading its models; retry shortly")
        return self.core

    @status_handler
    def Info(self, request, context):
        self._core()
        return self.info

    @status_handler
    def Encode(self, request, context):
        core = self._core()
        s = core.get(request.domain)
        which = request.WhichOneof("input")
        if which == "trajectory":
            x = convert.to_array(request.trajectory, "trajectory", s.domain.layout.shape)
            point = core.encode_trajectory(request.domain, x)
            return pb.EncodeResponse(domain=s.domain.name,
                                     embedding=convert.to_tensor(point, convert.uses_values(request.trajectory)))
        if which == "feedback":
            fb = core.encode_feedback(request.domain, request.feedback)
            # no trajectory to copy the encoding from: 32 readable floats cost next to nothing
            return pb.EncodeResponse(domain=s.domain.name, embedding=convert.to_tensor(fb.vector, True),
                                     feedback=convert.parsed(fb))
        raise InvalidInput(f"set `trajectory` (shape {list(s.domain.layout.shape)}) or `feedback` "
                           f"(e.g. {s.domain.examples[0]!r})")

    @status_handler
    def Adjust(self, request, context):
        core = self._core()
        s = core.get(request.domain)
        x = convert.to_array(request.trajectory, "trajectory", s.domain.layout.shape)
        out = core.adjust(request.domain, x, request.feedback, verify=request.verify, record=request.record,
                          alive=context.is_active)
        v = convert.uses_values(request.trajectory)
        return pb.AdjustResponse(
            domain=out.domain, trajectory=convert.to_tensor(out.trajectory, v), feedback=convert.parsed(out.feedback),
            point_before=convert.to_tensor(out.point_before, v), point_after=convert.to_tensor(out.point_after, v),
            verification=None if out.verification is None else convert.verification(out.verification, v),
            recording=out.recording)

    @status_handler
    def Describe(self, request, context):
        core = self._core()
        s = core.get(request.domain)
        shape = s.domain.layout.shape
        before = convert.to_array(request.before, "before", shape)
        after = convert.to_array(request.after, "after", shape)
        out = core.describe(request.domain, before, after, record=request.record, alive=context.is_active)
        v = convert.uses_values(request.before)
        groups = {g.name: g for g in s.domain.vocab.groups}
        return pb.DescribeResponse(
            domain=out.domain, text=out.feedback.text, feedback=convert.parsed(out.feedback),
            distributions=[pb.GroupDistribution(group=name, words=groups[name].words, probabilities=p.tolist())
                           for name, p in out.distributions.items()],
            confidence=out.confidence, point_before=convert.to_tensor(out.point_before, v),
            point_after=convert.to_tensor(out.point_after, v), recording=out.recording)

    @status_handler
    def Extrapolate(self, request, context):
        core = self._core()
        s = core.get(request.domain)
        x = convert.to_array(request.trajectory, "trajectory", s.domain.layout.shape)
        r = request.range if request.HasField("range") else None
        out = core.extrapolate(request.domain, x, request.feedback, lambdas=list(request.lambdas),
                               lambda_range=None if r is None else (r.start, r.stop, r.count),
                               verify=request.verify, record=request.record, alive=context.is_active)
        v = convert.uses_values(request.trajectory)
        steps = []
        for k, lam in enumerate(out.lambdas):
            # `lambda` is a Python keyword, hence the dict
            step = pb.ExtrapolationStep(**{"lambda": float(lam)}, trajectory=convert.to_tensor(out.trajectories[k], v),
                                        point=convert.to_tensor(out.points[k], v),
                                        final_position=convert.point2(out.final_positions[k]))
            if out.verifications:
                step.verification.CopyFrom(convert.verification(out.verifications[k], v))
            steps.append(step)
        return pb.ExtrapolateResponse(domain=out.domain, feedback=convert.parsed(out.feedback), steps=steps,
                                      recording=out.recording)

    def Echo(self, request, context):
        return pb.EchoResponse(payload=request.payload)


def info_response(core: Core, max_message_bytes: int) -> pb.InfoResponse:
    domains = []
    for name, s in core.served.items():
        m, d = s.model.manifest, s.domain
        domains.append(pb.DomainInfo(
            name=name, description=d.description, trajectory_length=d.layout.length, dt=d.layout.dt,
            state_fields=[pb.StateField(name=f.name, unit=f.unit, description=f.description, low=f.low, high=f.high)
                          for f in d.layout.fields],
            word_groups=[pb.WordGroup(name=g.name, words=g.words) for g in d.vocab.groups],
            example_feedback=list(m.examples or d.examples), model_version=m.model_version,
            model_sha256=s.model.manifest_sha256, embedding_dim=m.embedding_dim,
            metrics={k: float(v) for k, v in m.metrics.items() if isinstance(v, (int, float))}))
    return pb.InfoResponse(
        domains=domains, default_domain=DEFAULT_DOMAIN, server_version=nudge.__version__,
        limits=pb.Limits(max_lambdas=core.limits.max_lambdas, max_abs_lambda=core.limits.max_abs_lambda,
                         max_message_bytes=max_message_bytes))
