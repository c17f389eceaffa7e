"""The README a newcomer follows: every file its commands name exists (or setup makes it, or the command
writes it), it quotes no metric (the numbers live in docs/results.md), and deploy/up.sh's hints follow PORT."""

from __future__ import annotations

import re
import shlex
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
README = (REPO / "README.md").read_text()
WRITES = ("--save", "--out", "--docs")
"""Options whose value is a file or directory the command writes, not one that must exist."""
FILE = re.compile(r"\.(npy|json|rrd|py|sh|md)$")
NUMBER = re.compile(r"(?<![\w.])\d+\.\d{2,}(?![\w.])")


def commands() -> list[list[str]]:
    """Each command line of the README's bash blocks, as words, comments dropped."""
    out = []
    for block in re.findall(r"```bash\n(.*?)```", README, flags=re.S):
        for line in block.splitlines():
            words = shlex.split(line, comments=True)
            if words:
                out.append(words)
    return out


def test_readme_commands_name_existing_files():
    venv_bin = Path(sys.executable).parent
    # files an earlier command writes (`--save adjust.rrd`, then `rerun adjust.rrd`)
    written = {w for words in commands() for before, w in zip(words, words[1:]) if before in WRITES}
    missing = []
    for words in commands():
        for before, word in zip([""] + words, words):
            named = "/" in word or FILE.search(word)
            if (before in WRITES or word in written or not named or word.startswith(("http", "rerun+"))
                    or ":" in word):
                continue
            if word.startswith(".venv/bin/"):  # made by deploy/setup.sh: the suite runs in such a venv
                ok = (venv_bin / word.removeprefix(".venv/bin/")).exists()
            else:
                ok = (REPO / word).exists()
            if not ok:
                missing.append(f"{word} (in: {' '.join(words)})")
    assert commands() and not missing, "README commands name files that do not exist:\n" + "\n".join(missing)


def test_readme_quotes_no_metric():
    """A number with two or more decimals in the README is a measurement (0.274 drifted from the 0.298
    a fresh run wrote): it may only be a version pinned in pyproject.toml."""
    versions = set(NUMBER.findall((REPO / "pyproject.toml").read_text()))
    quoted = set(NUMBER.findall(README)) - versions
    assert not quoted, f"the README quotes {sorted(quoted)}; point to docs/results.md instead"


def test_up_hints_follow_port():
    lines = [line for line in (REPO / "deploy" / "up.sh").read_text().splitlines() if line.lstrip().startswith("echo")]
    assert lines and not [line for line in lines if "50051" in line], "deploy/up.sh prints a fixed port"
    assert any("cli.py $T" in line for line in lines) and 'T="--target 127.0.0.1:$PORT"' in \
        (REPO / "deploy" / "up.sh").read_text()


def test_readme_commands_run_in_the_venv():
    """A bare `python` outside the venv lacks the dependencies (setup installs them into .venv/ only)."""
    bare = [" ".join(w) for w in commands() if w[0] in ("python", "python3", "pip", "rerun")]
    assert not bare, f"use .venv/bin/...: {bare}"


def test_readme_links_and_pictures_exist():
    links = [t for t in re.findall(r"\]\(([^)#\s]+)\)", README) if not t.startswith(("http:", "https:"))]
    assert links and not [t for t in links if not (REPO / t).exists()]
