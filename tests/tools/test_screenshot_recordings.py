"""tools/screenshot_recordings.py: every view a blueprint promises has data in its recording, and (opt-in,
where Chromium is installed) Rerun's web viewer draws the recording: a picture that is not blank and holds
the plane's colours."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from rerun.chunk import RrdReader

from nudge.domains import NAV2D, REACHER
from service.recording.recorder import Recorder
from service.recording.scene import COLORS
from tools import screenshot_recordings as shots
from service.recording.blueprint import KINDS
from tools.synthetic_recordings import call, random_context, random_trajectory
from training.recording import Recorder as TrainingRecorder

OPT_IN = "NUDGE_SCREENSHOT_TEST"
"""Set to 1 to run the browser test (about 40 s to 2 min of software rendering: not part of the fast suite)."""


def origins_and_entities(path: Path) -> tuple[list[str], set[str]]:
    reader = RrdReader(path)
    entities = {c.entity_path for c in reader.stream().to_chunks()}
    return [o for o, _ in views(path)], entities


def views(path: Path) -> list[tuple[str, list[str]]]:
    """(origin, the entity paths its contents include) of every view of a file's blueprint."""
    reader = RrdReader(path)
    origins, queries = {}, {}
    for c in reader.stream(store=reader.blueprints()[0]).to_chunks():
        rb = c.to_record_batch()
        for column, into, key in (("ViewBlueprint:space_origin", origins, c.entity_path),
                                  ("ViewContents:query", queries, c.entity_path.rsplit("/ViewContents", 1)[0])):
            if column in rb.schema.names:
                v = rb.column(column).to_pylist()[-1]
                into[key] = v
    out = []
    for view, origin in origins.items():
        origin = "/" + (origin[0] if isinstance(origin, list) else origin).strip("/")
        included = [q.split(" ", 1)[1] if q.startswith("+ ") else q for q in queries.get(view, ["$origin/**"])
                    if not q.startswith("- ")]
        out.append((origin, [q.replace("$origin", origin.rstrip("/")) for q in included]))
    return out


def shows(query: str, entity: str) -> bool:
    """Whether an entity falls under a contents query ("/a/**": /a and below; else the path itself)."""
    if query.endswith("/**"):
        root = query[:-3] or "/"
        return root == "/" or entity == root or entity.startswith(root.rstrip("/") + "/")
    return entity == query


def _files(tmp_path) -> dict[str, Path]:
    rng = np.random.default_rng(0)
    rec = Recorder(tmp_path / "rec", {"reacher": random_context(rng, 8), "nav2d": random_context(rng, 8)})
    files = {f"{k}-{d.name}": call(rec, k, d, rng, 8) for k in KINDS for d in (REACHER, NAV2D)}
    # an unverified Adjust: no torque or tracking plots promised
    files["adjust-unverified"] = rec.adjust(domain=REACHER, original=random_trajectory(rng, REACHER),
                                            adjusted=random_trajectory(rng, REACHER), realized=None,
                                            point_before=rng.normal(size=8), point_after=rng.normal(size=8),
                                            feedback_vector=rng.normal(size=8), feedback_text="move left",
                                            words=("left", "none"), summary=None)
    rec.close()
    t = TrainingRecorder(tmp_path / "training.rrd", "run")
    for step in range(1, 20):
        t.scalars(step, "train", {"loss": 1 / step})
        t.scalars(step, "val", {"val_loss": 2 / step, "val_desc_accuracy": step / 20})
    t.points(19, rng.normal(size=(30, 3)), rng.normal(size=(30, 2)))
    t.close()
    files["training"] = tmp_path / "training.rrd"
    return files


def test_every_view_of_a_blueprint_shows_logged_data(tmp_path):
    for name, path in _files(tmp_path).items():
        entities = {c.entity_path for c in RrdReader(path).stream().to_chunks()} - {"/__properties"}
        promised = views(path)
        assert promised, name
        for origin, queries in promised:
            assert any(shows(q, e) for q in queries for e in entities), \
                f"{name}: the view at {origin} ({queries}) has no data (entities: {sorted(entities)})"


def test_the_web_viewer_draws_a_recording(tmp_path):
    if os.environ.get(OPT_IN) != "1":
        pytest.skip(f"set {OPT_IN}=1 to render recordings in headless Chromium (slow: software WebGL)")
    if shots.chromium() is None:
        pytest.skip("chromium is not installed (apt-get install -y chromium); the viewer test needs it")
    files = _files(tmp_path)
    picked = {k: files[k] for k in ("adjust-reacher", "training")}
    taken = {s.path.stem: s for s in shots.screenshot(picked, tmp_path / "shots", tmp_path, max_wait=150)}
    for name, s in taken.items():
        assert s.stable and s.colours > 64, f"{name}: {s}"
    png = taken["adjust-reacher"].path.read_bytes()
    for colour in ("adjusted", "realized", "feedback"):
        assert shots.share_near(png, COLORS[colour]) > 2e-4, f"no {colour} pixels: the plane was not drawn"
