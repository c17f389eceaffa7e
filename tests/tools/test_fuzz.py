"""The bounded fuzz run: a few hundred structured and byte-level mutations over every RPC
against a real server process, 0 INTERNAL, 0 UNKNOWN, the server still SERVING (tools/fuzz.py runs the
10,000 of the target)."""

from __future__ import annotations

from tools.fuzz import METHODS, FuzzConfig, run


def test_bounded_fuzz_run(artifacts):
    out = run(FuzzConfig(artifacts=artifacts, requests=400, warmup=50, in_flight=4, seed=1))
    codes = out["codes"]
    assert sum(codes.values()) == 400 and sum(out["warmup_codes"].values()) == 50
    assert "INTERNAL" not in codes and "UNKNOWN" not in codes and "INTERNAL" not in out["warmup_codes"], codes
    assert out["server_alive"] and out["internal_errors_logged"] == 0 and out["tracebacks_logged"] == 0
    # every RPC was reached, and both kinds of answer came back
    assert set(out["by_method"]) == set(METHODS) and all(out["by_method"].values())
    assert codes.get("OK", 0) > 0 and codes.get("INVALID_ARGUMENT", 0) > 0


def test_fuzz_cli_smoke(artifacts, capsys):
    import json

    from tools.fuzz import main

    assert main(["--artifacts", str(artifacts), "--requests", "20", "--warmup", "5", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["ok"] and sum(out["codes"].values()) == 20
    assert not out["rss_judged"]  # 5 warm-up requests: the growth would be the first large messages
