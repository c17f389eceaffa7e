"""Every flag of ``python -m service`` can come from NUDGE_<FLAG>; the command line wins; bad values name
the variable."""

from __future__ import annotations

import subprocess
import sys

import pytest

from service.__main__ import parse_args, parser
from service.ops.envflags import apply_env, env_name


def test_names_are_upper_snake():
    assert env_name("--max-connection-age-s") == "NUDGE_MAX_CONNECTION_AGE_S"
    assert env_name("--no-call-log") == "NUDGE_NO_CALL_LOG"


def test_env_sets_defaults_and_the_command_line_wins(monkeypatch):
    monkeypatch.setenv("NUDGE_MAX_BATCH", "7")
    monkeypatch.setenv("NUDGE_THREADS", "3")
    monkeypatch.setenv("NUDGE_NO_CALL_LOG", "true")
    monkeypatch.setenv("NUDGE_RECORD_ALL", "0")
    monkeypatch.setenv("NUDGE_GRACE", "2.5")
    c = parse_args(["--threads", "5"])
    assert (c.max_batch, c.threads, c.log_calls, c.record_all, c.grace_s) == (7, 5, False, False, 2.5)


def test_every_flag_has_a_variable():
    p = parser()
    env = {env_name(o): str(next(iter(a.choices))) if a.choices else "1"
           for a in p._actions for o in a.option_strings[:1] if o.startswith("--") and o != "--help"}
    used = apply_env(parser(), env)
    assert set(used) == set(env) and "NUDGE_METRICS_PORT" in used and "NUDGE_WORKERS" in used


@pytest.mark.parametrize("name, value, needle", [
    ("NUDGE_MAX_BATCH", "many", "NUDGE_MAX_BATCH='many' is not a valid --max-batch"),
    ("NUDGE_RECORD_ALL", "perhaps", "NUDGE_RECORD_ALL='perhaps'; expected one of"),
    ("NUDGE_THREADS", "0", "threads is 0; expected 1..256"),
])
def test_bad_values_name_the_variable(name, value, needle):
    r = subprocess.run([sys.executable, "-m", "service", "--port", "0"],
                       env={"PATH": "/usr/bin:/bin", name: value}, capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and needle in r.stderr and "Traceback" not in r.stderr


def test_a_misspelled_variable_is_named_not_silently_ignored():
    from service.ops.envflags import unknown

    env = {"NUDGE_MAX_BACTH": "8", "NUDGE_MAX_BATCH": "8", "NUDGE_TOKEN": "t", "HOME": "/root"}
    assert unknown(parser(), env, others=("NUDGE_TOKEN",)) == ["NUDGE_MAX_BACTH"]
    r = subprocess.run([sys.executable, "-m", "service", "--help"], capture_output=True, text=True, timeout=60,
                       env={"PATH": "/usr/bin:/bin", "NUDGE_MAX_BACTH": "8"})
    assert r.returncode == 0 and "warning: NUDGE_MAX_BACTH is set but names no flag" in r.stderr
