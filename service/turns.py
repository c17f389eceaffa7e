"""A conversation's turn executed: read against the history the request carries, then adjusted as usual.

Stateless: everything a turn needs is in its request (:class:`nudge.conversation.Conversation`), and its
answer returns the :class:`~nudge.conversation.Turn` the client appends. The turn's words are read by
:func:`nudge.text.turns.read_turn` into a plan: the behaviour it starts from and the change from there (or a
behaviour to return to exactly, for "undo" and "back to the start").

* **Where the robot is:** the request's trajectory, the last turn's executed behaviour as the client
  holds it. "no, I meant left" starts from the behaviour before the last turn instead.
* **Sized changes aim at the conversation's total.** A sized turn's target is what the turn before aimed
  for (its ``intended`` total) plus the turn's own change, so the change executed from where the robot is
  also makes up what earlier turns missed within their tolerance; verification judges that change.
* **Unsized changes** run as any unsized feedback from where the robot is.

Pure like the engine: no gRPC; the transport converts the wire's Conversation and the answer's Turn.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from nudge.asks import Ask, render
from nudge.conversation import Conversation, Turn
from nudge.errors import InvalidInput, NudgeError
from nudge.text.turns import TurnPlan, Units, read_turn
from service.engine import Adjusted, Alive, Engine, Served, check_alive, recording_name
from service.verify import judge_execution

AIM = 0.5
"""A sized turn's realization stops early only within half its tolerance: later turns build on it."""
LEFT_OVER_NOTE = 0.05
"""Least change (display units) that earlier turns left over and a sized turn makes up, worth a note."""


def take_turn(engine: Engine, s: Served, trajectory: np.ndarray, text: str, conv: Conversation, *,
              ask: Ask | None = None, decoding: str = "anchored", verify: bool = False, record: bool = False,
              strict: bool = False, alive: Alive | None = None) -> Adjusted:
    """One turn of ``conv`` from ``trajectory`` (where the robot is), said as ``text`` or as a structured
    ``ask``; the answer's ``turn`` is what the client appends to its turns."""
    d = s.domain
    if decoding != "anchored":
        raise InvalidInput(f"a conversation's turns are decoded anchored (every turn starts where the robot starts); "
                           f"this request asks for {decoding!r}")
    current = s.trajectory(trajectory)
    units = Units(d.display_unit, d.sized_moves)
    n = len(conv.turns)
    if ask is not None:
        if text:
            raise InvalidInput("the request sets both feedback text and a structured ask; send one")
        plan = TurnPlan("new", n, ask, f"{render(ask, d.display_unit, whole=d.sized_moves)} from where the robot is")
    else:
        plan = read_turn(text, conv, units, lambda t: _ask_of(engine.requested(s, t, strict=strict)))
    base = current if plan.base == n else conv.behaviour(plan.base)
    totals = _Totals(s, conv.start)
    if plan.returns:
        out = _return_to(engine, s, current, base, plan.read_as, verify, alive)
        own, intended = totals.of(base, current), conv.intended_after(plan.base)
    else:
        out, own, intended = _change(engine, s, conv, plan, base, totals, decoding, verify, strict, alive)
    # a return is the earlier behaviour itself, exactly (its verification re-executes it and reports)
    executed = base if plan.returns else out.verification.realized if out.verification is not None else out.trajectory
    total = totals.of(executed)
    met = out.realization.met if out.realization is not None else True
    if not (intended.sized and met and (out.verification is None or out.verification.passed)):
        # a target the turn did not reach is no target for the next: it aims from what was measured
        intended = Ask(total.dx, total.dy, sized=False)
    read_as = plan.read_as or (f"{render(own, d.display_unit, whole=d.sized_moves)} from where the robot is"
                               + (f" (after turn {n})" if n else ""))
    out.turn = Turn(d.name, text, own, intended, np.asarray(executed, np.float32), plan.kind, read_as,
                    plan.refers_to, total, None if out.verification is None else bool(out.verification.passed),
                    n if plan.returns else plan.base)
    if engine._recording(record, alive):
        out.recording = _record(engine, s, conv, out.turn)
    return out


def _record(engine: Engine, s: Served, conv: Conversation, last: Turn) -> str:
    """One recording of the conversation so far: the start, then every turn in order on one time line, each
    with what it said, how it was read, what it executed and its verdict."""
    d = s.domain
    turns = []
    for k, t in enumerate(conv.turns + (last,), 1):
        said = repr(t.feedback) if t.feedback else "a structured ask"
        verdict = "" if t.passed is None else ("passed" if t.passed else "failed")
        total = render(t.total, d.display_unit, whole=d.sized_moves) if t.total is not None else ""
        verdict = f"{verdict}; since the start {total}" if verdict else f"since the start {total}"
        asked = None if t.kind in ("undo", "restart") else t.ask.plane(d.display_scale)
        turns.append((f"turn {k}", f"{said}: {t.read_as}", t.executed, verdict, asked))
    return recording_name(engine.recorder.conversation(domain=d, original=conv.start, turns=turns))


class _Totals:
    """Changes of the plane point's final position since the conversation's start, display units."""

    def __init__(self, s: Served, start: np.ndarray):
        self.d = s.domain
        self.start = self.d.reference_final(start)

    def of(self, trajectory: np.ndarray, since: np.ndarray | None = None) -> Ask:
        origin = self.start if since is None else self.d.reference_final(since)
        change = (self.d.reference_final(trajectory) - origin) * self.d.display_scale
        if self.d.sized_moves:
            change = np.rint(change)
        return Ask(float(change[0]) + 0.0, float(change[1]) + 0.0, sized=True)


def _ask_of(fb) -> Ask:
    if fb.ask is None:  # every reading of text carries its ask; a label's own Feedback would not
        raise InvalidInput(f"could not read {fb.text!r} as a change")
    return fb.ask


def _change(engine: Engine, s: Served, conv: Conversation, plan: TurnPlan, base: np.ndarray, totals: _Totals,
            decoding: str, verify: bool, strict: bool, alive: Alive | None):
    """A turn that changes the behaviour it starts from -> (answer, the turn's own change, its intended total)."""
    d = s.domain
    own = plan.ask
    fb_text = None
    if plan.plain:
        fb_text = engine.requested(s, plan.plain, strict=strict)
        own = _ask_of(fb_text)
    before = conv.intended_after(plan.base)
    notes = [plan.read_as] if plan.read_as else []
    if own.sized:
        intended = Ask(before.dx + own.dx, before.dy + own.dy, sized=before.sized)
        executed = own
        if before.sized:
            # aim at the conversation's target: the turn's change plus what earlier turns left over
            here = totals.of(base)
            executed = Ask(intended.dx - here.dx + 0.0, intended.dy - here.dy + 0.0, sized=True)
            left = Ask(executed.dx - own.dx, executed.dy - own.dy, sized=True)
            if left.length >= LEFT_OVER_NOTE:
                notes.append(f"makes up {render(left, d.display_unit, whole=d.sized_moves)} that earlier turns "
                             "left over")
        s.reader.check_reach(executed, f"the turn's change ({render(executed, d.display_unit, whole=d.sized_moves)})")
        out = engine.adjust(s, base, "", decoding=decoding, verify=verify, alive=alive, ask=executed, aim=AIM)
    elif fb_text is not None:
        # an unsized text keeps its own reading (clauses of different sizes are more than one ask)
        out = engine.adjust(s, base, plan.plain, decoding=decoding, verify=verify, alive=alive, strict=strict)
        intended = None
    else:
        out = engine.adjust(s, base, "", decoding=decoding, verify=verify, alive=alive, ask=own)
        intended = None
    reading = out.feedback.reading
    if fb_text is not None and fb_text.reading is not None:
        reading = replace(fb_text.reading, ask=out.feedback.ask if own.sized else fb_text.reading.ask)
    elif reading is not None:
        reading = replace(reading, path="conversation", exact=True)
    if reading is not None:
        reading = replace(reading, notes=tuple(notes) + tuple(n for n in reading.notes if n not in notes))
        out.feedback = replace(out.feedback, reading=reading)
    return out, own, intended if intended is not None else Ask(0.0, 0.0, sized=False)


def _return_to(engine: Engine, s: Served, current: np.ndarray, target: np.ndarray, read_as: str, verify: bool,
               alive: Alive | None) -> Adjusted:
    """"undo" and "back to the start": the answer is an earlier behaviour itself, verified by executing it."""
    d = s.domain
    change = (d.reference_final(target) - d.reference_final(current))
    if float(np.hypot(*change)) * d.display_scale < LEFT_OVER_NOTE:
        change = np.zeros(2)  # the same behaviour again: judged as "stay", with no direction to hold
    shown = Ask(*(change * d.display_scale).tolist(), sized=True)
    if d.sized_moves:
        shown = Ask(*np.rint(change * d.display_scale).tolist(), sized=True)
    fb = s.feedback_of_ask(shown)
    fb = replace(fb, reading=replace(fb.reading, path="conversation", notes=(read_as,)))
    before, familiarity = engine.encode_trajectory(s, current)
    after, _ = engine.encode_trajectory(s, target)
    out = Adjusted(d.name, fb, np.array(target, np.float32), before, after, familiarity, "anchored")
    if verify:
        if engine.verify_fn is None:
            raise NudgeError("verification is not available on this server")
        check_alive(alive)
        out.verification = judge_execution(d, current, out.trajectory, fb.label, 1.0, d.execute(out.trajectory),
                                           asked=change)
        if engine.observer is not None:
            engine.observer.verified(d.name, bool(out.verification.passed))
    return out
