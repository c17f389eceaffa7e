"""The MCP tools' JSON schemas: each input and output schema is a valid JSON Schema (2020-12, the one MCP
names), real answers from a real nudge server validate against their output schema, and the input schemas
take the arguments the descriptions promise and refuse the ones they rule out."""

from __future__ import annotations

import anyio
import jsonschema
import pytest
from mcp import Client

from clients.mcp.config import McpConfig
from clients.mcp.server import build

CALLS = {
    "info": {},
    "adjust": {"trajectory": "example", "feedback": "reach higher", "record": False},
    "adjust_turn": {"trajectory": "example", "domain": "nav2d", "feedback": "move 1 up", "record": False},
    "describe": {"before": "example", "after": "example_after", "record": False},
    "extrapolate": {"feedback": "move right", "lambdas": [0, 1, 2]},
}
"""One real call per tool, with the arguments an agent would send."""


@pytest.fixture(scope="module")
def listed(server):
    """(tools by name, each tool's answer to its CALLS entry), in process over the SDK's in-memory client."""
    async def main():
        async with Client(build(McpConfig(target=server.address, timeout=60))) as c:
            tools = {t.name: t for t in (await c.list_tools()).tools}
            return tools, {name: await c.call_tool(name, args) for name, args in CALLS.items()}
    return anyio.run(main)


def test_every_schema_is_a_valid_json_schema(listed):
    tools, _ = listed
    assert set(tools) == set(CALLS)
    for t in tools.values():
        jsonschema.Draft202012Validator.check_schema(t.input_schema)
        jsonschema.Draft202012Validator.check_schema(t.output_schema)


def test_real_answers_validate_against_their_output_schema(listed):
    tools, answers = listed
    for name, r in answers.items():
        assert not r.is_error, (name, r.content)
        jsonschema.Draft202012Validator(tools[name].output_schema).validate(r.structured_content)


def _valid(schema: dict, args: dict) -> bool:
    return jsonschema.Draft202012Validator(schema).is_valid(args)


def test_input_schemas_take_what_the_descriptions_promise(listed):
    tools, _ = listed
    adjust = tools["adjust"].input_schema
    for args in ({}, {"feedback": "reach higher"}, {"trajectory": "example_after", "ask": {"dx": -2, "dy": 0}},
                 {"trajectory": [[0.1, 0.2, 0.0, 0.0]] * 3, "feedback": "move left", "domain": "reacher"},
                 {"ask": {"dx": 1, "dy": 1, "sized": False, "steps": 0.5}, "verify": False, "strict": True},
                 {"feedback": "reach higher", "decoding": "plain"}):
        assert _valid(adjust, args), args
    for args in ({"trajectory": "somewhere"}, {"trajectory": [1.0, 2.0]}, {"ask": {"dx": "two"}},
                 {"ask": {"dx": 1, "dz": 2}}, {"verify": "yes"}, {"decoding": "sideways"}):
        assert not _valid(adjust, args), args
    assert _valid(tools["extrapolate"].input_schema, {"lambdas": [0, 0.5, 1]})
    assert not _valid(tools["extrapolate"].input_schema, {"lambdas": []})
    assert _valid(tools["describe"].input_schema, {"before": [[0.0, 0.0]], "after": "example"})


def test_arguments_outside_the_schema_are_tool_errors_naming_the_field(server):
    async def main():
        async with Client(build(McpConfig(target=server.address, timeout=60))) as c:
            return await c.call_tool("adjust", {"trajectory": "somewhere", "feedback": "reach higher"})
    r = anyio.run(main)
    assert r.is_error and "trajectory" in r.content[0].text and "Traceback" not in r.content[0].text
