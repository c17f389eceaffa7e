"""Flags from the environment: every ``--some-flag`` of a parser is also read from ``NUDGE_SOME_FLAG``.

A set variable becomes the flag's default, so the command line still wins over the environment, and
``--help`` shows the value in force. Switches (``store_true``/``store_false``, ``--x/--no-x``) take
1/true/yes/on or 0/false/no/off; a value that does not parse is an error naming the variable.
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Mapping

PREFIX = "NUDGE_"
_TRUE, _FALSE = ("1", "true", "yes", "on"), ("0", "false", "no", "off", "")


def env_name(option: str, prefix: str = PREFIX) -> str:
    """``--max-batch`` -> ``NUDGE_MAX_BATCH``."""
    return prefix + option.lstrip("-").upper().replace("-", "_")


def _switch(name: str, raw: str) -> bool:
    v = raw.strip().lower()
    if v in _TRUE:
        return True
    if v in _FALSE:
        return False
    raise ValueError(f"{name}={raw!r}; expected one of {_TRUE + _FALSE[:-1]}")


def apply_env(parser: argparse.ArgumentParser, environ: Mapping[str, str] | None = None,
              prefix: str = PREFIX) -> dict[str, str]:
    """Set the defaults of ``parser`` from ``environ`` (default: os.environ); returns {variable: value} used.
    A value that does not parse calls ``parser.error`` (exit 2) naming the variable."""
    environ = os.environ if environ is None else environ
    used = {}
    for action in parser._actions:  # argparse has no public list of its actions
        longs = [o for o in action.option_strings if o.startswith("--")]
        if not longs or isinstance(action, (argparse._HelpAction, argparse._VersionAction)):
            continue
        name = env_name(longs[0], prefix)
        if name not in environ:
            continue
        raw = environ[name]
        try:
            if isinstance(action, argparse.BooleanOptionalAction):
                value = _switch(name, raw)
            elif isinstance(action, (argparse._StoreTrueAction, argparse._StoreFalseAction)):
                value = action.const if _switch(name, raw) else action.default
            elif action.nargs not in (None, "?"):
                value = [action.type(v) if action.type else v for v in raw.split()]
            else:
                value = action.type(raw) if action.type else raw
                if action.choices is not None and value not in action.choices:
                    raise ValueError(f"{name}={raw!r}; expected one of {list(action.choices)}")
        except (TypeError, ValueError, argparse.ArgumentTypeError) as e:
            msg = str(e)
            parser.error(msg if msg.startswith(name) else f"{name}={raw!r} is not a valid {longs[0]}: {msg}")
        parser.set_defaults(**{action.dest: value})
        used[name] = raw
    return used


def unknown(parser: argparse.ArgumentParser, environ: Mapping[str, str] | None = None,
            others: tuple[str, ...] = (), prefix: str = PREFIX) -> list[str]:
    """``NUDGE_*`` variables that name no flag of ``parser`` (nor one of ``others``, variables read
    elsewhere): a misspelled ``NUDGE_MAX_BACTH`` would otherwise be ignored without a word."""
    environ = os.environ if environ is None else environ
    known = {env_name(o, prefix) for a in parser._actions for o in a.option_strings if o.startswith("--")}
    return sorted(n for n in environ if n.startswith(prefix) and n not in known and n not in others)
