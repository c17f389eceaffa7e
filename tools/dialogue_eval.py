"""Conversations end to end: scripted correction dialogues, each turn read against the earlier ones and
verified, scored on where the conversation stands after every turn (prints a table; ``--docs`` writes
docs/conversations.md and .json).

    python -m tools.dialogue_eval                          # artifacts/, held-out dialogues, in process
    python -m tools.dialogue_eval --split tune --starts 3
    python -m tools.dialogue_eval --target 127.0.0.1:50051 # the same through client.session(...).adjust(...)
    python -m tools.dialogue_eval --docs docs

The dialogues are ``training/data/dialogues/dialogues_<split>.jsonl`` (written blind from the semantics
table of :mod:`nudge.text.turns`): each turn's text, its kind, and the expected total change since the start
after it (display units), or "refuse". Every dialogue runs from ``--starts`` start behaviours (the domain's
built-in example first, then the generalization report's test episodes), verified, and a turn is scored by
its executed behaviour's final position against the start's:

* **reacher:** within 45° of the expected total and within the sized tolerance of its length (15%, at least
  0.5 cm; an expected total of no change: within that tolerance of the start);
* **nav2d:** the exact cells.

A turn that should be refused is right when refused (and leaves the conversation as it was); one that
should run is wrong when refused. A turn whose change leaves the workspace from that start (the realization
says so) is counted apart, not scored, and so are the rest of its dialogue's turns from that start.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections import Counter, defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from nudge.errors import InvalidInput

REPO = Path(__file__).resolve().parents[1]
DIALOGUES = REPO / "training" / "data" / "dialogues"
ANGLE_DEG = 45.0
"""Largest angle between the measured and the expected total that counts as the right direction."""


@dataclass(frozen=True)
class Config:
    # the exported models (and artifacts/text, the sentence encoder)
    artifacts: Path = Path("artifacts")
    # which dialogues: "heldout" (the default) or "tune"
    split: str = "heldout"
    # start behaviours per dialogue (the domain's example first, then test episodes)
    starts: int = 2
    # seed of the test episodes
    seed: int = 0
    # a running server (host:port): score through clients.session instead of in process
    target: str | None = None
    # where to write conversations.md and .json; None prints only
    docs: Path | None = None

    def __post_init__(self):
        if self.split not in ("heldout", "tune"):
            raise ValueError(f"split must be 'heldout' or 'tune', got {self.split!r}")
        if not 1 <= self.starts <= 50:
            raise ValueError(f"starts must be 1..50, got {self.starts}")


def load(split: str) -> list[dict]:
    lines = (DIALOGUES / f"dialogues_{split}.jsonl").read_text().splitlines()
    return [json.loads(line) for line in lines if line.strip()]


def starts_of(domain: str, n: int, seed: int) -> list[np.ndarray]:
    from clients.examples import example_trajectory
    from tools.ask_eval import starts_of as episodes

    out = [example_trajectory(domain).astype(np.float32)]
    return out + (episodes(domain, n - 1, seed) if n > 1 else [])


def right(domain, start: np.ndarray, executed: np.ndarray, expect) -> tuple[bool, float, float]:
    """Whether ``executed`` ends where the expected total says -> (ok, measured length, angle or nan)."""
    from nudge.judging import length_tolerance

    change = (domain.reference_final(executed) - domain.reference_final(start)) * domain.display_scale
    want = np.asarray(expect, np.float64)
    if domain.sized_moves:
        return bool((np.rint(change) == want).all()), float(np.hypot(*change)), float("nan")
    tol = length_tolerance(domain, float(np.hypot(*want)) / domain.display_scale) * domain.display_scale
    size, asked = float(np.hypot(*change)), float(np.hypot(*want))
    if asked < 1e-9:
        return size <= tol, size, float("nan")
    cos = float(change @ want) / (size * asked) if size > 0 else -1.0
    angle = math.degrees(math.acos(max(-1.0, min(1.0, cos))))
    return angle <= ANGLE_DEG and abs(size - asked) <= tol, size, angle


class InProcess:
    """Turns through the service's core (service.turns over the exported models)."""

    def __init__(self, artifacts: Path):
        from tools.feedback_eval import engine_for

        self.engine = engine_for(artifacts)

    def begin(self, domain: str, start: np.ndarray):
        from nudge.conversation import Conversation

        return {"domain": domain, "conv": Conversation(start, ()), "current": start}

    def turn(self, state, text: str):
        """-> (executed, limit) or raises InvalidInput."""
        from nudge.conversation import Conversation
        from service.turns import take_turn

        s = self.engine.served_for(state["domain"])
        out = take_turn(self.engine, s, state["current"], text, state["conv"], verify=True)
        state["conv"] = Conversation(state["conv"].start, state["conv"].turns + (out.turn,))
        state["current"] = out.turn.executed
        return out.turn.executed, _limit(out.realization, out.verification)


class OverTheWire:
    """Turns through ``client.session(...).adjust(...)`` against a running server."""

    def __init__(self, target: str):
        from clients.client import NudgeClient

        self.client = NudgeClient(target, timeout=60.0)

    def begin(self, domain: str, start: np.ndarray):
        return self.client.session(start, domain=domain, verify=True)

    def turn(self, session, text: str):
        from clients.client import NudgeClientError

        try:
            r = session.adjust(text)
        except NudgeClientError as e:
            if e.code.name == "INVALID_ARGUMENT":
                raise InvalidInput(e.details) from None
            raise
        return session.trajectory, _limit(r.realization, r.verification)


def _limit(realization, verification) -> str:
    if realization is not None and realization.limit:
        return realization.limit
    return getattr(verification, "limit", "") or ""


def evaluate(cfg: Config) -> dict:
    from nudge.domains import get_domain

    runner = OverTheWire(cfg.target) if cfg.target else InProcess(cfg.artifacts)
    dialogues = load(cfg.split)
    per_kind: dict[tuple[str, str], Counter] = defaultdict(Counter)
    misses = []
    starts = {d: starts_of(d, cfg.starts, cfg.seed) for d in {x["domain"] for x in dialogues}}
    for dlg in dialogues:
        domain = get_domain(dlg["domain"])
        for k, start in enumerate(starts[dlg["domain"]]):
            state = runner.begin(dlg["domain"], start)
            beyond = False
            for t in dlg["turns"]:
                c = per_kind[(dlg["domain"], t["kind"])]
                c["turns"] += 1
                if beyond:  # an earlier turn left the workspace: the rest has nothing to be scored against
                    c["beyond_workspace"] += 1
                    continue
                try:
                    executed, limit = runner.turn(state, t["say"])
                except InvalidInput as e:
                    ok = t["expect"] == "refuse"
                    c["right" if ok else "refused"] += 1
                    if not ok:
                        misses.append(f"{dlg['id']}@{k} {t['say']!r}: refused: {str(e)[:100]}")
                    continue
                if t["expect"] == "refuse":
                    c["executed_not_refused"] += 1
                    misses.append(f"{dlg['id']}@{k} {t['say']!r}: executed, should be refused")
                    continue
                if limit:
                    c["beyond_workspace"] += 1
                    beyond = True
                    continue
                ok, size, angle = right(domain, start, executed, t["expect"])
                c["right" if ok else "wrong"] += 1
                if not ok:
                    got = (domain.reference_final(executed) - domain.reference_final(start)) * domain.display_scale
                    misses.append(f"{dlg['id']}@{k} {t['say']!r}: expected {t['expect']}, got "
                                  f"[{got[0]:.2f}, {got[1]:.2f}] (angle {angle:.0f}°)")
    out = {"split": cfg.split, "starts": cfg.starts, "dialogues": len(dialogues),
           "through": "client.session" if cfg.target else "in process", "per_kind": {}, "domains": {}}
    for (dom, kind), c in sorted(per_kind.items()):
        out["per_kind"][f"{dom}/{kind}"] = dict(c)
    for dom in sorted({d for d, _ in per_kind}):
        t = Counter()
        for (d, _), c in per_kind.items():
            if d == dom:
                t.update(c)
        scored = t["turns"] - t["beyond_workspace"]
        out["domains"][dom] = {**dict(t), "scored": scored, "rate": round(t["right"] / scored, 4) if scored else None}
    out["misses"] = misses[:60]
    return out


def table(r: dict) -> str:
    lines = [f"Dialogues: {r['dialogues']} ({r['split']}), each from {r['starts']} start behaviour(s), "
             f"{r['through']}.", "", "| domain | turns | scored | right | wrong | refused | executed, should refuse "
             "| beyond workspace | rate |", "|---|---|---|---|---|---|---|---|---|"]
    for dom, t in r["domains"].items():
        lines.append(f"| {dom} | {t['turns']} | {t['scored']} | {t.get('right', 0)} | {t.get('wrong', 0)} | "
                     f"{t.get('refused', 0)} | {t.get('executed_not_refused', 0)} | {t.get('beyond_workspace', 0)} | "
                     f"{100 * t['rate']:.1f}% |")
    lines += ["", "| domain/kind | turns | right | wrong | refused | beyond workspace |", "|---|---|---|---|---|---|"]
    for key, c in r["per_kind"].items():
        lines.append(f"| {key} | {c['turns']} | {c.get('right', 0)} | {c.get('wrong', 0)} | "
                     f"{c.get('refused', 0) + c.get('executed_not_refused', 0)} | {c.get('beyond_workspace', 0)} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--artifacts", type=Path, default=Config.artifacts)
    p.add_argument("--split", default=Config.split, choices=("heldout", "tune"))
    p.add_argument("--starts", type=int, default=Config.starts)
    p.add_argument("--seed", type=int, default=Config.seed)
    p.add_argument("--target", help="score through client.session against this server (host:port)")
    p.add_argument("--docs", type=Path, help="write conversations.md and conversations.json here")
    a = p.parse_args(argv)
    try:
        cfg = Config(a.artifacts, a.split, a.starts, a.seed, a.target, a.docs)
    except ValueError as e:
        p.error(str(e))
    r = evaluate(cfg)
    text = table(r)
    print(text)
    for m in r["misses"]:
        print("  miss:", m)
    if cfg.docs is not None:
        cfg.docs.mkdir(parents=True, exist_ok=True)
        (cfg.docs / "conversations.json").write_text(json.dumps(r, indent=1) + "\n")
        (cfg.docs / "conversations.md").write_text(doc(text))
    return 0


def doc(table_text: str) -> str:
    """docs/conversations.md: what each kind of turn means (nudge.text.turns' own table) and the figures."""
    import nudge.text.turns as turns

    semantics = turns.__doc__.split("\n\n", 1)[1].split("\nPure:")[0].strip()
    return f"""# Conversations: corrections in turns

A request may carry its conversation's earlier turns (`AdjustRequest.conversation`; `client.session(...)`,
`cli.py adjust --session FILE`); the server keeps nothing between calls. Each turn's words are read against
the turns before it (`nudge/text/turns.py`), executed from where the last turn left the robot and verified
(`service/turns.py`); a sized turn aims at the conversation's total.

## What a turn means

{semantics}

## How dialogues fare

Each turn of a scripted dialogue is scored on where the conversation stands after it (the rule is in
`tools/dialogue_eval.py`'s docstring). The dialogues, `training/data/dialogues/`, were written blind from the
table above (tune and held-out by different wordings). Made by `python -m tools.dialogue_eval --docs docs`.

{table_text}
"""

if __name__ == "__main__":
    sys.exit(main())
