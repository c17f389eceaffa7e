"""Client results -> the tools' outputs: every plane change in the domain's display unit, arrays inline or
as resources, and notes that tell an agent what to make of the answer and what to do next.

The units are the contract package's (``clients.summary.units``: reacher cm, nav2d cells), the ones the
CLI prints; the words for a change are the server's own renderer (``nudge.asks.render``).
"""

from __future__ import annotations

import math

from clients import results as R
from clients import summary
from clients.mcp import outputs as O
from clients.mcp.arrays import ArrayStore

RECORDING_PREFIX = "nudge://recordings/"
DECIMALS = 3
"""Decimals of a change in display units: 0.01 mm on the reacher, far below what execution resolves."""


def change(xy, domain: str) -> O.Change | None:
    """A change already in display units."""
    if xy is None:
        return None
    dx, dy = float(xy[0]), float(xy[1])
    return O.Change(dx=_round(dx), dy=_round(dy), length=_round(math.hypot(dx, dy)),
                    words=summary.change_words((dx, dy), domain))


def _round(v: float) -> float:
    # + 0.0 turns the -0.0 of a rounded tiny negative into 0.0
    return round(v, DECIMALS) + 0.0


def plane_change(xy, domain: str) -> O.Change | None:
    """A change in plane units (metres, arena units) -> display units."""
    if xy is None:
        return None
    scale = summary.units(domain)[1]
    return change((xy[0] * scale, xy[1] * scale), domain)


def recording(name: str | None) -> O.Recording | None:
    return None if name is None else O.Recording(name=name, uri=RECORDING_PREFIX + name)


def familiarity(f) -> O.Familiarity | None:
    if f is None:
        return None
    return O.Familiarity(familiar=f.familiar, reconstruction_percentile=f.reconstruction_percentile,
                         nearest_percentile=f.nearest_percentile, consistency_percentile=f.consistency_percentile)


def reading(r: R.FeedbackReading | None) -> O.Reading | None:
    if r is None:
        return None
    return O.Reading(label=r.label_text, lam=r.lam, size=r.size, confidence=r.confidence, path=r.path,
                     exact=r.exact, notes=list(r.notes), sized=bool(r.ask and r.ask.sized),
                     steps=r.ask.steps if r.ask else r.lam)


def asked(r: R.FeedbackReading | None, domain: str, lam: float = 1.0) -> O.Change | None:
    """What will be executed, in display units: a sized ask's change, or an unsized reading's nominal step
    times its steps; ``lam`` times that for an extrapolation step."""
    if r is None or r.ask is None:
        return None
    return change((r.ask.dx * lam, r.ask.dy * lam), domain)


def verdict(v: R.VerificationResult | None, domain: str, arrays: ArrayStore) -> O.Verdict | None:
    if v is None:
        return None
    return O.Verdict(passed=v.passed, summary=v.summary, realized=plane_change(v.realized_change, domain),
                     angle_deg=v.angle_deg, angle_threshold_deg=v.angle_threshold_deg, limit=v.limit,
                     executed_by=v.executed_by, realized_states=arrays.out(v.realized), actions=arrays.out(v.actions))


def realization(z: R.Realization | None, domain: str) -> O.Realization | None:
    if z is None:
        return None
    return O.Realization(met=z.met, asked=change(z.asked, domain), realized=change(z.realized, domain),
                         closest=change(z.closest, domain), limit=z.limit, iterations=z.iterations,
                         summary=z.summary, corrected=z.corrected, reprojected=z.reprojected)


# ---- notes: what to make of an answer ------------------------------------------------------------------

def familiarity_notes(f, what: str = "the trajectory") -> list[str]:
    if f is None or f.familiar:
        return []
    return [f"{what} is unfamiliar to the model (reconstruction at the {f.reconstruction_percentile:.0f}th, "
            f"nearest training point at the {f.nearest_percentile:.0f}th percentile): answers are guesses; a "
            f"behaviour like the domain's own (\"example\") is answered reliably"]


def reading_notes(r: R.FeedbackReading | None, unit: str) -> list[str]:
    if r is None or r.path != "encoder":
        return []
    return [f"the text was paraphrase-read as {r.label_text!r} (confidence {r.confidence:.2f}); if that is not "
            f"what you meant, rephrase with the vocabulary from `info`, or send `ask` in {unit}"]


def verdict_notes(v: R.VerificationResult | None, z: R.Realization | None, unit: str) -> list[str]:
    if v is None:
        return ["not executed (verify was false): nothing says the change happens; call again with verify true"]
    if v.passed:
        return []
    if v.limit or (z is not None and z.limit):
        return [f"the workspace does not allow it from this start: {z.limit if z and z.limit else v.limit}; ask "
                f"for less, or in another direction"]
    return [f"the executed change is not the one asked for ({v.summary}); try a smaller change, or a sized "
            f"`ask` in {unit}, and check `read_as`"]


# ---- each tool's answer --------------------------------------------------------------------------------

def adjust_output(r: R.AdjustResult, arrays: ArrayStore) -> O.AdjustOutput:
    unit = summary.units(r.domain)[0]
    v, z = r.verification, r.realization
    return O.AdjustOutput(
        domain=r.domain, unit=unit, read_as=reading(r.reading),
        passed=None if v is None else v.passed, asked=asked(r.reading, r.domain),
        realized=None if v is None else plane_change(v.realized_change, r.domain),
        verification=verdict(v, r.domain, arrays), realization=realization(z, r.domain),
        familiarity=familiarity(r.familiarity), trajectory=arrays.out(r.trajectory), recording=recording(r.recording),
        notes=familiarity_notes(r.familiarity) + reading_notes(r.reading, unit) + verdict_notes(v, z, unit),
    )


def turn_output(r: R.AdjustResult, number: int, token: str, arrays: ArrayStore) -> O.TurnOutput:
    t = r.turn
    out = adjust_output(r, arrays)
    turn = O.TurnOut(number=number, kind=t.kind, read_as=t.read_as, refers_to=list(t.refers_to),
                     own_change=change((t.ask.dx, t.ask.dy), r.domain), total=change((t.total.dx, t.total.dy), r.domain))
    return O.TurnOutput(**dict(out), turn=turn, conversation=token)


def describe_output(r: R.DescribeResult) -> O.DescribeOutput:
    notes = familiarity_notes(r.familiarity_before, "`before`") + familiarity_notes(r.familiarity_after, "`after`")
    if r.confidence < 0.5:
        notes.append(f"the words are unsure (confidence {r.confidence:.2f}): the change may lie between two "
                     f"directions; `change` gives it exactly")
    return O.DescribeOutput(
        domain=r.domain, unit=summary.units(r.domain)[0], text=r.text, sized_text=r.sized_text,
        change=None if r.change is None else change((r.change.dx, r.change.dy), r.domain),
        words=r.feedback.as_dict(), confidence=r.confidence,
        familiarity_before=familiarity(r.familiarity_before), familiarity_after=familiarity(r.familiarity_after),
        recording=recording(r.recording), notes=notes,
    )


def extrapolate_output(r: R.ExtrapolateResult, arrays: ArrayStore) -> O.ExtrapolateOutput:
    unit = summary.units(r.domain)[0]
    steps = [O.Step(lam=s.lam, passed=None if s.verification is None else s.verification.passed,
                    realized=None if s.verification is None else plane_change(s.verification.realized_change, r.domain),
                    verification=verdict(s.verification, r.domain, arrays), trajectory=arrays.out(s.trajectory))
             for s in r.steps]
    failed = [s.lam for s in steps if s.passed is False]
    notes = familiarity_notes(r.familiarity) + reading_notes(r.reading, unit)
    if failed:
        notes.append(f"λ = {', '.join(f'{lam:g}' for lam in failed)} did not execute as asked (see each step's "
                     f"verification): large λ leaves the behaviour the model knows, or the workspace")
    return O.ExtrapolateOutput(domain=r.domain, unit=unit, read_as=reading(r.reading), steps=steps,
                               familiarity=familiarity(r.familiarity), recording=recording(r.recording), notes=notes)


def info_output(info: R.Info) -> O.InfoOutput:
    return O.InfoOutput(
        server_version=info.server_version, default_domain=info.default_domain,
        domains=[domain_out(d) for d in info.domains], max_lambdas=info.limits.max_lambdas,
        max_abs_lambda=info.limits.max_abs_lambda, max_message_bytes=info.limits.max_message_bytes,
    )


def domain_out(d: R.DomainInfo) -> O.DomainOut:
    u = d.understanding
    if d.whole_units:
        tolerance = f"exact whole {d.display_unit}"
    else:
        tolerance = (f"within max({d.length_tolerance_fraction:.0%} of the ask, {d.length_tolerance_min:g} "
                     f"{d.display_unit})")
    return O.DomainOut(
        name=d.name, description=d.description, trajectory_length=d.trajectory_length, dt=d.dt,
        state_fields=[O.StateFieldOut(name=f.name, unit=f.unit, description=f.description, low=f.low, high=f.high)
                      for f in d.state_fields],
        unit=d.display_unit, plane_point=d.plane_point, whole_units=d.whole_units, length_tolerance=tolerance,
        direction_tolerance_deg=d.direction_tolerance_deg,
        step_sizes=[O.StepSizeOut(label=s.label_text, nominal=s.nominal, decoded_median=s.decoded_median)
                    for s in d.step_sizes],
        vocabulary={g.name: list(g.words) for g in d.word_groups}, example_feedback=list(d.example_feedback),
        size_words={} if u is None else {name: list(words) for name, (_, words) in u.sizes.items()},
        free_text=bool(u and u.encoder), model_version=d.model_version,
    )
