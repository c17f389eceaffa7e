"""``python -m training all --preset tiny`` end to end, in a temporary directory, through the CLI's main in
this process (the interpreter and its imports are the suite's; ``python -m training`` itself is run as a
process by ``test_generalization.py``)."""

import subprocess
import sys
from pathlib import Path

from nudge.manifest import load
from training.__main__ import main


def test_cli_all_tiny(tmp_path, capsys, monkeypatch):
    out, docs = tmp_path / "artifacts", tmp_path / "docs"
    monkeypatch.chdir(tmp_path)  # where a default docs/ would land
    assert main(["all", "--preset", "tiny", "--out", str(out), "--no-progress", "--workers", "1"]) == 0
    printed = capsys.readouterr().out
    assert "Ablation" in printed and "Stage times" in printed and "generalization" in printed
    # the run writes nothing outside its artifact directory: tracked docs change only by `report`
    assert sorted(p.name for p in tmp_path.iterdir()) == ["artifacts"]
    assert (out / "report" / "results.md").is_file()
    assert main(["report", "--out", str(out), "--docs", str(docs)]) == 0
    assert "wrote" in capsys.readouterr().out
    for domain in ("nav2d", "reacher"):
        m = load(out / domain)
        assert m.training["config"]["protocol"] == "grouped"
        assert set(m.familiarity["flag_rates"]) == {"validation_held_out", "random_actions", "wrong_layout"}
    text = (docs / "results.md").read_text()
    assert "Without L_align" in text and "fig6_reacher_extrapolation.png" in text
    assert "Reacher-v5 episodes recorded through Gymnasium" in text and "nav2d walk styles" in text
    for fig in ("fig3_nav2d_predictions.png", "fig5_nav2d_generalization.png", "fig6_reacher_extrapolation.png",
                "ablation_curves.png"):
        assert (docs / "figures" / fig).stat().st_size > 1000
    rrd = out / "nav2d" / "training.rrd"
    verify = subprocess.run([str(Path(sys.executable).parent / "rerun"), "rrd", "verify", str(rrd)],
                            capture_output=True, text=True, timeout=120)
    assert verify.returncode == 0, verify.stderr
    # the sentence encoder is the pool's last job, timed in the stage table, with its own manifest
    from nudge.text import manifest as tm

    assert "| text encoder (export) | – |" in text

    assert tm.load(out / tm.DIRECTORY).weights == "int8-dynamic"
    assert main(["show", "--out", str(out)]) == 0
    assert "val_desc_ce" in capsys.readouterr().out
