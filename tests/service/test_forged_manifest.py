"""A manifest edited after export is refused at start: its own model_version is compared with the one its
content hashes to (a forged metrics.val_desc_accuracy was served under a new, plausible version)."""

from __future__ import annotations

import json
import shutil

import pytest

from nudge.errors import ArtifactError
from service import models
from tools.server_process import ServerProcess, ServerStartError


def _forged(artifacts, tmp_path):
    copy = tmp_path / "artifacts"
    for d in ("reacher", "nav2d"):
        shutil.copytree(artifacts / d, copy / d)
    path = copy / "reacher" / "manifest.json"
    manifest = json.loads(path.read_text())
    manifest["metrics"]["val_desc_accuracy"] = 0.9999
    path.write_text(json.dumps(manifest, indent=2))
    return copy, manifest["model_version"]


def test_a_forged_metric_stops_the_load(artifacts, tmp_path):
    copy, stated = _forged(artifacts, tmp_path)
    with pytest.raises(ArtifactError, match="changed after export") as refused:
        models.load_all(copy)
    assert stated in str(refused.value)


def test_a_forged_metric_stops_the_server(artifacts, tmp_path):
    copy, _ = _forged(artifacts, tmp_path)
    server = ServerProcess(copy, tmp_path / "rec", start_timeout=60)
    with pytest.raises(ServerStartError, match="changed after export"):
        server.start()
    server.close()


def test_an_untouched_export_loads(artifacts):
    assert set(models.load_all(artifacts)) == {"reacher", "nav2d"}
