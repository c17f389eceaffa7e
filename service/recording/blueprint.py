"""The default blueprint of each kind of recording: what the viewer shows when a file is opened.

A blueprint belongs to an application id in the viewer, so each (domain, call) pair has its own
application id (``nudge-reacher-adjust``...) and its own layout; recordings of one kind share it.

Columns, left to right: the plane (with its axes) and the text, the time series
(``service.recording.series``: one plot per group, only the groups the call has data for), then the body
in 3-D (where the domain has a body model) and the embedding. Layouts are cached by what they depend on
(:class:`Layout`): a handful per kind.
"""

from __future__ import annotations

from dataclasses import dataclass

import rerun.blueprint as rrb

from nudge.domains import Domain

from service.recording import plane_axes, series
from service.recording.arm import ARM
from service.recording.scene import EMBEDDING, LEGEND_ROW, LEGEND_WIDTH, PLANE, STEP, TEXT, TURN, WORDS, bar_height

KINDS = ("adjust", "describe", "extrapolate", "conversation")


@dataclass(frozen=True)
class Layout:
    """What of a call's layout depends on the call, not only on its kind."""

    # the call executed its trajectories: torques and tracking error have plots
    verified: bool = False
    # the body in 3-D has data (a domain with a body model)
    body: bool = False
    # the call came with the controls that executed it: the motor torques have a plot, on this y range (N·m)
    torques: tuple[float, float] | None = None


def application_id(domain: Domain, kind: str) -> str:
    return f"nudge-{domain.name}-{kind}"


def blueprint(domain: Domain, kind: str, layout: Layout = Layout()) -> rrb.Blueprint:
    if kind not in KINDS:
        raise ValueError(f"no layout for recording kind {kind!r}; kinds are {KINDS}")
    texts = {"adjust": [("request", "request")], "describe": [("description", "description")],
             "extrapolate": [("request", "request"), ("lambdas", "every λ")],
             "conversation": [("turn", "this turn"), ("turns", "every turn")]}[kind]
    # the plane and the text under it (the plane view is wider than tall: the text fills the room below),
    # the plots, then the body and the embedding
    left = [_plane_view(domain)] + [rrb.TextDocumentView(origin=f"{TEXT}/{name}", name=title) for name, title in texts]
    right = ([_body_view()] if layout.body else []) + ([] if kind == "conversation" else [_embedding_view()])
    if kind == "describe":
        right.append(rrb.Horizontal(*(_words_view(domain, g) for g in domain.vocab.groups)))
    if kind == "conversation":
        plots = [rrb.TimeSeriesView(origin=f"/{series.SERIES}/turn_end", name=f"where each turn ends ({domain.display_unit})",
                                    plot_legend=rrb.PlotLegend(corner="LeftTop"))]
    else:
        plots = [_series_view(g, layout.torques if g.key == series.TORQUE else None)
                 for g in series.groups(domain, layout.verified, layout.torques is not None)]
    columns = [rrb.Vertical(*left, row_shares=[5] + [3] * (len(left) - 1)), rrb.Vertical(*plots)]
    if right:
        columns.append(rrb.Vertical(*right))
    return rrb.Blueprint(
        rrb.Horizontal(*columns, column_shares=[4, 3, 3][:len(columns)]),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        # hidden: the viewer's top bar holds only its menu and, under a software renderer, a banner
        rrb.TopPanel(state="hidden"),
        # collapsed: the play bar and the cursor, without the streams tree that took a third of the window
        rrb.TimePanel(state="collapsed", timeline=TURN if kind == "conversation" else STEP),
    )


def _series_view(group: series.Group, y_range: tuple[float, float] | None = None) -> rrb.TimeSeriesView:
    return rrb.TimeSeriesView(origin=f"/{series.SERIES}/{group.key}", name=group.title,
                              plot_legend=rrb.PlotLegend(corner="LeftTop"),
                              axis_y=None if y_range is None else rrb.ScalarAxis(range=y_range))


def _plane_view(domain: Domain) -> rrb.Spatial2DView:
    # The view sits at the root so that the transform logged on `plane` (y flipped, scaled to the CLI's
    # units) applies; bounds are in the view's frame: the drawn frame with room for the axes' values left
    # and under it, and on the right for the legend (service.recording.scene.log_legend).
    s = float(domain.display_scale)
    lo, hi = plane_axes.frame(domain)
    left, under, over = plane_axes.margins(domain)
    size = float((hi - lo).max())
    return rrb.Spatial2DView(
        origin="/", contents=f"+ /{PLANE}/**", name=f"{domain.name} plane ({domain.display_unit})",
        visual_bounds=rrb.VisualBounds2D(x_range=[(lo[0] - left) * s, (hi[0] + (LEGEND_WIDTH + LEGEND_ROW) * size) * s],
                                         y_range=[-(hi[1] + over) * s, -(lo[1] - under) * s]))


def _body_view() -> rrb.Spatial3DView:
    return rrb.Spatial3DView(origin=f"/{ARM}", name="arm in 3-D (its MJCF), replaying the executed motion",
                             background=(250, 250, 250),
                             eye_controls=rrb.EyeControls3D(position=(0.0, -0.42, 0.48), look_target=(0.0, 0.0, 0.0),
                                                            eye_up=(0.0, 0.0, 1.0)))


def _embedding_view() -> rrb.Spatial3DView:
    # the view frames what it holds: the call's points and the validation points near them
    # (service.recording.scene.log_embedding_context)
    return rrb.Spatial3DView(origin=f"/{EMBEDDING}", name="embedding (fixed 3-D projection): this call, the "
                                                          "validation points near it")


def _words_view(domain: Domain, group) -> rrb.Spatial2DView:
    n, h = len(group.words), bar_height(group)
    return rrb.Spatial2DView(origin=f"/{WORDS}/{group.name}", name=f"{group.name}: probability of each word",
                             visual_bounds=rrb.VisualBounds2D(x_range=[-1.0, n], y_range=[-1.25 * h, 0.35 * h]))
