"""A conversation in one recording: the original trajectory and every turn after it, in order, on the
``turn`` time line (0 = the original, k = turn k).

What a turn is (:class:`Turn`) comes from the dialogue: its label, the ask's text, the states it executed
and the verdict. The recording draws, per turn, its path on the plane (every turn's path stays, shaded by
turn, so the sequence reads at once), its end and (where the domain has one) its arm; where each turn ends
as two series over turns; the body in 3-D at each turn's final pose; the turn's text, and one table of all
turns.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import rerun as rr

from nudge.domains import Domain
from nudge.errors import InvalidInput

from service.recording import arm, scene
from service.recording.motion import lambda_colours
from service.recording.scene import COLORS, PLANE, TEXT, TURN
from service.recording.series import SERIES

TURN_END = f"{SERIES}/turn_end"


@dataclass(frozen=True)
class Turn:
    # how the turn is named, e.g. "turn 2"
    label: str
    # what was asked, e.g. "move a bit to the left"
    ask: str
    # (T, S) the states the turn executed (realized; the decoded ones where the turn was not executed)
    states: np.ndarray
    # the turn's verdict for people, e.g. "passed: moved 4.8 cm at 3°"; "" when not verified
    verdict: str = ""
    # (2,) the change the ask named, plane units, drawn as the turn's target from the previous end; None: none
    asked: np.ndarray | None = None


def turns_of(items: Sequence) -> list[Turn]:
    """:class:`Turn` objects, or (label, ask, states, verdict[, asked]) tuples, as Turns."""
    out = []
    for k, t in enumerate(items):
        if isinstance(t, Turn):
            out.append(t)
            continue
        try:
            out.append(Turn(*t))
        except TypeError:
            raise InvalidInput(f"turn {k} is {type(t).__name__}; expected a Turn or (label, ask, states, verdict"
                               "[, asked])") from None
    if not out:
        raise InvalidInput("a conversation needs at least one turn")
    return out


def log_conversation(rec: rr.RecordingStream, d: Domain, original: np.ndarray, turns: Sequence[Turn]) -> None:
    """``original`` (T, S) and ``turns`` (states already checked against the layout) on the turn time line."""
    colours = lambda_colours(len(turns))
    scene.log_path(rec, d, "original", original)
    for k, (t, colour) in enumerate(zip(turns, colours), start=1):
        path = d.plane_path(t.states)
        rec.log(f"{PLANE}/turns/{k}", rr.LineStrips2D([path], colors=[colour], radii=[-1.5],
                                                      draw_order=scene.DRAW_ORDER["all_lambdas"]), static=True)
    ends = [d.final_position(original)] + [d.final_position(t.states) for t in turns]
    rows = ["| turn | ask | end (" + d.display_unit + ") | verdict |", "|---|---|---|---|",
            f"| 0 | (the original) | {scene.fmt_point(d, ends[0])} | |"]
    rows += [f"| {k}{'' if t.label == f'turn {k}' else ' · ' + t.label} | {t.ask} | {scene.fmt_point(d, ends[k])} | {t.verdict or 'not verified'} |"
             for k, t in enumerate(turns, start=1)]
    scene.log_document(rec, "turns", f"## Conversation · {d.name}\n\n" + "\n".join(rows))
    for axis, name in enumerate(("x", "y")):
        rec.log(f"{TURN_END}/{name}", rr.SeriesLines(names=f"end {name}", colors=[colours[-1] if axis else COLORS["feedback"]],
                                                     widths=[2.0]), static=True)
        rec.send_columns(f"{TURN_END}/{name}", indexes=[rr.TimeColumn(TURN, sequence=np.arange(len(ends)))],
                         columns=rr.Scalars.columns(scalars=np.array(ends)[:, axis] * d.display_scale))
    for k, t in enumerate([None, *turns]):
        rec.set_time(TURN, sequence=k)
        states = original if t is None else t.states
        colour = COLORS["original"] if t is None else colours[k - 1]
        path = d.plane_path(states)
        rec.log(f"{PLANE}/turn/path", rr.LineStrips2D([path], colors=[colour], radii=[-3.0], draw_order=20.0))
        rec.log(f"{PLANE}/turn/end", rr.Points2D(path[-1:], colors=[colour], radii=[-6.0], draw_order=20.0))
        links = d.links(states[-1:])
        if links is not None:
            rec.log(f"{PLANE}/turn/arm", rr.LineStrips2D(links, colors=[colour], radii=[-2.5], draw_order=20.0))
        if t is not None and t.asked is not None:
            scene.log_plane_arrow(rec, "turn/asked", ends[k - 1], np.asarray(t.asked, np.float64), static=False)
        else:
            rec.log(f"{PLANE}/turn/asked", rr.Clear(recursive=False))
        named = "" if t is None or t.label == f"turn {k}" else f": {t.label}"
        text = ("### turn 0: the original" if t is None else
                f"### turn {k}{named}\n\n**ask**: {t.ask}\n\n**verdict**: {t.verdict or 'not verified'}")
        rec.log(f"{TEXT}/turn", rr.TextDocument(f"{text}\n\n**end**: {scene.fmt_point(d, ends[k])} {d.display_unit}",
                                                media_type=rr.MediaType.MARKDOWN))
    finals = np.stack([original[-1]] + [t.states[-1] for t in turns])
    arm.log_body(rec, d, finals, times=[rr.TimeColumn(TURN, sequence=np.arange(len(finals)))],
                 traces=[("original", original, COLORS["original"])]
                 + [(f"turn_{k}", t.states, c) for k, (t, c) in enumerate(zip(turns, colours), start=1)])
