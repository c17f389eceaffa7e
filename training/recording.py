"""A training run's Rerun recording (.rrd): loss terms as series over steps, validation points in 3-D.

Open it with ``.venv/bin/rerun FILE.rrd``; ``.venv/bin/rerun rrd verify FILE.rrd`` checks it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

STEP = "step"
"""The timeline every series is logged on: optimisation steps."""


def blueprint() -> rrb.Blueprint:
    return rrb.Blueprint(rrb.Horizontal(
        rrb.Vertical(rrb.TimeSeriesView(origin="/train", name="training loss terms"),
                     rrb.TimeSeriesView(origin="/val", name="validation metrics")),
        rrb.Spatial3DView(origin="/embedding", name="validation behaviour points (PCA)"),
    ))


class Recorder:
    def __init__(self, path: Path, run_name: str):
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        self.path = path
        self.stream = rr.RecordingStream("nudge_training", recording_id=run_name)
        # saving first streams everything logged afterwards into the file
        self.stream.save(str(path), default_blueprint=blueprint())

    def scalars(self, step: int, prefix: str, values: dict[str, float]) -> None:
        self.stream.set_time(STEP, sequence=step)
        for name, v in values.items():
            self.stream.log(f"{prefix}/{name}", rr.Scalars(float(v)))

    def points(self, step: int, points3: np.ndarray) -> None:
        self.stream.set_time(STEP, sequence=step)
        self.stream.log("embedding/validation", rr.Points3D(np.asarray(points3, np.float32), radii=0.02))

    def close(self) -> None:
        self.stream.flush()
        self.stream.disconnect()
