"""The training recording: few chunks however many evaluations, the PCA points static, accuracy on its own
plot."""

from collections import Counter

import numpy as np
from rerun.chunk import RrdReader

from training.recording import ACCURACY, Recorder


def test_series_are_written_as_columns(tmp_path):
    path = tmp_path / "training.rrd"
    r = Recorder(path, "nav2d-grouped")
    evaluations = 300
    for step in range(1, evaluations + 1):
        r.scalars(step, "train", {"loss": 1.0 / step, "pred": 0.5, "desc": 0.2})
        r.scalars(step, "val", {"val_loss": 2.0 / step, "val_pred_mse": 0.3, "val_desc_accuracy": step / evaluations})
    r.points(evaluations, np.random.default_rng(0).normal(size=(50, 3)))
    r.close()
    reader = RrdReader(path)
    chunks = list(reader.stream().to_chunks())
    rows = Counter()
    for c in chunks:
        rows[c.entity_path] += c.num_rows
    # one row per evaluation per series, in a handful of chunks (row by row, this was 1,800 chunks)
    assert rows["/train/loss"] >= evaluations and rows[f"/{ACCURACY}"] >= evaluations
    assert "/val/loss" in rows and "/val/pred_mse" in rows and "/val/desc_accuracy" not in rows
    assert len(chunks) <= 3 * len(rows), f"{len(chunks)} chunks for {len(rows)} entities"
    points = [c for c in chunks if c.entity_path == "/embedding/validation"]
    assert points and all(c.is_static for c in points), "the PCA view is populated at the first frame"
    views = []
    for c in reader.stream(store=reader.blueprints()[0]).to_chunks():
        rb = c.to_record_batch()
        if "ViewBlueprint:class_identifier" in rb.schema.names:
            views += [v[0] if isinstance(v, list) else v for v in rb.column("ViewBlueprint:class_identifier").to_pylist()]
    # one plot per quantity, training beside validation: loss, pred, desc, pred_mse; and the accuracy
    assert sorted(views) == ["3D"] + ["TimeSeries"] * 5


def test_validation_points_are_coloured_by_final_position(tmp_path):
    """Points whose trajectories end apart get colours apart, ends close together share one; a 2-D key
    shows the ends themselves in the same colours."""
    path = tmp_path / "training.rrd"
    r = Recorder(path, "colours")
    r.scalars(1, "train", {"loss": 1.0})
    finals = np.array([[0.1, 0.0], [0.1001, 0.0], [-0.1, 0.0], [0.0, 0.1]])
    r.points(1, np.random.default_rng(0).normal(size=(4, 3)), finals, display_scale=100.0)
    r.close()
    batches = {c.entity_path: c.to_record_batch() for c in RrdReader(path).stream().to_chunks()
               if c.entity_path in ("/embedding/validation", "/final_position")}
    colours = np.array(batches["/embedding/validation"].column("Points3D:colors").to_pylist()[0], np.int64)
    assert colours[0] == colours[1] and colours[0] != colours[2] and colours[2] != colours[3]
    key = np.array(batches["/final_position"].column("Points2D:positions").to_pylist()[0])
    np.testing.assert_allclose(key, finals * [100, -100], atol=1e-5)  # cm, y up in a y-down view
