"""A training run's Rerun recording (.rrd): loss terms and validation metrics as series over steps, the
validation behaviour points in 3-D.

Series are buffered during training and written when the run closes, one ``send_columns`` call per series,
so a file holds a few dozen chunks however many evaluations the run made (logging a row at a time made a
chunk per row: 1,145 chunks for the full nav2d run, and Rerun's web viewer loaded them row by row). The
points are static: the PCA view is populated at the first frame, wherever the time cursor is.

Open it with ``.venv/bin/rerun FILE.rrd`` (headless: ``.venv/bin/rerun --web-viewer FILE.rrd``);
``.venv/bin/rerun rrd verify FILE.rrd`` checks it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb
from rerun.encodings import TimeRange

STEP = "step"
"""The timeline every series is logged on: optimisation steps."""

ACCURACY = "val/accuracy"
"""Where the validation description accuracy (a share, 0..1) goes: its own plot, away from the losses."""


def _series(origin: str, name: str, legend: str = "RightTop", **kw) -> rrb.TimeSeriesView:
    # every step of the run on the x axis (the viewer's default window follows the cursor: the last ~1000
    # steps), and the legend where the curves leave room: top right for decaying losses
    everything = rrb.TimeRangeBoundary.infinite()
    return rrb.TimeSeriesView(origin=origin, name=name, plot_legend=rrb.PlotLegend(corner=legend),
                              axis_x=rrb.TimeAxis(view_range=TimeRange(start=everything, end=everything)),
                              time_ranges=rrb.VisibleTimeRange(STEP, start=everything, end=everything), **kw)


def blueprint() -> rrb.Blueprint:
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                _series("/train", "training loss terms (mean between evaluations)"),
                _series("/val", "validation losses", contents=["+ /val/**", f"- /{ACCURACY}"]),
                _series(f"/{ACCURACY}", "validation description accuracy (0..1)", legend="RightBottom",
                        axis_y=rrb.ScalarAxis(range=(0.0, 1.0))),
                row_shares=[2, 2, 1]),
            rrb.Spatial3DView(origin="/embedding", name="validation behaviour points (PCA of the best checkpoint)"),
            column_shares=[3, 2]),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        rrb.TimePanel(state="collapsed", timeline=STEP),
    )


def entity(prefix: str, name: str) -> str:
    """``val/desc_accuracy`` goes to its own plot; every other series is ``prefix/name``."""
    if prefix == "val" and name.endswith("accuracy"):
        return ACCURACY
    return f"{prefix}/{name[4:] if prefix == 'val' and name.startswith('val_') else name}"


class Recorder:
    def __init__(self, path: Path, run_name: str):
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        self.path = path
        self.run_name = run_name
        # entity -> ([steps], [values]), written as one column each at close()
        self._series: dict[str, tuple[list[int], list[float]]] = {}
        self._points: np.ndarray | None = None

    def scalars(self, step: int, prefix: str, values: dict[str, float]) -> None:
        for name, v in values.items():
            steps, vals = self._series.setdefault(entity(prefix, name), ([], []))
            steps.append(int(step))
            vals.append(float(v))

    def points(self, step: int, points3: np.ndarray) -> None:
        """The validation points of the checkpoint at ``step`` (the best one), shown from the first frame."""
        self._points = np.asarray(points3, np.float32)

    def close(self) -> None:
        stream = rr.RecordingStream("nudge_training", recording_id=self.run_name)
        stream.set_log_time_enabled(False)
        # saving first streams everything logged afterwards into the file
        stream.save(str(self.path), default_blueprint=blueprint())
        stream.send_recording_name(self.run_name)
        for name, (steps, vals) in self._series.items():
            stream.log(name, rr.SeriesLines(names=name.split("/")[-1]), static=True)
            stream.send_columns(name, indexes=[rr.TimeColumn(STEP, sequence=np.asarray(steps, np.int64))],
                                columns=rr.Scalars.columns(scalars=np.asarray(vals, np.float64)))
        if self._points is not None:
            # radii in UI points: the PCA's scale differs from run to run, a dot's size on screen should not
            stream.log("embedding/validation", rr.Points3D(self._points, radii=-2.0, colors=[(40, 120, 230)]),
                       static=True)
        stream.flush()
        stream.disconnect()
