"""tools/probe_defects.py against this tree: each probed defect is answered as fixed."""

from tools.probe_defects import main


def test_probe_sees_the_fixes(artifacts, capsys):
    assert main(["--artifacts", str(artifacts)]) == 0
    out = dict(line.split("->", 1) for line in capsys.readouterr().out.splitlines())
    out = {k.strip(): v.strip() for k, v in out.items()}
    assert out["shape [-51, -4]"].startswith("INVALID_ARGUMENT: trajectory has negative dimensions")
    assert out["nav2d 5000-digit number"].startswith("INVALID_ARGUMENT")
    assert out["3 MB unknown word"].startswith("INVALID_ARGUMENT: feedback text has 3000000 characters")
    assert out["forged line in the log"] == "False"
