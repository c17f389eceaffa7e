"""The gRPC servicer: protobuf -> domain types -> :mod:`service.core` -> protobuf, nothing more.

Errors leave through :func:`service.errors.status_handler`; until the models are loaded every call but
Echo answers UNAVAILABLE.
"""

from __future__ import annotations

from importlib.metadata import version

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
        self._parsed: dict[tuple, pb.ParsedFeedback] = {}
        # (domain, label) -> its ParsedFeedback, built once (a racing double build is harmless)

    def ready(self, core: Core) -> None:
        """Start answering: called once the models are loaded."""
        self.info = info_response(core, self.max_message_bytes)
        self.core = core

    def _core(self) -> Core:
        if self.core is None:
            raise NotReady("the server is still loading its models; retry shortly")
        return self.core

    def _fill_parsed(self, out: pb.ParsedFeedback, domain: str, fb) -> None:
        key = (domain, fb.label)
        cached = self._parsed.get(key)
        if cached is None:
            cached = self._parsed[key] = convert.parsed(fb)
        out.CopyFrom(cached)

    @status_handler
    def Info(self, request, context):
        self._core()
        return self.info

    @status_handler
    def Encode(self, request, context):
        core = self._core()
        s = core.get(request.domain)
        which = request.WhichOneof("input")
        out = pb.EncodeResponse(domain=s.domain.name)
        if which == "trajectory":
            x = convert.to_array(request.trajectory, "trajectory", s.domain.layout.shape)
            convert.fill(out.embedding, core.encode_trajectory(request.domain, x), convert.uses_values(request.trajectory))
        elif which == "feedback":
            fb = core.encode_feedback(request.domain, request.feedback)
            # no trajectory to copy the encoding from: 32 readable floats cost next to nothing
            convert.fill(out.embedding, fb.vector, True)
            self._fill_parsed(out.feedback, s.domain.name, fb)
        else:
            raise InvalidInput(f"set `trajectory` (shape {list(s.domain.layout.shape)}) or `feedback` "
                               f"(e.g. {s.domain.examples[0]!r})")
        return out

    @status_handler
    def Adjust(self, request, context):
        core = self._core()
        s = core.get(request.domain)
        t = request.trajectory
        x = convert.to_array(t, "trajectory", s.domain.layout.shape)
        r = core.adjust(request.domain, x, request.feedback, verify=request.verify, record=request.record,
                        alive=context.is_active)
        return self.adjust_response(r, convert.uses_values(t))

    def adjust_response(self, r, values: bool) -> pb.AdjustResponse:
        """core.Adjusted -> AdjustResponse, tensors as `values` when ``values`` else as bytes."""
        out = pb.AdjustResponse(domain=r.domain, recording=r.recording)
        convert.fill(out.trajectory, r.trajectory, values)
        self._fill_parsed(out.feedback, r.domain, r.feedback)
        convert.fill(out.point_before, r.point_before, values)
        convert.fill(out.point_after, r.point_after, values)
        if r.verification is not None:
            convert.fill_verification(out.verification, r.verification, values)
        return out

    @status_handler
    def Describe(self, request, context):
        core = self._core()
        s = core.get(request.domain)
        shape = s.domain.layout.shape
        before = convert.to_array(request.before, "before", shape)
        after = convert.to_array(request.after, "after", shape)
        r = core.describe(request.domain, before, after, record=request.record, alive=context.is_active)
        v = convert.uses_values(request.before)
        out = pb.DescribeResponse(
            domain=r.domain, text=r.feedback.text, confidence=r.confidence, recording=r.recording,
            distributions=[pb.GroupDistribution(group=g.name, words=g.words,
                                                probabilities=r.distributions[g.name].tolist())
                           for g in s.domain.vocab.groups])
        self._fill_parsed(out.feedback, r.domain, r.feedback)
        convert.fill(out.point_before, r.point_before, v)
        convert.fill(out.point_after, r.point_after, v)
        return out

    @status_handler
    def Extrapolate(self, request, context):
        core = self._core()
        s = core.get(request.domain)
        x = convert.to_array(request.trajectory, "trajectory", s.domain.layout.shape)
        lr = request.range if request.HasField("range") else None
        r = core.extrapolate(request.domain, x, request.feedback, lambdas=list(request.lambdas),
                             lambda_range=None if lr is None else (lr.start, lr.stop, lr.count),
                             verify=request.verify, record=request.record, alive=context.is_active)
        v = convert.uses_values(request.trajectory)
        out = pb.ExtrapolateResponse(domain=r.domain, recording=r.recording)
        self._fill_parsed(out.feedback, r.domain, r.feedback)
        for k, lam in enumerate(r.lambdas):
            step = out.steps.add()
            setattr(step, "lambda", float(lam))  # `lambda` is a Python keyword
            convert.fill(step.trajectory, r.trajectories[k], v)
            convert.fill(step.point, r.points[k], v)
            step.final_position.x, step.final_position.y = (float(c) for c in r.final_positions[k])
            if r.verifications:
                convert.fill_verification(step.verification, r.verifications[k], v)
        return out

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
        domains=domains, default_domain=DEFAULT_DOMAIN, server_version=version("nudge"),
        limits=pb.Limits(max_lambdas=core.limits.max_lambdas, max_abs_lambda=core.limits.max_abs_lambda,
                         max_message_bytes=max_message_bytes))
