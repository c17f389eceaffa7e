"""The gRPC servicer: protobuf -> domain types -> :mod:`service.engine` -> protobuf, nothing more.

Each handler resolves the request's domain once and decodes its tensors with the shared codec
(:mod:`nudge.wire`), a request with an ``input_layout`` then brought into the model's layout
(:mod:`service.transport.inputs`); the engine checks the trajectories against the layout. Errors are raised:
``service.transport.pipeline`` turns them into status codes (:func:`service.transport.status.answer`).
Until the models are loaded every call but Echo answers UNAVAILABLE. :meth:`NudgeServicer.heavy` tells the
pipeline which calls compute for milliseconds (they run on the compute pool, the others on the event loop).
"""

from __future__ import annotations

import threading
from importlib.metadata import version
from pathlib import Path

from nudge import judging, wire
from nudge.domains import DEFAULT_DOMAIN
from nudge.errors import InvalidInput, NudgeError
from nudge.v1 import nudge_pb2 as pb
from nudge.v1 import nudge_pb2_grpc as pb_grpc
from service.engine import Engine, NotReady
from service.recording import fetch
from service import turns
from service.transport import inputs, messages, reply_size


class NudgeServicer(pb_grpc.NudgeServicer):
    def __init__(self, max_message_bytes: int, stopping: threading.Event | None = None, max_batch: int = 64,
                 recordings: Path | None = None, max_recorded_batch: int = 8, max_fetch_streams: int = 4,
                 fetch_stream_s: float = 60.0):
        self.engine: Engine | None = None
        self.info: pb.InfoResponse | None = None
        self.max_message_bytes = max_message_bytes
        self.max_batch = max_batch
        # most items of a batched call with `record` (one file each)
        self.max_recorded_batch = max_recorded_batch
        # reported by Info (the pipeline applies them)
        self.max_fetch_streams, self.fetch_stream_s = max_fetch_streams, fetch_stream_s
        # set when the shutdown grace is over: calls stop at their next check and answer UNAVAILABLE
        self.stopping = stopping or threading.Event()
        # the directory FetchRecording reads from (None: it answers FAILED_PRECONDITION)
        self.recordings = recordings

    def alive(self, context):
        """The engine's Alive for one call: its client still waits (:func:`alive_of`) and the server is not
        stopping."""
        wanted = alive_of(context)
        return lambda: wanted() and not self.stopping.is_set()

    def heavy(self, method: str, request) -> bool:
        """Whether the pipeline runs this call on the compute pool (:func:`is_heavy`)."""
        engine = self.engine
        return is_heavy(method, request, engine is not None and engine.record_all)

    def ready(self, engine: Engine, max_concurrent_rpcs: int = 0) -> None:
        """Start answering: called once the models are loaded."""
        self.info = info_response(engine, self.max_message_bytes, max_concurrent_rpcs)
        limits = self.info.limits
        limits.max_recorded_batch = self.max_recorded_batch
        limits.max_fetch_streams, limits.fetch_stream_seconds = self.max_fetch_streams, self.fetch_stream_s
        self.engine = engine

    def _engine(self) -> Engine:
        if self.engine is None:
            raise NotReady("the server is still loading its models; retry shortly")
        return self.engine

    def Info(self, request, context):
        self._engine()
        return self.info

    def Encode(self, request, context):
        engine = self._engine()
        s = engine.served_for(request.domain)
        which = request.WhichOneof("input")
        out = pb.EncodeResponse(domain=s.domain.name)
        if request.feedbacks:
            if which is not None:
                raise InvalidInput(f"both `feedbacks` and `{which}` are set; expected one of them")
            for fb in engine.encode_feedbacks(s, list(request.feedbacks)):
                item = out.items.add(domain=s.domain.name)
                wire.fill(item.embedding, fb.vector, True)
                messages.fill_parsed(item.feedback, fb)
                messages.fill_reading(item.reading, fb)
            return out
        if which == "trajectory":
            layout = inputs.layout_of(request)
            x, report = inputs.tensor(request, "trajectory", s, layout)
            inputs.reported(out, s, layout, ("trajectory", report))
            values = wire.uses_values(request.trajectory)
            if batched(s, x):
                points, familiarity = engine.encode_trajectories(s, x)
                for point, f in zip(points, familiarity):
                    item = out.items.add(domain=s.domain.name)
                    wire.fill(item.embedding, point, values)
                    messages.fill_familiarity(item.familiarity, f)
                return out
            point, familiarity = engine.encode_trajectory(s, x)
            wire.fill(out.embedding, point, wire.uses_values(request.trajectory))
            messages.fill_familiarity(out.familiarity, familiarity)
        elif which == "feedback":
            fb = engine.encode_feedback(s, request.feedback)
            # no trajectory to copy the encoding from: 32 readable floats cost next to nothing
            wire.fill(out.embedding, fb.vector, True)
            messages.fill_parsed(out.feedback, fb)
            messages.fill_reading(out.reading, fb)
        else:
            raise InvalidInput(f"set `trajectory` (shape {list(s.domain.layout.shape)}) or `feedback` "
                               f"(e.g. {s.domain.examples[0]!r})")
        return out

    def Adjust(self, request, context):
        engine = self._engine()
        s = engine.served_for(request.domain)
        layout = inputs.layout_of(request)
        x, report = inputs.tensor(request, "trajectory", s, layout)
        values = wire.uses_values(request.trajectory)
        decoding = messages.decoding_of(request.decoding)
        if batched(s, x):
            no_ask(request)
            self._recorded_batch(request, x)
            rs = engine.adjust_batch(s, x, texts(request), decoding=decoding, verify=request.verify,
                                     record=request.record, alive=self.alive(context), open_loop=request.open_loop)
            return inputs.reported(messages.batch(pb.AdjustResponse(domain=s.domain.name), rs,
                                                  messages.adjust_response, values, s=s), s, layout,
                                   ("trajectory", report))
        single(request)
        ask = messages.ask_of(request.ask, s) if request.HasField("ask") else None
        if request.HasField("conversation"):
            conv = messages.conversation_of(request.conversation, s, x, engine.limits)
            r = turns.take_turn(engine, s, x, request.feedback, conv, ask=ask, decoding=decoding,
                                verify=request.verify, record=request.record, strict=request.strict,
                                alive=self.alive(context))
            return messages.adjust_response(r, values, s=s)
        r = engine.adjust(s, x, request.feedback, decoding=decoding, verify=request.verify, record=request.record,
                          alive=self.alive(context), ask=ask, strict=request.strict, open_loop=request.open_loop)
        return inputs.reported(messages.adjust_response(r, values, s=s), s, layout, ("trajectory", report))

    def Describe(self, request, context):
        engine = self._engine()
        s = engine.served_for(request.domain)
        layout = inputs.layout_of(request)
        before, report_before = inputs.tensor(request, "before", s, layout)
        after, report_after = inputs.tensor(request, "after", s, layout)
        reports = (("before", report_before), ("after", report_after))
        values = wire.uses_values(request.before)
        if batched(s, before) or batched(s, after):
            self._recorded_batch(request, before if batched(s, before) else after)
            rs = engine.describe_batch(s, before, after, record=request.record, alive=self.alive(context))
            return inputs.reported(messages.batch(
                pb.DescribeResponse(domain=s.domain.name), rs,
                lambda r, v, item, memo: item.CopyFrom(messages.describe_response(s, r, v)), values), s, layout, *reports)
        r = engine.describe(s, before, after, record=request.record, alive=self.alive(context))
        return inputs.reported(messages.describe_response(s, r, values), s, layout, *reports)

    def Extrapolate(self, request, context):
        engine = self._engine()
        s = engine.served_for(request.domain)
        layout = inputs.layout_of(request)
        x, report = inputs.tensor(request, "trajectory", s, layout)
        lr = request.range if request.HasField("range") else None
        kw = dict(lambdas=list(request.lambdas), lambda_range=None if lr is None else (lr.start, lr.stop, lr.count),
                  decoding=messages.decoding_of(request.decoding), verify=request.verify, record=request.record,
                  alive=self.alive(context))
        values = wire.uses_values(request.trajectory)
        n = len(request.lambdas) or (lr.count if lr is not None else 0)
        if 1 <= n <= engine.limits.max_lambdas:  # else the engine says what a valid count is
            reply_size.check_extrapolate(s.domain.layout.shape, s.model.manifest.embedding_dim,
                                         len(x) if batched(s, x) else 1, n, request.verify, self.max_message_bytes,
                                         self.max_batch)
        if batched(s, x):
            no_ask(request)
            self._recorded_batch(request, x)
            rs = engine.extrapolate_batch(s, x, texts(request), **kw)
            return inputs.reported(messages.batch(pb.ExtrapolateResponse(domain=s.domain.name), rs,
                                                  messages.extrapolate_response, values), s, layout, ("trajectory", report))
        single(request)
        ask = messages.ask_of(request.ask, s) if request.HasField("ask") else None
        r = engine.extrapolate(s, x, request.feedback, ask=ask, strict=request.strict, **kw)
        return inputs.reported(messages.extrapolate_response(r, values), s, layout, ("trajectory", report))

    def _recorded_batch(self, request, x) -> None:
        """A batch that asks for recordings writes one file per item: at most ``max_recorded_batch`` of them
        (64 files per call let 16 calls push every other caller's recordings out of a 1000-file cap)."""
        if request.record and len(x) > self.max_recorded_batch:
            raise InvalidInput(f"a batch of {len(x)} with `record` would write {len(x)} recordings; at most "
                               f"{self.max_recorded_batch} per call (Info: limits.max_recorded_batch); send "
                               "`record` on smaller batches, or the batch without it")

    def Echo(self, request, context):
        return pb.EchoResponse(payload=request.payload)

    def FetchRecording(self, request, context):
        # the name, the file and its size are checked here, before the first piece, so that every refusal
        # is raised before the stream starts; the pieces are then read as the client takes them
        if self.recordings is None:
            raise NudgeError("this server keeps no recordings")
        path = fetch.resolve(self.recordings, request.name)
        size, pieces = fetch.pieces(path, piece_bytes=min(fetch.PIECE_BYTES, self.max_message_bytes // 2))
        return (pb.RecordingPiece(data=data, offset=offset, total_bytes=size) for offset, data in pieces)


def alive_of(context):
    """The engine's "is the call still wanted" question: not cancelled and its deadline not passed. The
    deadline is read from the clock: the cancellation alone is learnt only when the event loop runs, which
    a call computing on the loop (or a long numpy step holding the GIL) delays."""

    def alive() -> bool:
        remaining = context.time_remaining()
        return not context.cancelled() and (remaining is None or remaining > 0)

    return alive


BATCHABLE = {"Encode": "trajectory", "Adjust": "trajectory", "Describe": "before", "Extrapolate": "trajectory"}
"""Per method, the tensor whose extra leading dimension makes a request a batch."""
LIGHT_BATCH = 64
"""Largest batch of trajectories run on the event loop when it neither verifies nor records: 1.5-2 ms of
graphs (``tools/profile_stages.py``), less than the compute pool would cost it: the pool's thread tends
to run on another core than the one whose caches hold the models."""


def is_heavy(method: str, request, record_all: bool = False) -> bool:
    """Whether a call of ``method`` ("Adjust") runs on the compute pool: recording (asked for, or every call
    when the server records all), verifying more than one trajectory (Extrapolate, batches: one reacher
    tracking is ~0.1 ms compiled, ~0.8 ms in MuJoCo), a batch over :data:`LIGHT_BATCH` trajectories, or
    more than one feedback text (a text the grammar cannot read goes through the sentence encoder:
    milliseconds each). Read from the request's fields only (nothing decoded): the pipeline asks before
    the call runs."""
    tensor = BATCHABLE.get(method)
    if tensor is None:
        return False
    if getattr(request, "record", False) or (record_all and method != "Encode"):
        return True
    if len(getattr(request, "feedbacks", ())) > 1:
        return True
    shapes = [getattr(request, tensor).shape] + ([request.after.shape] if method == "Describe" else [])
    batch = max((shape[0] for shape in shapes if len(shape) > 2), default=1)
    if getattr(request, "verify", False) and (method == "Extrapolate" or batch > 1):
        return True
    return batch > LIGHT_BATCH


def batched(s, x) -> bool:
    """A tensor with one dimension more than the domain's trajectory is a batch (the engine checks the rest)."""
    return x.ndim == len(s.domain.layout.shape) + 1


def texts(request) -> list[str]:
    """A batched request's feedback: ``feedbacks`` (one per item) or ``feedback`` (one for all), not both."""
    if request.feedbacks and request.feedback:
        raise InvalidInput("both `feedback` and `feedbacks` are set; expected `feedback` (one text for every item) "
                           "or `feedbacks` (one per item)")
    return list(request.feedbacks) or [request.feedback]


def no_ask(request) -> None:
    conversation = "conversation" in request.DESCRIPTOR.fields_by_name and request.HasField("conversation")
    if request.HasField("ask") or request.strict or conversation:
        raise InvalidInput("a batched request carries feedback texts; `ask`, `strict` and `conversation` are read "
                           "for a single trajectory")


def single(request) -> None:
    if request.feedbacks:
        raise InvalidInput(f"`feedbacks` is set but `trajectory` is one trajectory; expected `feedback`, or a batch "
                           f"[batch, length, state_dim] with one feedback per item")


def familiarity_calibration(entry: dict) -> pb.FamiliarityCalibration:
    """The manifest's ``familiarity`` entry -> its wire summary (a rate the calibration could not measure is
    NaN)."""
    rates = entry.get("flag_rates", {})

    def rate(name: str) -> float:
        r = rates.get(name, {}).get("flagged")
        return float("nan") if r is None else float(r)

    errors = entry.get("error_prediction", {})

    def predicted(kind: str, name: str) -> float:
        v = errors.get(kind, {}).get(name)
        return float("nan") if v is None else float(v)

    return pb.FamiliarityCalibration(
        **{f"{kind}_{field}": predicted(kind, key) for kind in ("describe", "adjust") for field, key in
           (("error_auroc", "auroc"), ("error_threshold", "threshold"), ("false_alarm_rate", "false_alarm_rate"),
            ("flag_rate", "flag_rate"))},
        target_false_alarm_rate=float(errors.get("false_alarm_target", float("nan"))),
        threshold_percentile=float(entry["threshold_percentile"]),
        reconstruction_threshold=float(entry["reconstruction_threshold"]),
        nearest_threshold=float(entry["nearest_threshold"]),
        consistency_threshold=float(entry["consistency_threshold"]),
        validation_flag_rate=rate("validation_held_out"), random_actions_flag_rate=rate("random_actions"),
        wrong_layout_flag_rate=rate("wrong_layout"))


def understanding(engine: Engine, domain) -> pb.FeedbackUnderstanding:
    """What free text the server reads for ``domain`` (nudge.text.sizes, nudge.text.rules, the encoder)."""
    from nudge.text import rules
    from nudge.text import sizes as mag

    enc = engine.text_encoder
    out = pb.FeedbackUnderstanding(
        encoder=enc is not None, reversing=sorted(rules.REVERSING), needs_context=list(rules.NEEDS_CONTEXT),
        max_words=rules.MAX_WORDS, max_clauses=rules.MAX_CLAUSES, sized_moves=domain.sized_moves,
        sizes=[pb.FeedbackSizeClass(name=c, words=[w for w, k in mag.SIZE_WORDS.items() if k == c],
                                    **{"lambda": 1.0 if domain.sized_moves else mag.LAMBDA[c]}) for c in mag.CLASSES])
    if enc is not None:
        m = enc.manifest
        out.encoder_version, out.encoder_model = m.version, m.source.get("model", "")
        out.threshold, out.min_similarity = m.threshold, m.min_score
    return out


def info_response(engine: Engine, max_message_bytes: int, max_concurrent_rpcs: int = 0) -> pb.InfoResponse:
    domains = []
    for name, s in engine.served.items():
        m, d = s.model.manifest, s.domain
        domains.append(pb.DomainInfo(
            name=name, description=d.description, trajectory_length=d.layout.length, dt=d.layout.dt,
            state_fields=[pb.StateField(name=f.name, unit=f.unit, description=f.description, low=f.low, high=f.high,
                                        rate_of=f.rate_of, period=f.period, wrap_limit=f.wrap_limit,
                                        input_units=[pb.InputUnit(name=u, per_field_unit=p) for u, p in f.input_units])
                          for f in d.layout.fields],
            input_rules=pb.InputRules(continuous=d.input_time.continuous, max_dt=d.input_time.max_dt,
                                      rest=d.input_time.rest * d.display_scale),
            familiarity=familiarity_calibration(m.familiarity),
            word_groups=[pb.WordGroup(name=g.name, words=g.words) for g in d.vocab.groups],
            example_feedback=list(m.examples or d.examples), model_version=m.model_version,
            model_sha256=s.model.manifest_sha256, embedding_dim=m.embedding_dim,
            metrics={k: float(v) for k, v in m.metrics.items() if isinstance(v, (int, float))},
            understanding=understanding(engine, d), display_unit=d.display_unit,
            display_scale=float(d.display_scale), plane_point=d.plane_point,
            step_sizes=[pb.StepSize(label_text=t, nominal=n, decoded_median=m) for t, n, m in s.step_sizes],
            length_tolerance_fraction=0.0 if d.sized_moves else judging.SIZE_TOLERANCE_FRACTION,
            length_tolerance_min=0.0 if d.sized_moves else judging.SIZE_TOLERANCE_MIN_DISPLAY,
            direction_tolerance_deg=0.0 if d.sized_moves else judging.DIRECTION_TOLERANCE_DEG,
            whole_units=d.sized_moves,
            max_extrapolate_steps=reply_size.max_steps(d.layout.shape, m.embedding_dim, False, max_message_bytes,
                                                       engine.limits.max_batch),
            max_verified_extrapolate_steps=reply_size.max_steps(d.layout.shape, m.embedding_dim, True,
                                                                max_message_bytes, engine.limits.max_batch)))
    return pb.InfoResponse(
        domains=domains, default_domain=DEFAULT_DOMAIN, server_version=version("nudge"),
        limits=pb.Limits(max_lambdas=engine.limits.max_lambdas, max_abs_lambda=engine.limits.max_abs_lambda,
                         max_message_bytes=max_message_bytes, max_feedback_chars=engine.limits.max_feedback_chars,
                         max_concurrent_rpcs=max_concurrent_rpcs,
                         recording_allowed=engine.allow_recording or engine.record_all,
                         max_batch=engine.limits.max_batch, max_turns=engine.limits.max_turns,
                         max_conversation_bytes=engine.limits.max_conversation_bytes))
