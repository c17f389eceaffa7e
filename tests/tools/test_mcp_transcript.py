"""tools/mcp_transcript.py: one raw JSON-RPC session over stdio with ``python -m clients.mcp`` against a
real server, and the document made of it (what it elides, it says)."""

from __future__ import annotations

from tools.mcp_transcript import TranscriptConfig, elide, record_session, render


def test_a_session_is_recorded_message_by_message_and_rendered(server, tmp_path):
    exchanges = record_session(server.address, tmp_path / "mcp.log")
    methods = [q["method"] for q, _ in exchanges]
    assert methods[:4] == ["initialize", "notifications/initialized", "tools/list", "resources/templates/list"]
    assert methods.count("tools/call") == 7 and methods[-1] == "resources/read"  # 5 calls and two turns
    calls = [(q["params"], r["result"]) for q, r in exchanges if q["method"] == "tools/call"]
    turns = [result for params, result in calls if params["name"] == "adjust_turn"]
    assert [t["structuredContent"]["turn"]["number"] for t in turns] == [1, 2]
    refused = [result for params, result in calls if params["arguments"].get("feedback") == "make it better"]
    assert refused[0]["isError"] is True and refused[0]["content"][0]["text"].startswith("INVALID_ARGUMENT: ")
    doc = render(exchanges, TranscriptConfig(docs=tmp_path))
    for name in ("info", "adjust", "adjust_turn", "describe", "extrapolate"):
        assert f"### `{name}`" in doc
    assert doc.count("**→ tools/call**") == 7 and "more rows elided here" in doc


def test_elide_says_what_it_cut():
    cfg = TranscriptConfig(rows=2, chars=40)
    assert elide([[1], [2], [3], [4]], cfg) == [[1], [2], "... 2 more rows elided here"]
    assert elide([[1], [2], [3]], cfg) == [[1], [2], [3]]  # one row more is shown, not elided
    assert elide("x" * 50, cfg) == "x" * 10 + "... (50 characters; the rest elided here)"
    assert elide({"a": [1, 2, 3, 4, 5]}, cfg) == {"a": [1, 2, 3, 4, 5]}  # flat lists are numbers, kept
