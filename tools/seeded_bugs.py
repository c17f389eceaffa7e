"""One-line bugs seeded in the rule modules, each with the test meant to catch it: applies each to a scratch
copy of the repository, runs that test there, and reports whether it failed (killed) as it must.

    python -m tools.seeded_bugs            # every bug of BUGS
    python -m tools.seeded_bugs --list     # the table, without running

First every named test runs once on the unchanged copy (it must pass there), then each bug is applied
alone, its tests run, and the file is put back. The work tree is never touched. A bug whose tests all
pass is a survivor: the run exits 1.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
COPIED = ("nudge", "service", "tests", "tools", "clients", "pyproject.toml")


@dataclass(frozen=True)
class Bug:
    # what the bug breaks, for people
    what: str
    # the file it is seeded in, relative to the repository
    file: str
    # the text replaced (it must occur exactly once) and its replacement
    old: str
    new: str
    # the pytest node ids that must fail with the bug in place
    tests: tuple[str, ...]


J, A, F = "tests/nudge/test_judging.py", "tests/nudge/test_anchoring_closed_form.py", "tests/nudge/test_familiarity_flag.py"
M, W, R = "tests/nudge/test_manifest.py", "tests/nudge/test_wire.py", "tests/nudge/text/test_rules_bounds.py"
ADM = "tests/service/ops/test_admission_bounds.py"

BUGS = (
    Bug("judging: the minimum-move rule dropped (1 mm right passes as 'move right')", "nudge/judging.py",
        "Judgement(angle <= ANGLE_THRESHOLD_DEG and along >= least,", "Judgement(angle <= ANGLE_THRESHOLD_DEG,",
        (f"{J}::test_one_millimetre_right_is_not_move_right",)),
    Bug("judging: min(|λ|, 1) -> |λ| (half a step at λ = 2 fails)", "nudge/judging.py",
        "MIN_MOVE_FRACTION * min(abs(scale), 1.0) * asked_len", "MIN_MOVE_FRACTION * abs(scale) * asked_len",
        (f"{J}::test_the_least_move_scales_with_lambda_up_to_one",)),
    Bug("judging: the cone widened to 46° (45.1° passes)", "nudge/judging.py",
        "ANGLE_THRESHOLD_DEG = 45.0\n", "ANGLE_THRESHOLD_DEG = 46.0\n",
        (f"{J}::test_the_cone_is_45_degrees_either_side",)),
    Bug("anchoring: RAMP_STEPS 10 -> 1", "nudge/anchoring.py", "RAMP_STEPS = 10\n", "RAMP_STEPS = 1\n",
        (f"{A}::test_a_constant_change_fades_in_by_the_quintic_ramp",)),
    Bug("anchoring: SMOOTH_STEPS 7 -> 1", "nudge/anchoring.py", "SMOOTH_STEPS = 7\n", "SMOOTH_STEPS = 1\n",
        (f"{A}::test_an_impulse_is_spread_over_seven_states",)),
    Bug("familiarity: one input's flag ignores consistency", "nudge/familiarity.py",
        'nearest <= t["nearest"]\n                and consistency <= t["consistency"])', 'nearest <= t["nearest"])',
        (f"{F}::test_one_input_is_flagged_exactly_above_a_threshold",)),
    Bug("familiarity: <= -> < at the threshold (one input)", "nudge/familiarity.py",
        'familiar = (reconstruction <= t["reconstruction"]', 'familiar = (reconstruction < t["reconstruction"]',
        (f"{F}::test_one_input_is_flagged_exactly_above_a_threshold",)),
    Bug("familiarity: <= -> < at the threshold (a batch)", "nudge/familiarity.py",
        "measured[k] <= c.threshold(k)", "measured[k] < c.threshold(k)",
        (f"{F}::test_a_batch_is_flagged_exactly_above_a_threshold",)),
    Bug("manifest: familiarity.npz dropped from the files that must carry a hash", "nudge/manifest.py",
        "required = [g.file for g in m.graphs.values()] + [CONTEXT_POINTS, FAMILIARITY, ERROR_PREDICTOR]",
        "required = [g.file for g in m.graphs.values()] + [CONTEXT_POINTS, ERROR_PREDICTOR]",
        (f"{M}::test_every_served_file_must_carry_its_hash",)),
    Bug("manifest: the layout-contract check disabled", "nudge/manifest.py",
        "    check_against_domain(m, get_domain_or_fail(m.domain, path))\n",
        "    get_domain_or_fail(m.domain, path)\n",
        (f"{M}::test_a_layout_unlike_the_builds_refuses_to_load",)),
    Bug("reading: two corrections no longer cancel (any correction reverses)", "nudge/text/rules.py",
        "reversed=bool(reversing) and len(reversing) % 2 == 1,", "reversed=bool(reversing),",
        (f"{R}::test_two_corrections_cancel",)),
    Bug("reading: 'a correction is not a negation' removed", "nudge/text/rules.py",
        'negated=bool(negating) and not [r for r in reversing if r != "pastref"],', "negated=bool(negating),",
        (f"{R}::test_a_correction_is_not_a_negation",)),
    Bug("reading: MAX_WORDS off by one (65 read)", "nudge/text/rules.py", "MAX_WORDS = 64\n", "MAX_WORDS = 65\n",
        (f"{R}::test_exactly_max_words_are_read_and_one_more_is_refused",)),
    Bug("reading: MAX_WORDS off by one (64 refused)", "nudge/text/rules.py", "if n > MAX_WORDS:", "if n >= MAX_WORDS:",
        (f"{R}::test_exactly_max_words_are_read_and_one_more_is_refused",)),
    Bug("reading: the typo edit limit always 2", "nudge/text/rules.py", "limit = 2 if len(tok) >= 7 else 1",
        "limit = 2", (f"{R}::test_the_typo_rule_edit_limit",)),
    Bug("reading: the typo edit limit 2 from eight letters", "nudge/text/rules.py", "limit = 2 if len(tok) >= 7 else 1",
        "limit = 2 if len(tok) > 7 else 1", (f"{R}::test_the_typo_rule_edit_limit",)),
    Bug("limits: max_watches off by one", "service/ops/admission.py", "if self._watches >= self.max_watches:",
        "if self._watches > self.max_watches:", (f"{ADM}::test_exactly_max_watches_are_open",)),
    Bug("limits: max_calls off by one", "service/ops/admission.py", "if self._in_flight >= self.max_calls:",
        "if self._in_flight > self.max_calls:", (f"{ADM}::test_exactly_max_calls_are_admitted",)),
    Bug("wire: MAX_DIMS 8 -> 9", "nudge/wire.py", "MAX_DIMS = 8\n", "MAX_DIMS = 9\n",
        (f"{W}::test_eight_dimensions_are_read_and_nine_are_not",)),
    Bug("wire: MAX_DIMS 8 -> 7", "nudge/wire.py", "MAX_DIMS = 8\n", "MAX_DIMS = 7\n",
        (f"{W}::test_eight_dimensions_are_read_and_nine_are_not",)),
    Bug("batches: verify_many's length check disabled", "service/verify.py",
        "if not len(decoded) == len(originals) == len(labels) == len(scales):", "if False:",
        ("tests/service/test_verify.py::test_verify_many_wants_one_label_scale_and_ask_per_trajectory",)),
)
"""Every bug, one line each: those a review found surviving the suite before these tests, and the other side
of each off-by-one (docs/mutation.md)."""


def pytest(root: Path, tests: tuple[str, ...], timeout: float) -> tuple[int, str]:
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"), "PYTHONDONTWRITEBYTECODE": "1"}
    r = subprocess.run(["nice", "-n", "10", sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider",
                        *tests], cwd=root, env=env, capture_output=True, text=True, timeout=timeout)
    return r.returncode, (r.stdout + r.stderr).strip().splitlines()[-1] if (r.stdout + r.stderr).strip() else ""


def run(bugs=BUGS, timeout: float = 600.0) -> int:
    scratch = Path(tempfile.mkdtemp(prefix="nudge-seeded-"))
    try:
        for name in COPIED:
            src = REPO / name
            if src.is_dir():
                shutil.copytree(src, scratch / name, ignore=shutil.ignore_patterns("__pycache__", "*.rrd"))
            else:
                shutil.copy2(src, scratch / name)
        every = tuple(dict.fromkeys(t for b in bugs for t in b.tests))
        rc, last = pytest(scratch, every, timeout)
        if rc != 0:
            print(f"the named tests fail without any bug ({last}); fix them first")
            return 2
        survivors = 0
        for b in bugs:
            path = scratch / b.file
            original = path.read_text()
            if original.count(b.old) != 1:
                raise ValueError(f"{b.file} holds {original.count(b.old)} copies of {b.old!r}; expected 1")
            path.write_text(original.replace(b.old, b.new))
            t0 = time.monotonic()
            try:
                rc, last = pytest(scratch, b.tests, timeout)
            finally:
                path.write_text(original)
            killed = rc == 1
            survivors += not killed
            print(f"{'killed  ' if killed else 'SURVIVED'} {time.monotonic() - t0:5.1f} s  {b.what}\n"
                  f"         by {', '.join(t.split('::')[-1] for t in b.tests)}  ({last})", flush=True)
        print(f"{len(bugs) - survivors} of {len(bugs)} seeded bugs killed by their named tests")
        return 1 if survivors else 0
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--list", action="store_true", help="print the bugs and their tests; run nothing")
    a = p.parse_args(argv)
    if a.list:
        for b in BUGS:
            print(f"{b.what}\n    {b.file}: {b.old.strip()!r} -> {b.new.strip()!r}\n    {', '.join(b.tests)}")
        return
    sys.exit(run())


if __name__ == "__main__":
    main()
