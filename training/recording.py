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


TRAIN, VAL = (40, 120, 230), (240, 140, 30)
"""Every plot holds one quantity: the training mean in blue, the validation value in orange."""


def _series(name: str, title: str, contents: list[str], legend: str = "RightTop", **kw) -> rrb.TimeSeriesView:
    # every step of the run on the x axis (the viewer's default window follows the cursor: the last ~1000
    # steps), and the legend where the curves leave room: top right for decaying losses
    everything = rrb.TimeRangeBoundary.infinite()
    return rrb.TimeSeriesView(origin="/", contents=contents, name=title, plot_legend=rrb.PlotLegend(corner=legend),
                              axis_x=rrb.TimeAxis(view_range=TimeRange(start=everything, end=everything)),
                              time_ranges=rrb.VisibleTimeRange(STEP, start=everything, end=everything), **kw)


def quantities(entities) -> list[str]:
    """The quantities of the run's series (``train/pred`` and ``val/pred`` are one: ``pred``), the total
    loss first, in the order they came; the accuracy has its own plot."""
    out = []
    for e in entities:
        if e == ACCURACY:
            continue
        q = e.split("/", 1)[1]
        if q not in out:
            out.append(q)
    return sorted(out, key=lambda q: q != "loss")


def blueprint(entities=(), points: bool = True, key: bool = False) -> rrb.Blueprint:
    """One plot per quantity, training beside validation, each on its own scale (one plot of all 17
    series let the total loss squash the others); the validation points coloured by final position."""
    plots = [_series(q, q if q != "loss" else "total loss", [f"+ /train/{q}", f"+ /val/{q}"]) for q in quantities(entities)]
    if ACCURACY in entities:
        plots.append(_series(ACCURACY, "validation description accuracy (0..1)", [f"+ /{ACCURACY}"],
                             legend="RightBottom", axis_y=rrb.ScalarAxis(range=(0.0, 1.0))))
    side = [rrb.Spatial3DView(origin="/embedding", name="validation behaviour points (PCA of the best checkpoint), "
                                                      "coloured by final position")]
    if key:
        side.append(rrb.Spatial2DView(origin="/", contents="+ /final_position/**",
                                      name="colour key: each point's final position"))
    return rrb.Blueprint(
        rrb.Horizontal(rrb.Grid(*plots) if plots else rrb.Vertical(), rrb.Vertical(*side, row_shares=[3, 2][:len(side)]),
                       column_shares=[3, 2]),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        # hidden: the viewer's top bar holds only its menu and, under a software renderer, a banner
        rrb.TopPanel(state="hidden"),
        rrb.TimePanel(state="collapsed", timeline=STEP),
    )


def colours_of_positions(finals: np.ndarray) -> np.ndarray:
    """(n, 2) final positions -> (n, 3) uint8 colours: the hue turns with the direction from their middle,
    the colour deepens with the distance from it, so neighbouring ends share a colour."""
    import colorsys

    f = np.asarray(finals, np.float64)
    d = f - f.mean(axis=0)
    r = np.linalg.norm(d, axis=1)
    r = r / max(float(r.max()), 1e-12)
    hue = (np.arctan2(d[:, 1], d[:, 0]) / (2 * np.pi)) % 1.0
    return np.array([[int(255 * c) for c in colorsys.hsv_to_rgb(h, 0.25 + 0.75 * rr_, 0.95 - 0.25 * rr_)]
                     for h, rr_ in zip(hue, r)], np.uint8)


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
        # (n, 2) the final positions of the points' trajectories (plane units), and the plane's display scale
        self._finals: np.ndarray | None = None
        self._scale = 1.0

    def scalars(self, step: int, prefix: str, values: dict[str, float]) -> None:
        for name, v in values.items():
            steps, vals = self._series.setdefault(entity(prefix, name), ([], []))
            steps.append(int(step))
            vals.append(float(v))

    def points(self, step: int, points3: np.ndarray, finals: np.ndarray | None = None,
               display_scale: float = 1.0) -> None:
        """The validation points of the checkpoint at ``step`` (the best one), shown from the first frame;
        ``finals`` (n, 2): where each point's trajectory ends (plane units, shown x ``display_scale``), its
        colour, so that the space's structure shows."""
        self._points = np.asarray(points3, np.float32)
        if finals is not None:
            finals = np.asarray(finals, np.float64)
            if finals.shape != (len(self._points), 2):
                raise ValueError(f"finals have shape {finals.shape}; expected ({len(self._points)}, 2), one per point")
        self._finals, self._scale = finals, float(display_scale)

    def close(self) -> None:
        stream = rr.RecordingStream("nudge_training", recording_id=self.run_name)
        stream.set_log_time_enabled(False)
        # saving first streams everything logged afterwards into the file
        stream.save(str(self.path), default_blueprint=blueprint(list(self._series), self._points is not None,
                                                                 self._finals is not None))
        stream.send_recording_name(self.run_name)
        for name, (steps, vals) in self._series.items():
            colour = VAL if name.startswith("val") else TRAIN
            stream.log(name, rr.SeriesLines(names=name.split("/")[0] if name != ACCURACY else "val accuracy",
                                            colors=[colour], widths=[1.5]), static=True)
            stream.send_columns(name, indexes=[rr.TimeColumn(STEP, sequence=np.asarray(steps, np.int64))],
                                columns=rr.Scalars.columns(scalars=np.asarray(vals, np.float64)))
        if self._points is not None:
            # radii in UI points: the PCA's scale differs from run to run, a dot's size on screen should not
            colours = [(40, 120, 230)] if self._finals is None else colours_of_positions(self._finals)
            stream.log("embedding/validation", rr.Points3D(self._points, radii=-2.5, colors=colours), static=True)
            if self._finals is not None:
                # y up: a 2-D view draws y downwards
                stream.log("final_position", rr.Points2D(self._finals * [self._scale, -self._scale], radii=-3.0,
                                                         colors=colours), static=True)
        stream.flush()
        stream.disconnect()
