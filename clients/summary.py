"""Readable text for people at the CLI: each result as a few aligned lines.

Units are the domain's own facts (``Domain.display_unit``, ``rmse_unit``...: the client ships the contract
package ``nudge``; Info states the same units, step sizes and tolerances, and ``info`` prints them); a
domain this build does not know (a newer server) is shown in its raw plane units. Changes on the plane are
told in the domain's natural unit (reacher: cm of fingertip travel, nav2d: grid cells) and as a compass
word, with +y as north and +x as east; structured asks and their realization as the server words them
("2.0 cm left and 1.0 cm up", nav2d "3 cells right").
"""

from __future__ import annotations

import numpy as np

from clients import results as R
from nudge.asks import Ask, render
from nudge.domains import DOMAINS, get_domain

COMPASS = ("east", "north-east", "north", "north-west", "west", "south-west", "south", "south-east")
# 8 compass words, counter-clockwise from +x, each covering 45 degrees


def compass(vector) -> str:
    x, y = float(vector[0]), float(vector[1])
    if np.hypot(x, y) < 1e-9:
        return "nowhere"
    k = int(np.round(np.degrees(np.arctan2(y, x)) / 45.0)) % 8
    return COMPASS[k]


def movement(vector, domain: str) -> str:
    """(dx, dy) in plane units -> e.g. "4.9 cm north (dx +0.2, dy +4.9)"."""
    d = DOMAINS.get(domain)
    factor, unit = (1.0, "units") if d is None else (d.display_scale, d.display_unit)
    raw = np.asarray(vector, np.float64) * factor
    # rounding first, then + 0.0, shows -0.04 as +0.0 rather than -0.0
    v = np.round(raw, 1) + 0.0
    return f"{np.hypot(*raw):.1f} {unit} {compass(raw)} (dx {v[0]:+.1f}, dy {v[1]:+.1f})"


def units(domain: str) -> tuple[str, float, bool]:
    """The domain's display unit, display units per plane unit, and whether moves are whole units; a domain
    this build does not know: its raw plane units."""
    d = DOMAINS.get(domain)
    return ("units", 1.0, False) if d is None else (d.display_unit, d.display_scale, d.sized_moves)


def change_words(xy, domain: str) -> str:
    """A change in display units -> the server's words for it: "2.0 cm left and 1.0 cm up"."""
    unit, _, whole = units(domain)
    return render(Ask(float(xy[0]), float(xy[1]), sized=True), unit, whole=whole)


def _steps(steps: float) -> str:
    return "one step" if steps == 1 else f"{steps:g} steps"


def asked_line(a: R.Ask | None, label: str, domain: str) -> str:
    """What will be executed: "2.0 cm left (sized)", "reach higher: one step, about 5.0 cm (unsized)"."""
    if a is None:
        return ""
    if a.sized:
        return f"{change_words((a.dx, a.dy), domain)} (sized)"
    unit, _, whole = units(domain)
    return f"{label}: {_steps(a.steps)}, about {a.length:{'g' if whole else '.1f'}} {unit} (unsized)"


def asked_rows(r) -> list[tuple[str, str]]:
    reading = getattr(r, "reading", None)
    line = "" if reading is None else asked_line(reading.ask, reading.label_text, r.domain)
    return [("asked", line)] if line else []


def realization_line(z: R.Realization, domain: str) -> str:
    """How a sized ask was met: "1.9 cm left (met, 2 iterations)"; not met, why: the workspace's limit
    ("... (not met, 1 iteration: beyond the reach: at most 3.1 cm right from this start)"), or the tolerance
    (whole units: not the exact ask)."""
    done = "nothing measured" if z.realized is None else change_words(z.realized, domain)
    n = f"{z.iterations} iteration{'s' * (z.iterations != 1)}"
    if z.corrected:
        return f"{done} (first decoding failed verification; corrected in execution, {n}" + \
            ("" if z.met else ", still failing") + ")"
    if z.met:
        return f"{done} (met, {n})"
    missed = f"not the exact {units(domain)[0]} asked" if units(domain)[2] else "outside the tolerance"
    return f"{done} (not met, {n}: {z.limit or missed})"


def _rows(rows: list[tuple[str, str]]) -> str:
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"{k.ljust(width)}  {v}" for k, v in rows)


def words(p: R.ParsedFeedback) -> str:
    return ", ".join(f"{g}={w}" for g, w in p.words)


def info_text(info: R.Info) -> str:
    out = [f"nudge server {info.server_version or '(no version)'}, default domain {info.default_domain!r}; "
           f"limits: {info.limits.max_lambdas} lambdas, |lambda| <= {info.limits.max_abs_lambda:g}, "
           f"{info.limits.max_message_bytes} bytes per message"]
    for d in info.domains:
        fields = ", ".join(f"{f.name} ({f.unit})" for f in d.state_fields)
        groups = "; ".join(f"{g.name}: {' '.join(g.words) if len(g.words) <= 8 else f'{g.words[0]} .. {g.words[-1]} ({len(g.words)} words)'}"
                           for g in d.word_groups)
        metrics = ", ".join(f"{k} {v:.4g}" for k, v in sorted(d.metrics.items()))
        out += ["", f"{d.name}: {d.description}", _rows([
            ("trajectory", f"{d.trajectory_length} states x [{fields}], dt {d.dt:g} s"),
            ("vocabulary", groups),
            ("examples", " | ".join(d.example_feedback)),
            ("model", f"{d.model_version} (manifest sha256 {d.model_sha256[:12]}), embedding dim {d.embedding_dim}"),
            ("metrics", metrics or "(none)"),
            ("familiarity", "not stated" if d.familiarity is None else
             f"unfamiliar above the {d.familiarity.threshold_percentile:g}th percentile; at calibration flagged "
             f"{d.familiarity.validation_flag_rate:.1%} of validation, {d.familiarity.random_actions_flag_rate:.1%} "
             f"of random-action and {d.familiarity.wrong_layout_flag_rate:.1%} of wrong-layout behaviour"),
            ("free text", understanding_line(d.understanding)),
            *ask_rows(d),
            *own_rows(d),
        ])]
    return "\n".join(out)


def own_rows(d: R.DomainInfo) -> list[tuple[str, str]]:
    """How the domain takes a caller's own trajectories (--dt, --units): units, periodic fields, resampling."""
    rules = d.input_rules
    if rules is None:
        return []
    units = [f"{f.name} in {u} ({per:g} per {f.unit})" for f in d.state_fields for u, per in f.input_units]
    wrapped = [f"{f.name} every {f.period:.4g} {f.unit}" + (f", within ±{f.wrap_limit:g}" if f.wrap_limit else "")
               for f in d.state_fields if f.period]
    time = (f"any length at --dt up to {rules.max_dt:g} s, resampled to {d.trajectory_length} states at {d.dt:g} s"
            if rules.continuous else f"moves {d.dt:g} apart, any number up to {d.trajectory_length - 1} (a shorter "
            "walk is held where it stopped)")
    rows = [("own data", time)]
    if units:
        rows.append(("other units", "; ".join(units)))
    if wrapped:
        rows.append(("periodic", "; ".join(wrapped) + " (unwrapped; whole turns shifted away)"))
    return rows


def ask_rows(d: R.DomainInfo) -> list[tuple[str, str]]:
    """What a structured ask speaks (Info's display unit), one unsized step per direction, and how a sized ask
    is judged."""
    if not d.display_unit:
        return [("asks", "not stated (a server from before structured asks)")]
    unit = d.display_unit
    rows = [("ask unit", f"{unit} of the final {d.plane_point or 'point'} (dx right, dy up; {d.display_scale:g} per "
                         f"plane unit{'; whole ' + unit + ' only' if d.whole_units else ''})")]
    if d.step_sizes:
        nominal = {s.nominal for s in d.step_sizes}
        decoded = ", ".join(f"{s.label_text} {s.decoded_median:.1f}" for s in d.step_sizes)
        sizes = (f"{nominal.pop():g} {unit} each" if len(nominal) == 1 else
                 ", ".join(f"{s.label_text} {s.nominal:g}" for s in d.step_sizes) + f" {unit}")
        rows.append(("one step", f"{sizes} in the data; as decoded (median, {unit}): {decoded}"))
    rows.append(("sized asks", f"met exactly, in whole {unit}" if d.whole_units else
                 f"met within max({d.length_tolerance_fraction:.0%} of the asked length, "
                 f"{d.length_tolerance_min:g} {unit}) and {d.direction_tolerance_deg:g}° of its direction"))
    return rows


def understanding_line(u: R.Understanding | None) -> str:
    if u is None:
        return "not stated"
    sizes = ("in cells: a number is exact, a size word sizes a move that names none" if u.sized_moves else
             ", ".join(f"{name} λ {lam:g} ('{words[0]}', ...)" for name, (lam, words) in u.sizes.items() if words))
    reader = (f"sentence encoder {u.encoder_version} (refuses below probability {u.threshold:.2f} or similarity "
              f"{u.min_similarity:.2f})" if u.encoder else "grammar and rules only (no sentence encoder)")
    return (f"{reader}; sizes {sizes}; corrections {', '.join(repr(w) for w in u.reversing[:4])}, ...; "
            f"at most {u.max_words} words, {u.max_clauses} clauses")


def reading_line(r: R.FeedbackReading | None) -> str:
    """How the server read the text, in one line: "'move left' at λ 0.5 (small: 'a bit'), by the rules"."""
    if r is None or r.path == "ask":  # no text: the "asked" row says what was sent
        return ""
    size = f"λ {r.lam:.3g} ({r.size}" + (f": {', '.join(repr(w) for w in r.size_words)})" if r.size_words else ")")
    how = {"grammar": "by the grammar", "rules": "by the rules",
           "encoder": f"by the sentence encoder, confidence {r.confidence:.2f}"}
    line = f"{r.label_text!r} at {size}, {how.get(r.path, r.path)}"
    return line + (f"; {'; '.join(r.notes)}" if r.notes else "")


def reading_rows(r) -> list[tuple[str, str]]:
    line = reading_line(getattr(r, "reading", None))
    return [("read as", line)] if line else []


def input_rows(r) -> list[tuple[str, str]]:
    """What the server did to a trajectory sent in the caller's own layout; none for the model's own."""
    report = getattr(r, "input_report", None)
    if report is None:
        return []
    done = report.note or "already the model's layout: nothing to do"
    return [("input", f"{done}; the answer is in the model's layout ({report.model_states} states at "
                      f"{report.model_dt:g} s)")]


def encode_text(r: R.EncodeResult) -> str:
    rows = [("domain", r.domain), *input_rows(r)]
    if r.feedback is not None:
        rows.append(("parsed", f"{r.feedback.text!r} ({words(r.feedback)})"))
        rows += reading_rows(r) + asked_rows(r)
    rows.append(("vector" if r.feedback is not None else "point", np.array2string(r.embedding, precision=3, max_line_width=100)))
    rows.append(("norm", f"{np.linalg.norm(r.embedding):.4f}"))
    rows += familiarity_row(r.familiarity, "trajectory")
    return _rows(rows)


def ordinal(x: float) -> str:
    """41.3 -> "41st"."""
    n = int(round(x))
    suffix = "th" if 10 <= n % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"{n}{suffix}"


def familiarity_row(f, what: str = "input") -> list[tuple[str, str]]:
    """One row saying how familiar a trajectory is; loud when it is not."""
    if f is None:
        return []
    line = (f"reconstruction at the {ordinal(f.reconstruction_percentile)} percentile of validation behaviour, "
            f"nearest training behaviour at the {ordinal(f.nearest_percentile)}, dynamics at the "
            f"{ordinal(f.consistency_percentile)}")
    if f.familiar:
        return [("familiarity", f"familiar {what} ({line})")]
    return [("WARNING", f"the {what} is unlike the behaviour this model was trained on ({line}): "
                        "treat the answer as a guess")]


def verification_rows(v: R.VerificationResult | None, domain: str,
                      realization: R.Realization | None = None) -> list[tuple[str, str]]:
    """The "realized" row (a sized ask's realization first: how it was met) and the verdict."""
    parts = [] if realization is None else [realization_line(realization, domain)]
    if v is not None and v.realized_change is not None:
        d = DOMAINS.get(domain)
        how, factor, unit = ("executed", 1.0, "") if d is None else (d.executed_as, d.rmse_scale, d.rmse_unit)
        if d is not None and v.executed_by in d.executors:  # what ran it, as the server says
            how = d.executors[v.executed_by]
        moved = "" if realization is not None else f"{movement(v.realized_change, domain)} "
        parts.append(f"{moved}{how}, tracking RMSE {v.tracking_rmse * factor:.4f} {unit}")
    rows = [("realized", "; ".join(parts))] if parts else []
    if v is None:
        return rows + [("verified", "not asked (--no-verify)")]
    return rows + [("verified", f"{'PASSED' if v.passed else 'FAILED'}: {v.summary}")]


def adjust_text(r: R.AdjustResult, original: np.ndarray) -> str:
    domain = get_domain(r.domain)
    change = domain.final_position(r.trajectory) - domain.final_position(original)
    rows = [*input_rows(r), ("parsed", f"{r.text!r} ({words(r.feedback)})"), *reading_rows(r), *asked_rows(r),
            ("decoded", f"final {domain.plane_point} moves {movement(change, r.domain)} ({r.decoding})")]
    rows += familiarity_row(r.familiarity, "trajectory")
    rows += verification_rows(r.verification, r.domain, r.realization)
    rows.append(("recording", r.recording or "not asked (--no-record)"))
    return _rows(rows)


def turn_rows(t: R.TurnResult, number: int, domain: str) -> list[tuple[str, str]]:
    """A conversation's turn: how it was read against the earlier turns, and where the conversation stands."""
    verdict = "" if t.passed is None else ("; passed" if t.passed else "; FAILED")
    return [(f"turn {number}", f"{t.kind}: {t.read_as}"),
            ("since the start", f"{change_words((t.total.dx, t.total.dy), domain)}{verdict}")]


def turn_text(t: R.TurnResult, number: int, domain: str) -> str:
    return _rows(turn_rows(t, number, domain))


def session_text(history: list[R.TurnResult], domain: str) -> str:
    """Every turn of a session, oldest first."""
    if not history:
        return "no turns yet: the next `adjust --session` starts from the session's start"
    rows = []
    for k, t in enumerate(history, 1):
        said = repr(t.feedback) if t.feedback else "(a structured ask)"
        rows.append((f"turn {k}", f"{said} -> {t.kind}: {t.read_as}"))
        verdict = "" if t.passed is None else (" (passed)" if t.passed else " (FAILED)")
        rows.append(("", f"since the start: {change_words((t.total.dx, t.total.dy), domain)}{verdict}"))
    return _rows(rows)


def describe_text(r: R.DescribeResult) -> str:
    rows = [*input_rows(r), ("description", f"{r.text!r} ({words(r.feedback)}), confidence {r.confidence:.3f}")]
    if r.sized_text:
        rows.append(("measured", r.sized_text))
    if r.change is not None:
        _, _, whole = units(r.domain)
        # rounded first, then + 0.0: -0.04 shows as 0.0, not -0.0
        digits = 0 if whole else 1
        dx, dy = (f"{round(v, digits) + 0.0:.{digits}f}" for v in (r.change.dx, r.change.dy))
        rows.append(("change", f"{change_words((r.change.dx, r.change.dy), r.domain)} "
                               f"(adjust --dx {dx} --dy {dy} asks for it)"))
    rows += familiarity_row(r.familiarity_before, "before trajectory")
    rows += familiarity_row(r.familiarity_after, "after trajectory")
    for d in r.distributions:
        top = np.argsort(d.probabilities)[::-1][:3]
        rows.append((f"group {d.group}", ", ".join(f"{d.words[i]} {d.probabilities[i]:.3f}" for i in top)))
    rows.append(("recording", r.recording or "not asked (--no-record)"))
    return _rows(rows)


def extrapolate_text(r: R.ExtrapolateResult, original: np.ndarray) -> str:
    domain = get_domain(r.domain)
    start = domain.final_position(original)
    lines = [f"{k} {v}" for k, v in input_rows(r)]
    lines.append(f"parsed {r.feedback.text!r} ({words(r.feedback)}), decoding {r.decoding}")
    lines += [f"read as {line}" for line in [reading_line(r.reading)] if line]
    ask = None if r.reading is None else r.reading.ask
    if ask is not None:
        lines.append(f"asked {asked_line(ask, r.reading.label_text, r.domain)}, times each lambda")
    lines += [f"{k}: {v}" for k, v in familiarity_row(r.familiarity, "trajectory")]
    for s in r.steps:
        change = domain.final_position(s.trajectory) - start
        line = f"lambda {s.lam:+6.2f}  decoded {movement(change, r.domain)}"
        if s.verification is not None:
            v = s.verification
            line += f"  | {'PASSED' if v.passed else 'FAILED'}"
            if v.realized_change is not None:
                line += f", realized {movement(v.realized_change, r.domain)}"
            if v.asked_change is not None:
                line += f" for the asked {change_words(np.asarray(v.asked_change) * units(r.domain)[1], r.domain)}"
            if v.limit:
                line += f" ({v.limit})"
        lines.append(line)
    lines.append(f"recording {r.recording or 'not asked (--no-record)'}")
    return "\n".join(lines)
