"""clients/cli.py's structured asks against a real server: --dx/--dy (sized, in the domain's display unit),
--unsized at --steps, --strict (strict reading, and exit 1 when a sized ask is not met), and the lines it
prints: what was asked, how it was realized, Describe's measured change, Info's units and tolerances."""

from __future__ import annotations

import json
import re

import pytest

from clients.client import NudgeClient
from clients.examples import example_trajectory
from tests.clients.test_client_cli import cli
from tools.server_process import free_port


@pytest.fixture(scope="module")
def target(server) -> str:
    return server.address


@pytest.fixture(scope="module")
def info(target):
    with NudgeClient(target, timeout=30.0) as c:
        return c.info()


def rows(stdout: str) -> dict[str, str]:
    return dict(line.split(None, 1) for line in stdout.strip().splitlines())


def test_a_sized_ask_prints_what_was_asked_and_how_it_was_realized(target, tmp_path):
    r = cli("adjust", "--dx", "-2", "--dy", "1", "--no-record", "--target", target, cwd=tmp_path, real_process=True)
    assert r.returncode == 0, r.stderr
    lines = rows(r.stdout)
    assert lines["asked"] == "2.0 cm left and 1.0 cm up (sized)" and "read" not in lines
    # the realization's change in words, met or not, and the execution behind it
    assert re.fullmatch(r"(no change|\d+\.\d cm \w+( and \d+\.\d cm \w+)?) \((met|not met), \d+ iterations?(: .+)?\); "
                        r".+, tracking RMSE \d\.\d+ rad", lines["realized"]), lines["realized"]
    assert "for the asked 2.0 cm left and 1.0 cm up" in lines["verified"]


def test_the_json_carries_the_ask_and_the_realization(target, tmp_path):
    r = cli("adjust", "--dy", "3", "--no-record", "--json", "--target", target, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["reading"]["ask"] == {"dx": 0.0, "dy": 3.0, "sized": True, "steps": 1.0} and d["reading"]["path"] == "ask"
    assert d["realization"]["asked"] == [0.0, 3.0] and d["realization"]["iterations"] >= 1


def test_an_unsized_ask_is_a_direction_at_its_steps(target, info, tmp_path):
    # open loop: the first decoding alone, not realized to a size (nor corrected should it fail)
    r = cli("adjust", "--dy", "1", "--unsized", "--steps", "0.5", "--no-record", "--open-loop", "--target", target,
            cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    up = next(s for s in info.domain("reacher").step_sizes if s.label_text == "reach higher")
    assert rows(r.stdout)["asked"] == f"reach higher: 0.5 steps, about {0.5 * up.nominal:.1f} cm (unsized)"
    assert "realized" in rows(r.stdout) and "iteration" not in rows(r.stdout)["realized"]
    # closed: passed as decoded (no loop), or corrected in execution, which the realized row says
    r = cli("adjust", "--dy", "1", "--unsized", "--steps", "0.5", "--no-record", "--target", target, cwd=tmp_path)
    lines = rows(r.stdout)
    if "corrected in execution" not in lines["realized"]:
        assert "iteration" not in lines["realized"] and lines["verified"].startswith("PASSED"), lines


def test_a_grid_ask_beyond_the_walls_prints_the_limit_and_fails_strict(target, tmp_path):
    tau = example_trajectory("nav2d")
    top = int(round((1.0 - float(tau[-1, 1])) * 30))  # cells from the final cell to the top wall
    args = ("--domain", "nav2d", "adjust", "--dy", str(top + 5), "--no-record", "--target", target)
    r = cli(*args, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    lines = rows(r.stdout)
    assert lines["asked"] == f"{top + 5} cells up (sized)"
    assert f"(not met, " in lines["realized"] and f"at most {top} cells up from this start)" in lines["realized"]
    assert cli(*args, "--strict", cwd=tmp_path).returncode == 1


def test_describe_prints_the_measured_change_and_the_ask_that_repeats_it(target, tmp_path):
    r = cli("describe", "--no-record", "--target", target, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    lines = rows(r.stdout)
    assert re.fullmatch(r".+ by about \d+\.\d cm", lines["measured"]), lines["measured"]
    words, again = re.fullmatch(r"(.+) \(adjust (--dx \S+ --dy \S+) asks for it\)", lines["change"]).groups()
    # the printed flags ask for the printed change
    r = cli("adjust", *again.split(), "--no-record", "--no-verify", "--target", target, cwd=tmp_path)
    assert rows(r.stdout)["asked"] == f"{words} (sized)"


def test_extrapolate_asks_lambda_times_the_ask(target, tmp_path):
    r = cli("extrapolate", "--dx", "1", "--lambdas", "1,2", "--no-record", "--target", target, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "asked 1.0 cm right (sized), times each lambda" in r.stdout.splitlines()
    steps = [line for line in r.stdout.splitlines() if line.startswith("lambda")]
    assert "for the asked 1.0 cm right" in steps[0] and "for the asked 2.0 cm right" in steps[1]


def test_info_prints_units_step_sizes_and_tolerances(target, info, tmp_path):
    r = cli("info", "--target", target, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    for d in info.domains:
        block = r.stdout.split(f"\n{d.name}: ", 1)[1].split("\n\n", 1)[0]
        lines = {k: re.search(rf"^{k} +(.+)$", block, re.M).group(1) for k in ("ask unit", "one step", "sized asks")}
        assert lines["ask unit"].startswith(f"{d.display_unit} of the final {d.plane_point} ")
        assert all(s.label_text in lines["one step"] for s in d.step_sizes)
        assert lines["sized asks"] == (f"met exactly, in whole {d.display_unit}" if d.whole_units else
                                       f"met within max({d.length_tolerance_fraction:.0%} of the asked length, "
                                       f"{d.length_tolerance_min:g} {d.display_unit}) and "
                                       f"{d.direction_tolerance_deg:g}° of its direction")


def test_strict_has_the_server_refuse_text_it_did_not_read_exactly(text_artifacts, start_server, tmp_path):
    target = start_server(text_artifacts).address
    loose = cli("adjust", "--feedback", "scoot over", "--no-record", "--no-verify", "--target", target, cwd=tmp_path)
    assert loose.returncode == 0 and "by the sentence encoder" in loose.stdout, loose.stderr
    strict = cli("adjust", "--feedback", "scoot over", "--no-record", "--strict", "--target", target, cwd=tmp_path)
    assert strict.returncode == 1 and strict.stdout == ""
    assert strict.stderr.startswith("INVALID_ARGUMENT: strict reading refuses 'scoot over'"), strict.stderr
    r = cli("extrapolate", "--feedback", "scoot over", "--lambdas", "1", "--no-record", "--strict", "--target", target,
            cwd=tmp_path)
    assert r.returncode == 1 and "strict reading refuses" in r.stderr


@pytest.mark.parametrize("args, message", [
    (("adjust", "--feedback", "move left", "--dx", "1"), "--feedback or --dx/--dy, not both"),
    (("adjust",), "adjust needs --feedback TEXT, or --dx/--dy"),
    (("extrapolate",), "extrapolate needs --feedback TEXT, or --dx/--dy"),
    (("adjust", "--dx", "1", "--steps", "2"), "--steps sizes an --unsized ask"),
    (("adjust", "--feedback", "move left", "--unsized"), "give --dx/--dy with them"),
    (("adjust", "--dx", "1", "--batch", "b.npy"), "--batch takes --feedback only"),
    (("adjust", "--feedback", "move left", "--strict", "--batch", "b.npy"), "--batch takes --feedback only"),
])
def test_bad_ask_flags_exit_2_before_any_call(args, message, tmp_path):
    # nothing listens there: a refusal made before any call
    r = cli(*args, "--target", f"127.0.0.1:{free_port()}", cwd=tmp_path)
    assert r.returncode == 2 and message in r.stderr and "Traceback" not in r.stderr, r.stderr


def test_encode_prints_what_a_text_would_execute(target, tmp_path):
    r = cli("encode", "--feedback", "move 2 cm to the left", "--target", target, cwd=tmp_path)
    assert r.returncode == 0 and re.search(r"^asked +2.0 cm left \(sized\)$", r.stdout, re.M), r.stdout


def test_the_help_names_each_domains_unit(tmp_path):
    r = cli("adjust", "--help", cwd=tmp_path)
    text = " ".join(r.stdout.split())  # argparse wraps the help
    assert r.returncode == 0 and "reacher cm" in text and "nav2d cells" in text
