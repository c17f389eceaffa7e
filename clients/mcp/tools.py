"""The tools: each takes typed arguments, makes one client call and returns its typed answer.

A tool returns a ``CallToolResult`` it builds itself: ``structuredContent`` (checked against the output
schema by the SDK), a one-line summary and the same JSON as text for clients that read only text; or an
``isError`` result carrying the service's message (:mod:`clients.mcp.errors`).

The schemas follow from the signatures. ``adjust_turn`` carries a conversation stateless: each answer returns
the whole conversation as one string (:meth:`clients.session.Session.token`) that the next turn passes back.
"""

from __future__ import annotations

import json
from typing import Annotated, Literal

from mcp.types import CallToolResult, TextContent, ToolAnnotations
from pydantic import BaseModel, Field

from clients.client import NudgeClient, NudgeClientError
from clients.mcp import convert, descriptions
from clients.mcp import outputs as O
from clients.mcp.arrays import ArrayStore
from clients.mcp.errors import invalid, refused
from clients.mcp.inputs import ArgumentError, AskIn, Domain, Trajectory, states, text_or_ask
from clients.session import Session

Feedback = Annotated[str | None, Field(description="Feedback text, e.g. \"reach higher\", \"move a bit to the "
                                                   "left\", \"move 2 cm left\". Give this or `ask`, not both.")]
AskArg = Annotated[AskIn | None, Field(description="A structured change instead of text: {\"dx\": 0, \"dy\": 2} "
                                                   "is 2 cm up on the reacher. Give this or `feedback`.")]
Verify = Annotated[bool, Field(description="Execute the result (MuJoCo / the grid) and judge the change.")]
Record = Annotated[bool, Field(description="Have the service write a Rerun recording (recording.uri).")]
Strict = Annotated[bool, Field(description="Refuse text the service did not read exactly (its grammar's or "
                                           "rules' own words) short of a sure paraphrase reading.")]
ConversationArg = Annotated[str | None, Field(description="The previous answer's `conversation` string, unchanged; "
                                                          "omit it for a conversation's first turn (then "
                                                          "`trajectory` is where it starts).")]
Decoding = Annotated[Literal["anchored", "plain"],
                     Field(description="anchored: the result starts where the input starts; plain: the "
                                       "paper's D(E(τ) + E(f)).")]


def answer(model: BaseModel, line: str) -> CallToolResult:
    data = model.model_dump(mode="json")
    return CallToolResult(content=[TextContent(type="text", text=line), TextContent(type="text", text=json.dumps(data))],
                          structured_content=data)


def _verdict_line(passed: bool | None, realized: O.Change | None) -> str:
    if passed is None:
        return "not executed"
    return f"{'passed' if passed else 'FAILED'}: realized {realized.words if realized else 'no change measured'}"


class NudgeTools:
    """The tools over one client; each method is registered as the tool of its name."""

    def __init__(self, client: NudgeClient, arrays: ArrayStore):
        self.client = client
        self.arrays = arrays

    def _call(self, make):
        """``make()`` -> its CallToolResult; a refusal, or arguments refused here, -> an isError result."""
        try:
            return make()
        except NudgeClientError as e:
            return refused(e)
        except ArgumentError as e:
            return invalid(str(e))

    def info(self) -> Annotated[CallToolResult, O.InfoOutput]:
        def make():
            out = convert.info_output(self.client.info())
            return answer(out, "domains: " + ", ".join(f"{d.name} (changes in {d.unit})" for d in out.domains))
        return self._call(make)

    def adjust(self, trajectory: Trajectory = "example", feedback: Feedback = None, ask: AskArg = None,
               domain: Domain = "reacher", verify: Verify = True, record: Record = True, strict: Strict = False,
               decoding: Decoding = "anchored") -> Annotated[CallToolResult, O.AdjustOutput]:
        def make():
            r = self.client.adjust(states(trajectory, domain), domain=domain, verify=verify, record=record,
                                   strict=strict, decoding=decoding, **text_or_ask(feedback, ask))
            out = convert.adjust_output(r, self.arrays)
            read = out.read_as.label if out.read_as else "?"
            return answer(out, f"read as {read!r}, asked {out.asked.words if out.asked else '?'}; "
                               f"{_verdict_line(out.passed, out.realized)}")
        return self._call(make)

    def adjust_turn(self, trajectory: Trajectory = "example", feedback: Feedback = None, ask: AskArg = None,
                    conversation: ConversationArg = None, domain: Domain = "reacher", verify: Verify = True,
                    record: Record = True, strict: Strict = False) -> Annotated[CallToolResult, O.TurnOutput]:
        def make():
            if conversation:
                try:
                    session = Session.from_token(self.client, conversation, domain=domain, verify=verify)
                except ValueError as e:
                    raise ArgumentError(str(e)) from None
            else:
                session = Session(self.client, states(trajectory, domain), domain=domain, verify=verify)
            r = session.adjust(verify=verify, record=record, strict=strict, **text_or_ask(feedback, ask))
            out = convert.turn_output(r, len(session.history), session.token(), self.arrays)
            return answer(out, f"turn {out.turn.number} ({out.turn.kind}): {out.turn.read_as}; since the start "
                               f"{out.turn.total.words}; {_verdict_line(out.passed, out.realized)}")
        return self._call(make)

    def describe(self, before: Trajectory = "example", after: Trajectory = "example_after",
                 domain: Domain = "reacher", record: Record = True) -> Annotated[CallToolResult, O.DescribeOutput]:
        def make():
            r = self.client.describe(states(before, domain), states(after, domain), domain=domain, record=record)
            out = convert.describe_output(r)
            return answer(out, f"{out.sized_text or out.text} (confidence {out.confidence:.2f})")
        return self._call(make)

    def extrapolate(self, trajectory: Trajectory = "example", feedback: Feedback = None, ask: AskArg = None,
                    lambdas: Annotated[list[float], Field(min_length=1, description="The λ values, e.g. [0, 1, 2, 3].")]
                    = [0.0, 1.0, 2.0],
                    domain: Domain = "reacher", verify: Verify = True, record: Record = True,
                    strict: Strict = False, decoding: Decoding = "anchored"
                    ) -> Annotated[CallToolResult, O.ExtrapolateOutput]:
        def make():
            r = self.client.extrapolate(states(trajectory, domain), lambdas=lambdas, domain=domain, verify=verify,
                                        record=record, strict=strict, decoding=decoding, **text_or_ask(feedback, ask))
            out = convert.extrapolate_output(r, self.arrays)
            return answer(out, "; ".join(f"λ {s.lam:g}: {_verdict_line(s.passed, s.realized)}" for s in out.steps))
        return self._call(make)

    def register(self, server) -> None:
        read_only = ToolAnnotations(read_only_hint=True, open_world_hint=False)
        # a recording is a file the service writes; nothing else changes
        acting = ToolAnnotations(read_only_hint=False, destructive_hint=False, idempotent_hint=True,
                                 open_world_hint=False)
        server.add_tool(self.info, name="info", title="What nudge serves", description=descriptions.INFO,
                        annotations=read_only)
        server.add_tool(self.adjust, name="adjust", title="Change a behaviour by feedback",
                        description=descriptions.ADJUST, annotations=acting)
        server.add_tool(self.adjust_turn, name="adjust_turn", title="One turn of a conversation of corrections",
                        description=descriptions.ADJUST_TURN, annotations=acting)
        server.add_tool(self.describe, name="describe", title="Say how two behaviours differ",
                        description=descriptions.DESCRIBE, annotations=acting)
        server.add_tool(self.extrapolate, name="extrapolate", title="Apply feedback λ times",
                        description=descriptions.EXTRAPOLATE, annotations=acting)
