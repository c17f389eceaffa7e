"""deploy/stage_models.py: the model image holds exactly what serving reads, verified, under a version that
follows the manifests."""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "deploy"))
import stage_models  # noqa: E402  (deploy/ is no package: the program is imported as the script it is)

from nudge.errors import ArtifactError  # noqa: E402


@pytest.fixture
def training_output(artifacts, tmp_path) -> Path:
    """The session's tiny models as a training run leaves them: with what serving never reads beside them."""
    out = tmp_path / "run"
    for d in ("reacher", "nav2d"):
        shutil.copytree(artifacts / d, out / d)
        (out / d / "training.rrd").write_bytes(b"RRF2 not served")
    (out / "ablation" / "without_l_tau").mkdir(parents=True)
    (out / "ablation" / "without_l_tau" / "model.onnx").write_bytes(b"x")
    (out / "server.log").write_text("log\n")
    (out / "summary.json").write_text("{}\n")
    return out


def listed(directory: Path) -> set[str]:
    """manifest.json and the names its `files` lists, read straight from the JSON."""
    return {"manifest.json", *json.loads((directory / "manifest.json").read_text())["files"]}


def staged(target: Path) -> dict[str, set[str]]:
    return {d.name: {f.name for f in d.iterdir()} for d in target.iterdir()}


def test_stages_each_manifest_and_the_files_it_lists_only(training_output, tmp_path):
    target = tmp_path / "models"
    version = stage_models.stage(stage_models.StageConfig(training_output, target, require_text=False))
    assert staged(target) == {"reacher": listed(training_output / "reacher"), "nav2d": listed(training_output / "nav2d")}
    assert "training.rrd" not in staged(target)["reacher"]
    assert len(version) == 12 and int(version, 16) >= 0


def test_a_file_that_does_not_match_its_sha256_is_never_staged(training_output, tmp_path, capsys):
    graph = training_output / "nav2d" / "trajectory_encoder.onnx"
    data = bytearray(graph.read_bytes())
    data[-1] ^= 0xFF
    graph.write_bytes(bytes(data))
    target = tmp_path / "models"
    assert stage_models.main([str(training_output), str(target), "--no-text"]) == 1
    assert "trajectory_encoder.onnx" in capsys.readouterr().err
    assert not target.exists() or not any(target.iterdir())


def test_the_version_follows_the_manifests(training_output, tmp_path):
    config = lambda name: stage_models.StageConfig(training_output, tmp_path / name, require_text=False)  # noqa: E731
    first, again = stage_models.stage(config("a")), stage_models.stage(config("b"))
    assert first == again
    manifest = training_output / "reacher" / "manifest.json"
    m = json.loads(manifest.read_text())
    m["examples"] = [*m["examples"], "reach a bit higher"]
    manifest.write_text(json.dumps(m, indent=2))
    # a re-export states the version its new content hashes to (serving refuses any other)
    from nudge import manifest as M

    m["model_version"] = M.load(manifest.parent, verify_version=False).model_version
    manifest.write_text(json.dumps(m, indent=2))
    assert stage_models.stage(config("c")) != first


def test_the_sentence_encoder_is_required_unless_waived(training_output, tmp_path):
    with pytest.raises(ArtifactError, match="text/text_manifest.json"):
        stage_models.stage(stage_models.StageConfig(training_output, tmp_path / "m"))


def test_the_sentence_encoder_is_staged_with_its_files(text_artifacts, tmp_path):
    target = tmp_path / "models"
    stage_models.stage(stage_models.StageConfig(text_artifacts, target))
    text = json.loads((text_artifacts / "text" / "text_manifest.json").read_text())
    assert staged(target)["text"] == {"text_manifest.json", *text["files"]}


def test_a_non_empty_target_is_refused(training_output, tmp_path):
    (tmp_path / "models").mkdir()
    (tmp_path / "models" / "old").write_text("x")
    with pytest.raises(ArtifactError, match="not an empty directory"):
        stage_models.StageConfig(training_output, tmp_path / "models")
