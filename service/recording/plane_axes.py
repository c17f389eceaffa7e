"""The plane's furniture: a frame with ticks and their values in the CLI's units (reacher cm, nav2d cells),
a light grid at every tick (nav2d: every cell's lines too), and a scale bar, so that distances on the
plane can be read off it. Static, under ``plane/axes``; values in plane units like everything under
``plane`` (its transform shows them in display units, y up).
"""

from __future__ import annotations

import functools
import math

import numpy as np
import rerun as rr

from nudge.domains import Domain

AXES = "plane/axes"
GRID_COLOUR = (215, 215, 215)
CELL_COLOUR = (232, 232, 232)
AXIS_COLOUR = (110, 110, 110)
DRAW_ORDER = -5.0
"""Under everything else on the plane."""
LABEL_GAP = 0.06
"""Tick labels sit this share of the plane's size outside the frame."""


def nice_step(extent: float, ticks: int = 8) -> float:
    """A 1, 2 or 5 x 10^k step that cuts ``extent`` into about ``ticks`` parts."""
    raw = extent / ticks
    base = 10 ** math.floor(math.log10(raw))
    return min((m * base for m in (1, 2, 5, 10)), key=lambda s: abs(s - raw))


def frame(domain: Domain) -> tuple[np.ndarray, np.ndarray]:
    """The plane's drawn box (lo, hi), plane units: the workspace's bounds, grown by half a cell on a grid
    so that the outermost cells are whole."""
    outline = domain.workspace()
    lo, hi = outline.min(axis=0).astype(np.float64), outline.max(axis=0).astype(np.float64)
    if domain.cell_size:
        lo, hi = lo - domain.cell_size / 2, hi + domain.cell_size / 2
    return lo, hi


def ticks(domain: Domain) -> tuple[float, np.ndarray, np.ndarray]:
    """(step, x ticks, y ticks): the step in display units and the tick positions in plane units, at
    multiples of the step inside the frame."""
    s = float(domain.display_scale)
    lo, hi = frame(domain)
    step = nice_step(float((hi - lo).max()) * s)
    out = []
    for a in range(2):
        first, last = math.ceil(lo[a] * s / step - 1e-9), math.floor(hi[a] * s / step + 1e-9)
        out.append(np.arange(first, last + 1) * step / s)
    return step, out[0], out[1]


def log_axes(rec: rr.RecordingStream, domain: Domain) -> None:
    for path, archetype in _axes(domain):
        rec.log(path, archetype, static=True)


@functools.lru_cache(maxsize=None)
def _axes(domain: Domain) -> tuple:
    """(entity, archetype) pairs of the axes, built once per domain: converting them to Arrow took a tenth
    of a recording's time, and they are the same in every recording of the domain."""
    out = []

    class _Collect:
        def log(self, path, archetype, static):
            out.append((path, archetype))

    _build(_Collect(), domain)
    return tuple(out)


def _build(rec, domain: Domain) -> None:
    lo, hi = frame(domain)
    size = float((hi - lo).max())
    step, xs, ys = ticks(domain)
    if domain.cell_size:
        c = domain.cell_size
        cx = np.arange(lo[0], hi[0] + c / 2, c)
        cy = np.arange(lo[1], hi[1] + c / 2, c)
        cells = [[(x, lo[1]), (x, hi[1])] for x in cx] + [[(lo[0], y), (hi[0], y)] for y in cy]
        rec.log(f"{AXES}/cells", rr.LineStrips2D(cells, colors=[CELL_COLOUR], radii=[-0.5], draw_order=DRAW_ORDER - 1),
                static=True)
    grid = [[(x, lo[1]), (x, hi[1])] for x in xs] + [[(lo[0], y), (hi[0], y)] for y in ys]
    rec.log(f"{AXES}/grid", rr.LineStrips2D(grid, colors=[GRID_COLOUR], radii=[-0.6], draw_order=DRAW_ORDER),
            static=True)
    box = [(lo[0], lo[1]), (hi[0], lo[1]), (hi[0], hi[1]), (lo[0], hi[1]), (lo[0], lo[1])]
    tick = 0.015 * size
    marks = [[(x, lo[1]), (x, lo[1] - tick)] for x in xs] + [[(lo[0], y), (lo[0] - tick, y)] for y in ys]
    rec.log(f"{AXES}/frame", rr.LineStrips2D([box, *marks], colors=[AXIS_COLOUR], radii=[-0.8], draw_order=DRAW_ORDER),
            static=True)
    s, gap = float(domain.display_scale), LABEL_GAP * size
    fmt = (lambda v: f"{v * s:.0f}") if step >= 1 else (lambda v: f"{v * s:g}")
    labels = [fmt(x) for x in xs] + [fmt(y) for y in ys]
    at = [(x, lo[1] - gap) for x in xs] + [(lo[0] - gap, y) for y in ys]
    rec.log(f"{AXES}/values", rr.Points2D(at, radii=[0.0], colors=[AXIS_COLOUR], labels=labels, show_labels=True,
                                         draw_order=DRAW_ORDER), static=True)
    unit = domain.display_unit
    # the scale bar: one tick step long, under the frame's right end
    bar = [(hi[0] - step / s, lo[1] - 2.2 * gap), (hi[0], lo[1] - 2.2 * gap)]
    rec.log(f"{AXES}/scale", rr.LineStrips2D([bar], colors=[(40, 40, 40)], radii=[-2.0], draw_order=DRAW_ORDER),
            static=True)
    rec.log(f"{AXES}/titles", rr.Points2D([((lo[0] + hi[0]) / 2, lo[1] - 2.2 * gap), (bar[0][0] - 0.5 * gap, bar[0][1]),
                                          (lo[0] - 0.4 * gap, hi[1] + 1.0 * gap)],
                                         radii=[0.0], colors=[(40, 40, 40)],
                                         labels=[f"x ({unit})", f"{step:g} {unit}", f"y ({unit})"], show_labels=True,
                                         draw_order=DRAW_ORDER), static=True)


def margins(domain: Domain) -> tuple[float, float, float]:
    """Room (plane units) the axes need left of, under and over the frame (the y axis' title sits over
    it), for the plane view's bounds."""
    lo, hi = frame(domain)
    size = float((hi - lo).max())
    return 2.4 * LABEL_GAP * size, 3.0 * LABEL_GAP * size, 1.8 * LABEL_GAP * size
