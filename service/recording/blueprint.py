"""The default blueprint of each kind of recording: what the viewer shows when a file is opened.

A blueprint belongs to an application id in the viewer, so each (domain, call) pair has its own
application id (``nudge-reacher-adjust``...) and its own layout; recordings of one kind share it.
"""

from __future__ import annotations

import rerun.blueprint as rrb

from nudge.domains import Domain

from service.recording.scene import EMBEDDING, LAMBDA, LEGEND_ROW, LEGEND_WIDTH, PLANE, STEP, TEXT, WORDS

KINDS = ("adjust", "describe", "extrapolate")


def application_id(domain: Domain, kind: str) -> str:
    return f"nudge-{domain.name}-{kind}"


def blueprint(domain: Domain, kind: str) -> rrb.Blueprint:
    if kind not in KINDS:
        raise ValueError(f"no layout for recording kind {kind!r}; kinds are {KINDS}")
    if kind == "describe":
        words = rrb.Horizontal(*(rrb.BarChartView(origin=f"{WORDS}/{g.name}",
                                                  name=f"{g.name}: {g.words[0]} … none = 0 … {g.words[-1]}")
                                 for g in domain.vocab.groups))
        side = rrb.Vertical(_embedding_view(), rrb.TextDocumentView(origin=f"{TEXT}/description", name="description"),
                            words, row_shares=[2, 3, 2])
    elif kind == "extrapolate":
        side = rrb.Vertical(_embedding_view(), rrb.TextDocumentView(origin=f"{TEXT}/request", name="request"),
                            rrb.TextDocumentView(origin=f"{TEXT}/lambdas", name="every λ"), row_shares=[3, 2, 2])
    else:
        side = rrb.Vertical(_embedding_view(), rrb.TextDocumentView(origin=f"{TEXT}/request", name="request"),
                            row_shares=[3, 2])
    return rrb.Blueprint(
        rrb.Horizontal(_plane_view(domain), side, column_shares=[3, 2]),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        # collapsed: the play bar and the cursor, without the streams tree that took a third of the window
        rrb.TimePanel(state="collapsed", timeline=LAMBDA if kind == "extrapolate" else STEP),
    )


def _plane_view(domain: Domain) -> rrb.Spatial2DView:
    # The view sits at the root so that the transform logged on `plane` (y flipped, scaled to the CLI's
    # units) applies; bounds are in the view's frame: the domain's workspace with a margin, and room on the
    # right for the legend (service.recording.scene.log_legend).
    s = float(domain.display_scale)
    outline = domain.workspace()
    lo, hi = outline.min(axis=0) * s, outline.max(axis=0) * s
    size = float((hi - lo).max())
    margin = 0.08 * size
    return rrb.Spatial2DView(
        origin="/", contents=f"+ /{PLANE}/**", name=f"{domain.name} plane ({domain.display_unit})",
        visual_bounds=rrb.VisualBounds2D(x_range=[lo[0] - margin, hi[0] + (LEGEND_WIDTH + LEGEND_ROW) * size],
                                         y_range=[-hi[1] - margin, -lo[1] + margin]))


def _embedding_view() -> rrb.Spatial3DView:
    # the camera follows z before: the call's point, not the middle of the validation cloud
    return rrb.Spatial3DView(origin=f"/{EMBEDDING}", name="embedding (fixed 3-D projection)",
                             eye_controls=rrb.EyeControls3D(tracking_entity=f"/{EMBEDDING}/before"))
