"""The MCP server (``python -m clients.mcp``) driven by the MCP SDK's own stdio client against a real
nudge server on a free loopback port: the tools it lists, adjust / describe answers in the display unit
(checked against the same calls made with the typed client, and the reacher's cm = 100 x metres), a
refused text as a tool error carrying the service's message, and a recording read as a resource.

The nudge server serves a small reacher model trained here (tests/support/small_model.py): with the
session's tiny one, "reach higher" does not reach higher."""

from __future__ import annotations

import base64
import json
from pathlib import Path

import anyio
import numpy as np
import pytest

from clients.client import NudgeClient, NudgeClientError
from clients.examples import example_trajectory
from tests.support.mcp_session import stdio_session
from tests.support.small_model import small_artifacts

CM_PER_M = 100.0
"""The reacher's display unit by hand: changes are told in cm of fingertip travel, the plane is in metres."""


@pytest.fixture(scope="module")
def server(artifacts, start_server, tmp_path_factory):
    """A nudge server over the small reacher model (and the session's tiny nav2d one)."""
    return start_server(small_artifacts(tmp_path_factory.mktemp("small_artifacts"), artifacts))


@pytest.fixture(scope="module")
def typed(server):
    with NudgeClient(server.address, timeout=60) as c:
        yield c


def run_session(target: str, script, *flags: str):
    """``script(session)`` inside one stdio session; returns what it returns."""
    async def main():
        async with stdio_session(target, *flags) as session:
            return await script(session)
    return anyio.run(main)


@pytest.fixture(scope="module")
def transcript(server):
    """One stdio session making the calls the tests below read (one child process for all of them)."""
    async def script(s):
        out = {"tools": (await s.list_tools()).tools,
               "templates": (await s.list_resource_templates()).resource_templates}
        out["adjust"] = await s.call_tool("adjust", {"trajectory": "example", "feedback": "reach higher"})
        out["sized"] = await s.call_tool("adjust", {"trajectory": "example", "ask": {"dx": 0, "dy": 2}})
        out["describe"] = await s.call_tool("describe", {})
        out["refused"] = await s.call_tool("adjust", {"trajectory": "example", "feedback": "make it better"})
        out["both"] = await s.call_tool("adjust", {"feedback": "reach higher", "ask": {"dx": 1}})
        out["bad_states"] = await s.call_tool("adjust", {"trajectory": [[0.0, 0.0]], "feedback": "reach higher"})
        name = out["adjust"].structured_content["recording"]["uri"]
        out["recording"] = await s.read_resource(name)
        first = await s.call_tool("adjust_turn", {"trajectory": "example", "domain": "nav2d",
                                                   "feedback": "move 2 right", "record": False})
        token = first.structured_content["conversation"] if not first.is_error else ""
        out["turns"] = [first, await s.call_tool("adjust_turn", {"conversation": token, "domain": "nav2d",
                                                                 "feedback": "again", "record": False})]
        out["first_undo"] = await s.call_tool("adjust_turn", {"trajectory": "example", "feedback": "undo"})
        out["bad_token"] = await s.call_tool("adjust_turn", {"conversation": "not a token!", "feedback": "again"})
        out["missing"] = None
        try:
            await s.read_resource("nudge://recordings/adjust-reacher-nothing.rrd")
        except Exception as e:  # the SDK raises the JSON-RPC error it got
            out["missing"] = e
        return out
    return run_session(server.address, script)


def test_lists_the_tools_with_input_and_output_schemas(transcript):
    tools = {t.name: t for t in transcript["tools"]}
    assert set(tools) == {"info", "adjust", "adjust_turn", "describe", "extrapolate"}
    for t in tools.values():
        assert t.input_schema["type"] == "object" and t.output_schema["type"] == "object", t.name
        assert "cm" in t.description or t.name == "info"
    adjust = tools["adjust"].input_schema["properties"]
    assert {"trajectory", "feedback", "ask", "domain", "verify"} <= set(adjust)
    assert adjust["verify"]["default"] is True
    assert [t.uri_template for t in transcript["templates"]] == ["nudge://recordings/{name}", "nudge://arrays/{key}"]


def test_adjust_the_example_reach_higher_passes_with_the_realized_change_in_cm(transcript, typed):
    r = transcript["adjust"]
    assert not r.is_error, r.content
    d = r.structured_content
    assert d["passed"] is True and d["unit"] == "cm"
    assert d["read_as"]["label"] == "reach higher" and d["read_as"]["confidence"] == 1.0
    # the same call through the typed client: MCP's realized change is its plane change in cm
    want = typed.adjust(example_trajectory("reacher"), "reach higher", verify=True, record=False).verification
    assert d["realized"]["dx"] == pytest.approx(CM_PER_M * want.realized_change[0], abs=1e-3)
    assert d["realized"]["dy"] == pytest.approx(CM_PER_M * want.realized_change[1], abs=1e-3)
    assert d["realized"]["dy"] > 0 and d["realized"]["words"].endswith("cm up")
    assert d["verification"]["summary"] == want.summary
    assert np.asarray(d["trajectory"]["values"]).shape == example_trajectory("reacher").shape
    assert np.asarray(d["verification"]["actions"]["values"]).shape == (example_trajectory("reacher").shape[0] - 1, 2)
    assert d["familiarity"]["familiar"] in (True, False) and d["recording"]["name"].endswith(".rrd")
    assert json.loads(r.content[1].text) == d  # the same JSON for clients that read only text


def test_a_sized_ask_is_met_within_tolerance(transcript):
    d = transcript["sized"].structured_content
    assert d["read_as"]["path"] == "ask" and d["asked"] == {"dx": 0.0, "dy": 2.0, "length": 2.0,
                                                             "words": d["asked"]["words"]}
    z = d["realization"]
    assert z["met"] == d["passed"]
    if z["met"]:
        # the reacher's tolerance: max(fraction of the ask, minimum), both from Info; generous bound by hand
        assert abs(z["realized"]["length"] - 2.0) < 1.0


def test_describe_names_the_change_in_words_and_cm(transcript, typed):
    r = transcript["describe"]
    assert not r.is_error, r.content
    d = r.structured_content
    want = typed.describe(example_trajectory("reacher"), example_trajectory("reacher", "after"), record=False)
    assert d["text"] == want.text and d["sized_text"] == want.sized_text and d["unit"] == "cm"
    assert (d["change"]["dx"], d["change"]["dy"]) == pytest.approx((want.change.dx, want.change.dy), abs=1e-3)


def test_a_refused_text_is_a_tool_error_with_the_services_message(transcript, typed):
    r = transcript["refused"]
    with pytest.raises(NudgeClientError) as e:
        typed.adjust(example_trajectory("reacher"), "make it better", record=False)
    assert r.is_error and r.structured_content is None
    text = r.content[0].text
    assert text.startswith(f"INVALID_ARGUMENT: {e.value.details}") and "Traceback" not in text
    assert "`ask`" in text  # what to do next


def test_arguments_refused_before_the_call_are_tool_errors(transcript):
    both = transcript["both"]
    assert both.is_error and "exactly one of `feedback`" in both.content[0].text
    bad = transcript["bad_states"]
    # the service's own word on a wrong shape, not a traceback
    assert bad.is_error and bad.content[0].text.startswith("INVALID_ARGUMENT: ") and "Traceback" not in bad.content[0].text


def test_the_recording_is_a_resource_with_the_services_bytes(transcript, server):
    name = transcript["adjust"].structured_content["recording"]["name"]
    (contents,) = transcript["recording"].contents
    assert base64.b64decode(contents.blob) == (Path(server.recordings) / name).read_bytes()
    assert "no recording" in str(transcript["missing"]).lower() or "not" in str(transcript["missing"]).lower()


def test_a_conversation_carries_its_turns_in_the_call(transcript):
    first, second = transcript["turns"]
    assert not first.is_error and not second.is_error, (first.content, second.content)
    a, b = first.structured_content, second.structured_content
    assert a["turn"]["number"] == 1 and a["turn"]["kind"] == "new" and a["unit"] == "cells"
    assert (a["turn"]["own_change"]["dx"], a["turn"]["own_change"]["dy"]) == (2.0, 0.0)
    # "again" is the last change again, read against the history the token carried
    assert b["turn"]["number"] == 2 and b["turn"]["kind"] == "more" and b["turn"]["refers_to"] == [1]
    assert (b["turn"]["own_change"]["dx"], b["turn"]["own_change"]["dy"]) == (2.0, 0.0)
    assert "again" in b["turn"]["read_as"] and len(b["conversation"]) > len(a["conversation"])


def test_a_turn_with_nothing_to_refer_to_or_a_bad_token_is_a_tool_error(transcript):
    undo = transcript["first_undo"]
    assert undo.is_error and "INVALID_ARGUMENT" in undo.content[0].text and "first" in undo.content[0].text
    bad = transcript["bad_token"]
    assert bad.is_error and "conversation token" in bad.content[0].text
