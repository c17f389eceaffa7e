"""Writes docs/mcp.md: the MCP server's tools with their schemas, and one real session with it, every request
and response as the JSON that crossed the pipe.

    python -m tools.mcp_transcript                              # serves artifacts/ itself -> docs/mcp.md
    python -m tools.mcp_transcript --target 127.0.0.1:50051 --docs docs

A nudge server runs over ``--artifacts`` on a free loopback port (``tools.server_process``) unless
``--target`` names one; ``python -m clients.mcp`` runs as a child and is spoken to over stdio as raw
JSON-RPC (``tools.mcp_stdio``). The document shows each message whole except where it says so: arrays past
a few rows, base64 past a few characters and the text copy of an answer's structuredContent are elided.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

from tools.mcp_stdio import StdioSession
from tools.server_process import ROOT, ServerProcess

CALLS = [
    ("tools/call", {"name": "adjust", "arguments": {"trajectory": "example", "feedback": "reach higher"}}),
    ("tools/call", {"name": "adjust", "arguments": {"trajectory": "example", "ask": {"dx": -2, "dy": 0}}}),
    ("tools/call", {"name": "describe", "arguments": {}}),
    ("tools/call", {"name": "adjust", "arguments": {"trajectory": "example", "feedback": "make it better"}}),
    ("tools/call", {"name": "extrapolate", "arguments": {"feedback": "move right", "lambdas": [0, 1, 2],
                                                         "verify": True}}),
]
"""The session after initialize and tools/list: what an agent would do first, a refusal included."""
TURNS = [{"trajectory": "example", "feedback": "move 3 cm left", "record": False},
         {"feedback": "a bit more", "record": False}]
"""Then a conversation of two turns (adjust_turn), the second referring to the first."""


@dataclass(frozen=True)
class TranscriptConfig:
    # the trained models the nudge server serves (ignored with --target)
    artifacts: Path = ROOT / "artifacts"
    # a running nudge server instead of one started here
    target: str | None = None
    # where mcp.md is written
    docs: Path = ROOT / "docs"
    # rows of an array shown before the rest is elided
    rows: int = 2
    # characters of a string (base64, text copies) shown before the rest is elided
    chars: int = 400

    def validate(self) -> "TranscriptConfig":
        problems = []
        if self.target is None and not (self.artifacts / "reacher").is_dir():
            problems.append(f"--artifacts {self.artifacts} holds no reacher/ model; train with "
                            f"`python -m training all` or pass --target HOST:PORT")
        if not self.docs.is_dir():
            problems.append(f"--docs {self.docs} is not a directory")
        if self.rows < 1 or self.chars < 40:
            problems.append(f"--rows {self.rows} / --chars {self.chars}; expected at least 1 / 40")
        if problems:
            raise ValueError("; ".join(problems))
        return self


def record_session(target: str, log: Path) -> list[tuple[dict, dict | None]]:
    """Every exchange of one session with ``python -m clients.mcp --target TARGET``."""
    with StdioSession([sys.executable, "-m", "clients.mcp", "--target", target], cwd=ROOT, stderr=log) as s:
        s.initialize()
        s.request("tools/list")
        s.request("resources/templates/list")
        answers = [s.request(method, params) for method, params in CALLS]
        # a conversation: the second turn passes back the first answer's `conversation` string
        first = s.request("tools/call", {"name": "adjust_turn", "arguments": TURNS[0]})
        token = first.get("result", {}).get("structuredContent", {}).get("conversation")
        if token:
            s.request("tools/call", {"name": "adjust_turn", "arguments": {**TURNS[1], "conversation": token}})
        recording = answers[0].get("result", {}).get("structuredContent", {}).get("recording")
        if recording:
            s.request("resources/read", {"uri": recording["uri"]})
        return s.exchanges


# ---- rendering -----------------------------------------------------------------------------------------

def elide(value, cfg: TranscriptConfig):
    """``value`` as shown in the document: long arrays and strings cut, saying how much was cut."""
    if isinstance(value, list) and len(value) > cfg.rows + 1 and all(isinstance(v, list) for v in value):
        return [elide(v, cfg) for v in value[:cfg.rows]] + [f"... {len(value) - cfg.rows} more rows elided here"]
    if isinstance(value, list):
        return [elide(v, cfg) for v in value]
    if isinstance(value, dict):
        return {k: elide(v, cfg) for k, v in value.items()}
    if isinstance(value, str) and len(value) > cfg.chars:
        return value[:cfg.chars // 4] + f"... ({len(value)} characters; the rest elided here)"
    return value


def _json(value) -> str:
    return "```json\n" + json.dumps(value, indent=2, ensure_ascii=False) + "\n```"


def tools_section(tools: list[dict]) -> list[str]:
    out = ["## Tools", ""]
    for t in tools:
        out += [f"### `{t['name']}`: {t.get('title', '')}", "", t["description"], "",
                "<details><summary>input schema</summary>", "", _json(t["inputSchema"]), "", "</details>", "",
                "<details><summary>output schema</summary>", "", _json(t["outputSchema"]), "", "</details>", ""]
    return out


def transcript_section(exchanges, cfg: TranscriptConfig) -> list[str]:
    out = ["## A recorded session", "",
           "Recorded by `python -m tools.mcp_transcript` over stdio, as raw JSON-RPC lines. Elided in this "
           "document only (each place says so): array rows past the first "
           f"{cfg.rows}, strings past {cfg.chars} characters (the text copy of each structuredContent, "
           "the recording's base64), and the tool list (its schemas are above).", ""]
    for request, response in exchanges:
        out += [f"**→ {request['method']}**", "", _json(elide(request, cfg)), ""]
        if response is None:
            continue
        if request["method"] == "tools/list":
            response = {**response, "result": {"tools": [f"{t['name']}: (its schemas are above)"
                                                         for t in response["result"]["tools"]]}}
        out += ["**←**", "", _json(elide(response, cfg)), ""]
    return out


INTRO = """# nudge over the Model Context Protocol

`python -m clients.mcp --target HOST:PORT` is an MCP server for language-model agents, a client of the
nudge gRPC service like `clients/cli.py`. It speaks stdio by default (an MCP client spawns it) and streamable
HTTP with `--http PORT` (at `http://127.0.0.1:PORT/mcp`; `--host` for another address). TLS and the bearer
token are the CLI's: `--tls-ca`, `--tls-cert`/`--tls-key`, `--token-file`, or `NUDGE_TARGET`,
`NUDGE_TLS_CA`, `NUDGE_TLS_CERT`, `NUDGE_TLS_KEY`, `NUDGE_TOKEN_FILE`, `NUDGE_TOKEN`. The configuration
snippet for an MCP client is in the README.

- **Tools** (below) take typed arguments and answer with `structuredContent` that validates against their
  `outputSchema`, plus a one-line summary and the same JSON as text. Every change is in the domain's display
  unit (reacher cm, nav2d cells).
- **Errors**: a request the service refuses (INVALID_ARGUMENT and the rest) is a tool result with
  `isError: true` whose text is `CODE: the service's message` and what to do next; never a traceback.
  Arguments outside the input schema are refused the same way, naming the field.
- **Resources**: `nudge://recordings/NAME` is the Rerun recording of a call (`recording.uri` in an answer),
  fetched from the service through FetchRecording; `nudge://arrays/ID` holds an array too large to come
  inline (`--inline-values`, 4096 numbers by default).
- **Conversations**: `adjust_turn` reads feedback against the earlier turns ("a bit more", "undo", "no, I
  meant left"); each answer's `conversation` string carries the whole history, and the next turn passes it
  back unchanged (the service keeps nothing between calls).

Regenerate this file with `python -m tools.mcp_transcript` (it serves `artifacts/` itself).
"""


def render(exchanges, cfg: TranscriptConfig) -> str:
    tools = next(r["result"]["tools"] for q, r in exchanges if q["method"] == "tools/list")
    return "\n".join([INTRO, *tools_section(tools), *transcript_section(exchanges, cfg)]).rstrip() + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    c = TranscriptConfig()
    ap.add_argument("--artifacts", type=Path, default=c.artifacts, help=f"models to serve (default {c.artifacts})")
    ap.add_argument("--target", default=c.target, help="a running nudge server instead (host:port)")
    ap.add_argument("--docs", type=Path, default=c.docs, help=f"where mcp.md goes (default {c.docs})")
    ap.add_argument("--rows", type=int, default=c.rows, help=f"array rows shown (default {c.rows})")
    ap.add_argument("--chars", type=int, default=c.chars, help=f"string characters shown (default {c.chars})")
    args = ap.parse_args(argv)
    try:
        cfg = TranscriptConfig(args.artifacts, args.target, args.docs, args.rows, args.chars).validate()
    except ValueError as e:
        ap.error(str(e))
    with tempfile.TemporaryDirectory(prefix="nudge-mcp-transcript-") as tmp:
        log = Path(tmp) / "mcp.log"
        if cfg.target:
            exchanges = record_session(cfg.target, log)
        else:
            with ServerProcess(cfg.artifacts, Path(tmp) / "recordings") as server:
                exchanges = record_session(server.target, log)
    path = cfg.docs / "mcp.md"
    path.write_text(render(exchanges, cfg))
    print(f"wrote {path} ({len(exchanges)} messages)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
