"""Mutation testing of the rule modules: mutmut 3 on each module against its fast unit tests, survivors listed.

    python -m tools.mutate                       # every module of TARGETS, one after another
    python -m tools.mutate judging anchoring     # some of them
    python -m tools.mutate --workers 2 --out /tmp/mutation
    python -m tools.mutate rules --again /tmp/mutation/summary.json --out /tmp/mutation2   # its survivors only

For each module the repository is copied into a scratch directory (the work tree is never touched), the
module's ``functools.lru_cache`` decorators are moved below their functions there (mutmut 3 leaves decorated
functions unmutated, and the cached ones are the rules' core: ``anchoring.operator``, ``judging.asked_step``),
and ``mutmut run`` mutates that module only, running the tests named in TARGETS. Not in the default suite:
it takes minutes (docs/mutation.md has the figures and the survivors of the last run).

Each mutant's verdict is mutmut's: killed (a test failed), timeout (counted as killed: the mutant hangs a
rule), survived (every test passed), no tests (no selected test runs the mutated function: a survivor too).
The score is killed / generated. Survivors' diffs are written to ``<out>/<module>.survivors.txt``.
"""

from __future__ import annotations

import argparse
import ast
import fnmatch
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
COPIED = ("nudge", "service", "tests", "tools", "clients", "pyproject.toml")
"""What a scratch copy holds: the packages the tests import, the tests, and the pytest configuration."""


@dataclass(frozen=True)
class Target:
    # the module's file, relative to the repository
    source: str
    # the fast unit tests that judge its mutants (no server, no training)
    tests: tuple[str, ...]
    # the functions mutated, as mutmut names them ("nudge.text.rules.x_edit_distance*"); empty: all of them
    functions: tuple[str, ...] = ()


TARGETS = {
    "judging": Target("nudge/judging.py", ("tests/nudge/test_judging.py", "tests/nudge/test_judging_asks.py")),
    "anchoring": Target("nudge/anchoring.py", ("tests/nudge/test_anchoring.py",
                                               "tests/nudge/test_anchoring_closed_form.py")),
    "familiarity": Target("nudge/familiarity.py", ("tests/nudge/test_familiarity.py",
                                                   "tests/nudge/test_familiarity_flag.py")),
    "manifest": Target("nudge/manifest.py", ("tests/nudge/test_manifest.py",)),
    "wire": Target("nudge/wire.py", ("tests/nudge/test_wire.py",)),
    "admission": Target("service/ops/admission.py", ("tests/service/ops/test_admission_bounds.py",)),
    "sizes": Target("nudge/text/sizes.py", ("tests/nudge/text/test_rules.py", "tests/nudge/text/test_rules_bounds.py")),
    # the free-text reader's rules as a whole, against its fast tests (the 3600-text grammar corpus,
    # tests/nudge/text/test_reader_grammar_regression.py, takes ~20 s a run: hours over every mutant)
    "rules": Target("nudge/text/rules.py", ("tests/nudge/text/test_rules.py", "tests/nudge/text/test_rules_bounds.py",
                                            "tests/nudge/text/test_asks_reading.py", "tests/nudge/text/test_turns.py",
                                            "tests/nudge/text/test_rules_clauses.py",
                                            "tests/nudge/text/test_rules_reading.py",
                                            "tests/nudge/text/test_rules_quantities.py",
                                            "tests/nudge/text/test_rules_words.py")),
}
"""The rule modules and the tests that judge them."""

CLEAR_CACHES = """

@pytest.fixture(autouse=True)
def _mutation_clears_caches():
    import importlib

    module = importlib.import_module("{module}")
    for value in list(vars(module).values()):
        if callable(getattr(value, "cache_clear", None)) and getattr(value, "__module__", None) == module.__name__:
            value.cache_clear()
    yield
"""
"""Appended to the scratch copy's tests/conftest.py (which imports pytest)."""

KILLED = ("killed", "timeout", "segfault")
"""mutmut's verdicts that count as killed (a timeout or a crash is a test run the mutant broke)."""


@dataclass(frozen=True)
class MutateConfig:
    # names of TARGETS to run, in order
    modules: tuple[str, ...] = tuple(TARGETS)
    # mutants tested at once (mutmut's --max-children); the machine is shared, so 1 or 2
    workers: int = 1
    # where the per-module counts (summary.json) and survivors' diffs are written
    out: Path = Path("mutation-results")
    # seconds one module's whole run may take before it is stopped
    timeout_s: float = 3600.0
    # keep the scratch copies (for `mutmut browse` in them) instead of deleting them
    keep: bool = False
    # niceness of the mutmut processes: other people's tests go first
    nice: int = 10
    # a summary.json of an earlier run: only its survivors are run again, against today's tests, and the
    # score counts its killed ones as killed (tests were only added since; a killed mutant stays killed)
    again: Path | None = None

    def validate(self) -> "MutateConfig":
        unknown = [m for m in self.modules if m not in TARGETS]
        if unknown or not self.modules:
            raise ValueError(f"modules are {list(self.modules)}; expected some of {list(TARGETS)}")
        if not 1 <= self.workers <= os.cpu_count():
            raise ValueError(f"workers is {self.workers}; expected 1..{os.cpu_count()}")
        if self.timeout_s <= 0:
            raise ValueError(f"timeout_s is {self.timeout_s}; expected > 0")
        if self.again is not None:
            if not self.again.is_file():
                raise ValueError(f"again is {self.again}; expected the summary.json of an earlier run")
            missing = [m for m in self.modules if m not in json.loads(self.again.read_text())]
            if missing:
                raise ValueError(f"{self.again} has no run of {missing}; run them whole first")
        return self


@dataclass
class Outcome:
    module: str
    counts: dict[str, int]
    seconds: float
    survivors: list[str] = field(default_factory=list)

    @property
    def generated(self) -> int:
        return self.counts.get("total", 0)

    @property
    def killed(self) -> int:
        return sum(self.counts.get(k, 0) for k in KILLED)

    @property
    def score(self) -> float:
        return self.killed / self.generated if self.generated else float("nan")


def undecorate_caches(source: str) -> str:
    """Move each top-level ``@functools.lru_cache(...)`` below its function (``f = functools.lru_cache(...)(f)``):
    the same module, whose cached functions mutmut 3 then mutates."""
    tree = ast.parse(source)
    lines = source.splitlines(keepends=True)
    edits = []  # (decorator line, function's last line, rebinding)
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and len(node.decorator_list) == 1:
            deco = node.decorator_list[0]
            text = ast.get_source_segment(source, deco)
            if text.startswith("functools.lru_cache") and deco.lineno == deco.end_lineno:
                edits.append((deco.lineno, node.end_lineno, f"{node.name} = {text}({node.name})\n"))
    for deco_line, end_line, rebind in sorted(edits, reverse=True):
        lines.insert(end_line, rebind)
        del lines[deco_line - 1]
    return "".join(lines)


def scratch_copy(target: Target, into: Path) -> None:
    for name in COPIED:
        src = REPO / name
        if src.is_dir():
            shutil.copytree(src, into / name, ignore=shutil.ignore_patterns("__pycache__", "*.rrd", "mutants"))
        else:
            shutil.copy2(src, into / name)
    module = into / target.source
    module.write_text(undecorate_caches(module.read_text()))
    # mutmut forks each mutant's run from a process that has run the tests once: a cache filled there would
    # answer for the mutant, so every cache of the module is emptied before each test
    name = target.source.removesuffix(".py").replace("/", ".")
    with open(into / "tests" / "conftest.py", "a") as f:
        f.write(CLEAR_CACHES.format(module=name))
    lines = ["[mutmut]", "source_paths =", "    nudge/", "    service/", "only_mutate =", f"    {target.source}",
             "also_copy =", "    tools/", "    clients/", "pytest_add_cli_args_test_selection ="]
    lines += [f"    {t}" for t in target.tests]
    lines += ["pytest_add_cli_args =", "    -p", "    no:cacheprovider", "    -p", "    no:timeout", "    -q"]
    (into / "setup.cfg").write_text("\n".join(lines) + "\n")


def mutmut(args: list[str], cwd: Path, config: MutateConfig, timeout: float) -> subprocess.CompletedProcess:
    exe = Path(sys.executable).with_name("mutmut")
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"), "PYTHONDONTWRITEBYTECODE": "1"}
    return subprocess.run(["nice", "-n", str(config.nice), str(exe), *args], cwd=cwd, env=env, timeout=timeout,
                          capture_output=True, text=True)


def run_module(name: str, config: MutateConfig, scratch: Path) -> Outcome:
    target = TARGETS[name]
    work = scratch / name
    work.mkdir(parents=True)
    scratch_copy(target, work)
    earlier = json.loads(config.again.read_text())[name] if config.again is not None else None
    selection = earlier["survivors"] if earlier is not None else list(target.functions)
    if earlier is not None and not selection:
        return Outcome(name, {k: v for k, v in earlier.items() if isinstance(v, int)}, 0.0, [])
    t0 = time.monotonic()
    r = mutmut(["run", "--max-children", str(config.workers), *selection], work, config, config.timeout_s)
    seconds = time.monotonic() - t0
    if r.returncode != 0:
        raise RuntimeError(f"mutmut run on {target.source} failed ({r.returncode}):\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}")
    listing = mutmut(["results", "--all", "true"], work, config, 600).stdout.splitlines()
    status = dict(tuple(part.strip() for part in line.rsplit(":", 1)) for line in listing if ":" in line)
    if target.functions:
        status = {m: v for m, v in status.items() if any(fnmatch.fnmatch(m, f) for f in target.functions)}
    if earlier is not None:
        status = {m: status.get(m, "not checked") for m in earlier["survivors"]}
        counts = {"total": earlier["total"], "killed": earlier["killed_total"]}
    else:
        counts = {"total": len(status)}
    for v in status.values():
        counts[v] = counts.get(v, 0) + 1
    survivors = [m for m, v in status.items() if v not in KILLED]
    # one `mutmut show` process per survivor (each parses the mutated module again): several at once
    with ThreadPoolExecutor(max_workers=config.workers) as pool:
        shown = list(pool.map(lambda m: mutmut(["show", m], work, config, 600).stdout.strip(), survivors))
    diffs = [f"### {m} ({status[m]})\n{diff}\n" for m, diff in zip(survivors, shown)]
    config.out.mkdir(parents=True, exist_ok=True)
    (config.out / f"{name}.survivors.txt").write_text("\n".join(diffs))
    return Outcome(name, counts, seconds, survivors)


def run(config: MutateConfig) -> list[Outcome]:
    config = config.validate()
    scratch = Path(tempfile.mkdtemp(prefix="nudge-mutation-"))
    outcomes = []
    try:
        for name in config.modules:
            o = run_module(name, config, scratch)
            outcomes.append(o)
            print(f"{name:12s} {o.killed:5d} / {o.generated:5d} killed ({100 * o.score:5.1f}%), "
                  f"{len(o.survivors)} left, {o.seconds:6.0f} s", flush=True)
    finally:
        if config.keep:
            print(f"scratch copies kept in {scratch}")
        else:
            shutil.rmtree(scratch, ignore_errors=True)
    summary = {o.module: {**o.counts, "killed_total": o.killed, "score": o.score, "seconds": round(o.seconds, 1),
                          "source": TARGETS[o.module].source, "tests": list(TARGETS[o.module].tests),
                          "survivors": o.survivors} for o in outcomes}
    config.out.mkdir(parents=True, exist_ok=True)
    (config.out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    total = sum(o.generated for o in outcomes)
    killed = sum(o.killed for o in outcomes)
    print(f"{'all':12s} {killed:5d} / {total:5d} killed ({100 * killed / max(total, 1):5.1f}%), "
          f"{sum(o.seconds for o in outcomes):6.0f} s; survivors' diffs in {config.out}/")
    return outcomes


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("modules", nargs="*", default=list(TARGETS), help=f"some of {', '.join(TARGETS)} (default: all)")
    p.add_argument("--workers", type=int, default=1, help="mutants tested at once (default 1: the machine is shared)")
    p.add_argument("--out", type=Path, default=Path("mutation-results"), help="where counts and survivors go")
    p.add_argument("--timeout", type=float, default=3600.0, help="seconds one module's run may take")
    p.add_argument("--keep", action="store_true", help="keep the scratch copies")
    p.add_argument("--again", type=Path, default=None,
                   help="summary.json of an earlier run: run only its survivors again (default: every mutant)")
    a = p.parse_args(argv)
    run(MutateConfig(tuple(a.modules), a.workers, a.out, a.timeout, a.keep, again=a.again))


if __name__ == "__main__":
    main()
