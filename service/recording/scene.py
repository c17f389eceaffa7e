"""What a recording draws, one function per piece, each logging onto a given stream.

Entity tree (the blueprint in ``service.recording.blueprint`` shows one view per subtree):

- ``plane/...``: the domain's plane. Values are logged in its units (``Domain.plane_unit``: reacher metres,
  nav2d arena units); ``plane`` carries a transform that shows them in the CLI's units
  (``Domain.display_scale``: reacher cm, nav2d cells) with y flipped, because Rerun's 2D view draws y
  downwards and ignores ViewCoordinates (rerun issue #1387). ``plane/legend`` names the colours, right of
  the workspace; nothing on the data is labelled, so no label covers another.
  ``plane/<name>/path`` is a path (static), ``plane/<name>/position`` the current position per step and
  ``plane/<name>/arm`` the body's links (``Domain.links``: the reacher's arm) (shoulder -> elbow -> fingertip) per step, on the time lines
  ``step`` (state index) and ``time`` (seconds, step x layout.dt).
- ``embedding/...``: the 3-D view of the embedding (``EmbeddingContext``): the validation points, the
  points before and after, the feedback as an arrow.
- ``text/...`` and ``words/...``: documents, logs and per-group bar charts.
"""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np
import rerun as rr

from nudge.domains import Domain
from nudge.errors import InvalidInput

from service.recording import plane_axes
from service.recording.context import EmbeddingContext

STEP, TIME, LAMBDA, TURN = "step", "time", "lambda_index", "turn"
"""Time line names: state index, seconds, index into an Extrapolate call's λ values, a conversation's turn."""

COLORS = {
    "original": (70, 70, 70),
    "adjusted": (40, 120, 230),
    "realized": (240, 140, 30),
    "before": (70, 70, 70),
    "after": (40, 120, 230),
    "extrapolated": (40, 120, 230),
    "feedback": (220, 40, 60),
    "context": (170, 170, 170, 120),
    "workspace": (90, 90, 90),
    "target": (200, 30, 30),
}

WIDTH = {"original": 2.0, "before": 2.0, "adjusted": 3.0, "after": 3.0, "extrapolated": 3.0, "realized": 1.2}
"""Line radii (UI points) per path: the executed path is drawn thin over the thick decoded one it tracks,
so both stay visible where they coincide (they do, to a fraction of a millimetre, when tracking works)."""
DRAW_ORDER = {"workspace": 0.0, "target": 2.0, "all_lambdas": 5.0, "original": 10.0, "before": 10.0, "adjusted": 20.0, "after": 20.0,
              "extrapolated": 20.0, "realized": 30.0, "feedback": 40.0, "legend": 50.0}
"""What is drawn over what on the plane: the feedback arrow over every path, the executed over the decoded."""

PLANE, EMBEDDING, TEXT, WORDS = "plane", "embedding", "text", "words"
REALIZED = "realized"


# --- the plane -----------------------------------------------------------------------------------------

def log_plane_frame(rec: rr.RecordingStream, domain: Domain) -> None:
    """The plane's frame: shown in the CLI's units (``Domain.display_scale``: reacher cm, nav2d cells), y up."""
    s = float(domain.display_scale)
    rec.log(PLANE, rr.Transform3D(scale=[s, -s, 1.0]), static=True)
    rec.log(f"{PLANE}/workspace", rr.LineStrips2D([domain.workspace()], colors=[COLORS["workspace"]],
                                                  radii=[-0.5]), static=True)
    plane_axes.log_axes(rec, domain)


def target(domain: Domain, original: np.ndarray, asked) -> np.ndarray:
    """Where the ask sends the end (plane units): the original's reached end (:meth:`Domain.reference_final`)
    moved by the asked change, snapped to a cell on a grid. The recording's target: a Reacher-v5 episode's
    own target is in neither the trajectory (its layout holds the joints only) nor the request, so the
    one target a call knows is the one its feedback names."""
    goal = domain.reference_final(original) + np.asarray(asked, np.float64)
    if domain.cell_size:
        lo, hi = domain.workspace().min(axis=0), domain.workspace().max(axis=0)
        goal = np.clip(np.rint(goal / domain.cell_size) * domain.cell_size, lo, hi)
    return goal


def log_target(rec: rr.RecordingStream, domain: Domain, goal) -> None:
    """The target as a bullseye (nav2d: its cell outlined too), under the paths."""
    goal = np.asarray(goal, np.float64)
    order = DRAW_ORDER["target"]
    if domain.cell_size:
        rec.log(f"{PLANE}/target/cell", rr.Boxes2D(centers=[goal], sizes=[(domain.cell_size,) * 2],
                                                   colors=[COLORS["target"]], radii=[-2.0], draw_order=order),
                static=True)
    rec.log(f"{PLANE}/target/mark", rr.Points2D([goal, goal, goal], radii=[-11.0, -7.5, -3.5],
                                                colors=[COLORS["target"], (255, 255, 255), COLORS["target"]],
                                                draw_order=[order, order + 0.1, order + 0.2]), static=True)


def log_legend(rec: rr.RecordingStream, domain: Domain, entries: Sequence[tuple[str, tuple]]) -> None:
    """A key to the plane's colours, in a column right of the workspace (where no path goes), so that no
    label sits on the data or on another label. ``entries``: (text, colour), top to bottom."""
    outline = domain.workspace()
    lo, hi = outline.min(axis=0), outline.max(axis=0)
    size = float((hi - lo).max())
    row = LEGEND_ROW * size
    # labels are drawn centred under their dot: the column's middle, half the legend's width right of the edge
    x = hi[0] + 0.5 * LEGEND_WIDTH * size
    positions = [(x, hi[1] - k * row) for k in range(len(entries))]
    rec.log(f"{PLANE}/legend", rr.Points2D(positions, colors=[c for _, c in entries], radii=[-6.0],
                                           draw_order=DRAW_ORDER["legend"],
                                           labels=[t for t, _ in entries], show_labels=True), static=True)


LEGEND_ROW = 0.09
"""Legend rows apart, as a share of the workspace's size."""
LEGEND_WIDTH = 0.8
"""The legend column's width right of the workspace, as a share of its size (the plane view makes room)."""


def log_path(rec: rr.RecordingStream, domain: Domain, name: str, trajectory: np.ndarray, *,
             color=None) -> None:
    """One trajectory on the plane: its whole path and end (static) and, per step, its position and arm.
    Unlabelled: the legend (:func:`log_legend`) names the colours."""
    color = color or COLORS[name]
    path = domain.plane_path(trajectory)  # (T, 2)
    width, order = WIDTH.get(name, 1.5), DRAW_ORDER.get(name, 10.0)
    rec.log(f"{PLANE}/{name}/path", rr.LineStrips2D([path], colors=[color], radii=[-width], draw_order=order),
            static=True)
    rec.log(f"{PLANE}/{name}/end", rr.Points2D(path[-1:], colors=[color], radii=[-1.5 * width - 1.5],
                                               draw_order=order), static=True)
    steps = np.arange(len(path))
    times = [rr.TimeColumn(STEP, sequence=steps), rr.TimeColumn(TIME, duration=steps * domain.layout.dt)]
    rec.send_columns(f"{PLANE}/{name}/position", indexes=times,
                     columns=rr.Points2D.columns(positions=path, colors=[color] * len(path),
                                                 radii=[-5.0] * len(path), draw_order=[order] * len(path)))
    if name == REALIZED:
        # the executed states as dots over the decoded line they track (the two coincide when tracking
        # works), and the walk so far at each step: the motion move by move
        rec.log(f"{PLANE}/{name}/states", rr.Points2D(path, colors=[color], radii=[-2.5], draw_order=order + 1),
                static=True)
        rec.send_columns(f"{PLANE}/{name}/trail", indexes=times,
                         columns=rr.LineStrips2D.columns(strips=[path[:t + 1] for t in steps],
                                                         colors=[color] * len(path), radii=[-2.0] * len(path),
                                                         draw_order=[order] * len(path)))
    links = domain.links(trajectory)
    if links is not None:
        rec.send_columns(f"{PLANE}/{name}/arm", indexes=times,
                         columns=rr.LineStrips2D.columns(strips=links, colors=[color] * len(path),
                                                         radii=[-1.5 * width] * len(path),
                                                         draw_order=[order] * len(path)))


def log_plane_arrow(rec: rr.RecordingStream, name: str, origin, vector, static: bool = True) -> None:
    rec.log(f"{PLANE}/{name}", rr.Arrows2D(origins=[origin], vectors=[vector], colors=[COLORS["feedback"]],
                                           radii=[-2.0], draw_order=DRAW_ORDER["feedback"]), static=static)


def requested_change(domain: Domain, words: Mapping[str, str]) -> np.ndarray:
    """The (x, y) displacement on the plane the parsed words ask for."""
    label = tuple(g.words.index(words[g.name]) for g in domain.vocab.groups)
    return domain.direction_of(label)


# --- the embedding -------------------------------------------------------------------------------------

NEAREST_CONTEXT = 60
"""Validation points kept around a call at least: the embedding view frames what it holds, and the whole
cloud made the call's own points specks at its middle."""
CONTEXT_REACH = 1.0
"""Validation points within this many times the call's own spread (of its projected points) are kept too."""


def log_embedding_context(rec: rr.RecordingStream, ctx: EmbeddingContext, focus=None) -> None:
    """The validation points, static: around the call's points ``focus`` (k, D) only (the nearest
    :data:`NEAREST_CONTEXT`, and all within :data:`CONTEXT_REACH` times the call's spread), so that the view,
    which frames everything it holds, frames the call; all of them without ``focus``."""
    points = ctx.points
    if focus is not None:
        call = ctx.project(np.stack([np.asarray(z, np.float32) for z in focus]))
        distance = np.linalg.norm(points - call.mean(axis=0), axis=1)
        spread = float(np.ptp(call, axis=0).max()) if len(call) > 1 else 0.0
        k = min(NEAREST_CONTEXT, len(points))
        reach = max(CONTEXT_REACH * spread, float(np.partition(distance, k - 1)[k - 1]) if k else 0.0)
        points = points[distance <= reach]
    rec.log(f"{EMBEDDING}/validation", rr.Points3D(points, colors=[COLORS["context"]], radii=[-1.5]), static=True)


def log_point(rec: rr.RecordingStream, ctx: EmbeddingContext, name: str, z) -> None:
    """Unlabelled: the points before and after sit close together in 3-D and their labels would overlap
    whatever the camera; the text panel's key (:func:`embedding_key`) names the colours."""
    rec.log(f"{EMBEDDING}/{name}", rr.Points3D(ctx.project(z)[None], colors=[COLORS[name]], radii=[-9.0]),
            static=True)


def log_embedding_arrow(rec: rr.RecordingStream, ctx: EmbeddingContext, name: str, z, v) -> None:
    """The vector ``v`` applied at ``z``, as seen through the projection: project(z+v) - project(z)."""
    rec.log(f"{EMBEDDING}/{name}", rr.Arrows3D(origins=ctx.project(z)[None], vectors=ctx.project_vector(z, v)[None],
                                               colors=[COLORS["feedback"]]), static=True)


def log_lambda_line(rec: rr.RecordingStream, ctx: EmbeddingContext, points) -> None:
    """The line z_before + λ·v through every λ's point (static)."""
    rec.log(f"{EMBEDDING}/lambda_line", rr.LineStrips3D([ctx.project(points)], colors=[COLORS["extrapolated"]]),
            static=True)


# --- one λ of an Extrapolate call, at the current `lambda_index` ----------------------------------------

def log_lambda_fan(rec: rr.RecordingStream, domain: Domain, trajectories: Sequence[np.ndarray],
                   colours: Sequence[tuple]) -> None:
    """Every λ's decoded path and end, static and shaded by λ (``colours``, one each): the whole answer is on
    the plane at the first frame, and the order of the λ values reads off the shade."""
    paths = [domain.plane_path(t) for t in trajectories]
    rec.log(f"{PLANE}/all_lambdas", rr.LineStrips2D(paths, colors=list(colours), radii=[-1.6],
                                                    draw_order=DRAW_ORDER["all_lambdas"]), static=True)
    rec.log(f"{PLANE}/all_lambdas_ends", rr.Points2D([p[-1] for p in paths], colors=list(colours), radii=[-3.5],
                                                     draw_order=DRAW_ORDER["all_lambdas"]), static=True)


def log_lambda(rec: rr.RecordingStream, domain: Domain, ctx: EmbeddingContext, lam: float, trajectory,
               realized, point) -> None:
    """The decoded (and realized) path, its end and arm pose, its point in the embedding (labelled with λ:
    the one label of the 3-D view)."""
    color = COLORS["extrapolated"]
    final = domain.final_position(trajectory)
    width, order = WIDTH["extrapolated"], DRAW_ORDER["extrapolated"]
    rec.log(f"{PLANE}/extrapolated/path", rr.LineStrips2D([domain.plane_path(trajectory)], colors=[color],
                                                          radii=[-width], draw_order=order))
    rec.log(f"{PLANE}/extrapolated/position", rr.Points2D(final[None], colors=[color], radii=[-5.0], draw_order=order))
    links = domain.links(trajectory[-1:])
    if links is not None:
        rec.log(f"{PLANE}/extrapolated/arm", rr.LineStrips2D(links, colors=[color], radii=[-0.6 * width],
                                                             draw_order=order))
    if realized is not None:
        rec.log(f"{PLANE}/realized/path", rr.LineStrips2D([domain.plane_path(realized)], radii=[-WIDTH["realized"]],
                                                          colors=[COLORS["realized"]],
                                                          draw_order=DRAW_ORDER["realized"]))
    else:
        rec.log(f"{PLANE}/realized/path", rr.Clear(recursive=False))
    rec.log(f"{EMBEDDING}/extrapolated", rr.Points3D(ctx.project(point)[None], colors=[color], radii=[-6.0],
                                                     labels=[f"λ = {lam:.3g}"], show_labels=True))


def lambda_table(domain: Domain, lambdas, trajectories, realized, start) -> str:
    """Every λ in one markdown table, in the CLI's units: where the decoded (and realized) path ends and
    how far that is from where the caller's trajectory ends."""
    u = domain.display_unit
    rows = [f"| index | λ | decoded end ({u}) | moved ({u}) | realized end ({u}) |", "|---|---|---|---|---|"]
    for k, (lam, t, r) in enumerate(zip(lambdas, trajectories, realized)):
        final = domain.final_position(t)
        real = "not verified" if r is None else fmt_point(domain, domain.final_position(r))
        rows.append(f"| {k} | {float(lam):.3g} | {fmt_point(domain, final)} | {fmt_point(domain, final - start)} "
                    f"| {real} |")
    return "\n".join(rows)


# --- text ----------------------------------------------------------------------------------------------

def words_by_group(domain: Domain, words: Sequence) -> dict[str, str]:
    """The parsed words as {group: word}; ``words`` holds one word per group, or (group, word) pairs."""
    groups = [g.name for g in domain.vocab.groups]
    if len(words) != len(groups):
        raise InvalidInput(f"words {tuple(words)} give {len(words)} entries; expected one per group {groups}")
    out = {}
    for g, w in zip(domain.vocab.groups, words):
        if not isinstance(w, str):
            group, w = w
            if group != g.name:
                raise InvalidInput(f"words {tuple(words)} name group {group!r} where {g.name!r} was expected")
        if w not in g.words:
            raise InvalidInput(f"word {w!r} is not in group {g.name!r} ({', '.join(g.words)})")
        out[g.name] = w
    return out


def markdown_summary(summary) -> str:
    """The verification summary as markdown: a line, a table of fields, or a note that there was none."""
    if summary is None or summary == "":
        return "_not verified_"
    if isinstance(summary, Mapping):
        rows = "\n".join(f"| {k} | {v} |" for k, v in summary.items())
        return f"| field | value |\n|---|---|\n{rows}"
    return str(summary)


TARGET_NOTE = ("the original's reached end moved by the asked change (the episode's own target, e.g. Reacher-v5's, "
               "is in neither its states nor the request)")
"""What the drawn target is, for the request's text."""


def log_document(rec: rr.RecordingStream, name: str, markdown: str) -> None:
    rec.log(f"{TEXT}/{name}", rr.TextDocument(markdown, media_type=rr.MediaType.MARKDOWN), static=True)


def words_table(words: Mapping[str, str]) -> str:
    return "| group | word |\n|---|---|\n" + "\n".join(f"| {g} | {w} |" for g, w in words.items())


def bar_height(group) -> float:
    """Screen units of a probability of 1 in a group's bar chart: the bars stand a unit apart, so a
    group of many words gets taller bars, or its chart would be a strip."""
    return max(1.0, len(group.words) / 3.0)


LABELLED_WORDS = 5
"""A group's bars labelled with their word: the most likely ones and "none" (60 labels would overlap)."""


def log_distributions(rec: rr.RecordingStream, domain: Domain, distributions: Mapping[str, np.ndarray]) -> str:
    """A bar chart per word group, each bar named by its word (word k of the group at x = k, y up) and
    the likeliest ones valued; returns the most likely words as markdown."""
    lines = []
    for g in domain.vocab.groups:
        if g.name not in distributions:
            raise InvalidInput(f"distributions name groups {sorted(distributions)}; expected every group "
                               f"{[x.name for x in domain.vocab.groups]}")
        p = np.asarray(distributions[g.name], np.float32)
        if p.shape != (len(g.words),):
            raise InvalidInput(f"the distribution of group {g.name!r} has shape {p.shape}; expected ({len(g.words)},)")
        h = bar_height(g)
        k = np.arange(len(g.words), dtype=np.float64)
        top = np.argsort(p)[::-1][:5]
        # a 2-D view draws y downwards: bars go from 0 to -p·h so that they stand up
        rec.log(f"{WORDS}/{g.name}/bars", rr.Boxes2D(mins=np.stack([k - 0.4, -p * h], axis=1),
                                                     sizes=np.stack([np.full_like(k, 0.8), p * h], axis=1),
                                                     colors=[COLORS["adjusted"]], radii=[-0.5]), static=True)
        shown = sorted(set(top[:LABELLED_WORDS].tolist()) | ({g.words.index("none")} if "none" in g.words else set()))
        rec.log(f"{WORDS}/{g.name}/words", rr.Points2D([(float(j), 0.12 * h) for j in shown], radii=[0.0],
                                                       colors=[(40, 40, 40)], labels=[g.words[j] for j in shown],
                                                       show_labels=True), static=True)
        valued = [j for j in top[:3] if p[j] >= 0.005]  # a "0.00" over an empty bar only hides its word
        rec.log(f"{WORDS}/{g.name}/values", rr.Points2D([(float(j), -float(p[j]) * h - 0.1 * h) for j in valued],
                                                        radii=[0.0], colors=[(40, 40, 40)],
                                                        labels=[f"{p[j]:.2f}" for j in valued], show_labels=True),
                static=True)
        rec.log(f"{WORDS}/{g.name}/axis", rr.LineStrips2D([[(-0.6, 0.0), (len(g.words) - 0.4, 0.0)]],
                                                          colors=[(110, 110, 110)], radii=[-0.8]), static=True)
        lines.append(f"**{g.name}**: " + ", ".join(f"{g.words[k]} {p[k]:.2f}" for k in top))
    return "\n\n".join(lines)


def fmt_point(domain: Domain, p) -> str:
    """A plane point or change in the CLI's units (reacher cm, nav2d cells), e.g. "(+0.2, +4.9)"."""
    shown = [round(float(v) * domain.display_scale, 1) + 0.0 for v in p]  # + 0.0: no "-0.0"
    return "(" + ", ".join(f"{v:+.1f}" for v in shown) + ")"


def embedding_key(rows: Sequence[str]) -> str:
    """What the unlabelled 3-D view shows, colour by colour."""
    return ("**embedding** (the model's fixed 3-D projection): small grey dots = validation behaviour; "
            + "; ".join(rows) + ".")
