"""A caller's own trajectory -> the model's layout: its unit, its angles made continuous, its time grid.

A request that states how its trajectories are laid out (:class:`InputLayout`: the seconds between its
states and the unit of its fields) may send any number of states; :func:`prepare` brings each one into the
model's layout, in this order, or refuses it (:class:`~nudge.errors.InvalidInput`, naming why):

1. **Unit**: a field that accepts the stated unit (``StateField.input_units``: nav2d's "cells", 30 per arena
   unit) is divided into the layout's; a unit no field accepts is refused, naming those that are.
2. **Finite**: a NaN or infinity is refused, naming its state and field.
3. **Unwrapped**: a periodic field (``StateField.period``: the reacher's angles) is made continuous. Each
   step's change is taken as the whole-period copy nearest what the field's rate says it was (the mean of
   the two rates times dt; without a rate, nearest zero, as ``np.unwrap``), so an angle read back from
   ``atan2`` that jumps from +3.1 to -3.1 goes on to 3.18.
4. **Time**: resampled to the model's length and dt (:mod:`nudge.resampling`, which refuses where that
   would change the behaviour).
5. **Turns**: a periodic field is shifted by whole periods so that its first state lies within ±period/2
   (the planar arm's behaviour does not depend on the shoulder's turn count: no change of meaning), and
   must then stay within ±``StateField.wrap_limit``: the reacher's shoulder past ±3.4 rad goes the long
   way round, out of what the model covers, and is refused naming the range.
6. **Layout**: the result passes the layout's own check (ranges, e.g. the elbow's ±3.3 rad).

Answers are in the model's layout (its length, dt and units), whatever the request sent: :attr:`Prepared.note`
says what was done, and :func:`nudge.resampling.to_model_time` / this module are what a client uses to do
the same on its side. Numpy only.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from nudge.errors import InvalidInput
from nudge.resampling import to_model_time

if TYPE_CHECKING:
    from nudge.domains.base import Domain


@dataclass(frozen=True)
class InputLayout:
    """How a request's trajectories are laid out (``nudge.v1.InputLayout``)."""

    # seconds between the caller's states; 0: the model's (the layout's dt)
    dt: float = 0.0
    # the unit of the caller's fields: "" or the layout's own unit, or one a field accepts ("cells")
    unit: str = ""


@dataclass(frozen=True)
class Prepared:
    # (length, S) or (batch, length, S) float32 in the model's layout
    trajectory: np.ndarray
    # what was done, for people ("" when the input was the model's layout already)
    note: str


def units_of(domain: Domain) -> list[str]:
    """Every unit a request may state for ``domain``: the layout's own and the fields' input units."""
    out = []
    for f in domain.layout.fields:
        for name in (f.unit, *(u for u, _ in f.input_units)):
            if name not in out:
                out.append(name)
    return out


def convert_unit(domain: Domain, x: np.ndarray, unit: str, what: str) -> tuple[np.ndarray, str]:
    """(..., S) in ``unit`` -> the layout's units; the clause saying what was done ("" for none)."""
    layout = domain.layout
    if not unit or all(f.unit == unit for f in layout.fields):
        return x, ""
    scales = np.ones(layout.state_dim)
    converted = []
    for j, f in enumerate(layout.fields):
        per = dict(f.input_units).get(unit)
        if per is not None:
            scales[j] = per
            converted.append((f.name, per))
    if not converted:
        shown = repr(unit) if len(unit) <= 32 else f"{unit[:32]!r}... ({len(unit)} characters)"
        raise InvalidInput(f"{what}: unit {shown} is not one {domain.name} reads; expected one of "
                           f"{units_of(domain)} (Info: state_fields' unit and input_units)")
    names = ", ".join(n for n, _ in converted)
    pers = sorted({p for _, p in converted})
    return x / scales, f"{names} from {unit} to {layout.fields[layout.column(converted[0][0])].unit} (÷ {pers[0]:g})"


def unwrap(domain: Domain, x: np.ndarray, dt: float) -> tuple[np.ndarray, str]:
    """(N, S) -> its periodic fields continuous (see the module docstring); the clause saying where."""
    layout = domain.layout
    rate_of = {q: r for q, r in layout.rate_pairs()}
    x = x.copy()
    changed = []
    for j, f in enumerate(layout.fields):
        if not f.period or len(x) < 2:
            continue
        step = np.diff(x[:, j])
        expected = (x[:-1, rate_of[j]] + x[1:, rate_of[j]]) / 2 * dt if j in rate_of else np.zeros_like(step)
        taken = expected + (step - expected + f.period / 2) % f.period - f.period / 2
        jumps = int(np.count_nonzero(np.abs(taken - step) > f.period / 4))
        if jumps:
            x[1:, j] = x[0, j] + np.cumsum(taken)
            changed.append(f"{f.name} at {jumps} state{'s' if jumps > 1 else ''}")
    return x, ("unwrapped " + ", ".join(changed) + " (continuous through ±π)") if changed else ""


def wrap_turns(domain: Domain, x: np.ndarray, what: str) -> tuple[np.ndarray, str]:
    """Shift each periodic field by whole periods so that it lies within its [low, high] and wrap_limit:
    not at all where it does as sent (a limited joint such as the elbow cannot go round: 3.2 rad stays 3.2),
    else by the shift that starts nearest 0; then check its wrap_limit."""
    x = x.copy()
    notes = []
    for j, f in enumerate(domain.layout.fields):
        if not f.period:
            continue
        col = x[:, j]
        limit = f.wrap_limit or np.inf

        def fits(k: int) -> bool:
            lo, hi = col.min() - k * f.period, col.max() - k * f.period
            return f.low <= lo and hi <= f.high and max(-lo, hi) <= limit

        near = int(np.round(col[0] / f.period))
        fitting = [k for k in (near, near - 1, near + 1) if fits(k)]
        turns = 0 if fits(0) else min(fitting, key=lambda k: abs(col[0] - k * f.period)) if fitting else near
        if turns:
            x[:, j] -= turns * f.period
            notes.append(f"{f.name} shifted by {-turns:+d} turn{'s' if abs(turns) > 1 else ''} "
                         f"({-turns * f.period:+.4g} {f.unit}) to start near 0")
        if f.wrap_limit:
            out = np.flatnonzero(np.abs(x[:, j]) > f.wrap_limit)
            if len(out):
                i = int(out[0])
                raise InvalidInput(
                    f"{what} field {f.name!r} reaches {x[i, j]:.3f} {f.unit} at state {i} (from {x[0, j]:.3f} at "
                    f"state 0): it goes the long way round, past the ±{f.wrap_limit:g} {f.unit} this model covers "
                    f"(Info: state_fields' wrap_limit); such behaviour is refused rather than answered badly")
    return x, "; ".join(notes)


def prepare_one(domain: Domain, trajectory, layout: InputLayout, what: str = "trajectory") -> Prepared:
    """One (N, S) trajectory laid out as ``layout`` says -> the model's (length, S) float32."""
    spec = domain.layout
    x = np.asarray(trajectory, np.float64)
    if x.ndim != 2 or x.shape[1] != spec.state_dim or len(x) == 0:
        raise InvalidInput(f"{what} has shape {list(x.shape)}; expected [states, {spec.state_dim}] (any number of "
                           f"states: {', '.join(f.name for f in spec.fields)})")
    bad = ~np.isfinite(x)
    if bad.any():
        i, j = (int(v) for v in np.argwhere(bad)[0])
        raise InvalidInput(f"{what} holds a non-finite value ({x[i, j]}) at state {i}, field {spec.fields[j].name!r}; "
                           "resampling needs every value finite")
    dt = float(layout.dt) or spec.dt
    x, unit_note = convert_unit(domain, x, layout.unit, what)
    x, unwrap_note = unwrap(domain, x, dt)
    resampled = to_model_time(domain, x, dt, what)
    x, turn_note = wrap_turns(domain, resampled.states, what)
    out = spec.validate(x.astype(np.float32), what=what)
    note = "; ".join(n for n in (resampled.note, unit_note, unwrap_note, turn_note) if n)
    return Prepared(out, note)


def prepare(domain: Domain, trajectories, layout: InputLayout, what: str = "trajectory") -> Prepared:
    """(N, S), or a batch (B, N, S) of trajectories alike, -> the model's layout; a batch's note names the
    items whose notes differ from the first's."""
    x = np.asarray(trajectories)
    if x.ndim != 3:
        return prepare_one(domain, x, layout, what)
    items = [prepare_one(domain, t, layout, f"{what}[{i}]") for i, t in enumerate(x)]
    notes = [p.note for p in items]
    note = notes[0] if len(set(notes)) <= 1 else "; ".join(f"[{i}] {n or 'as sent'}" for i, n in enumerate(notes))
    return Prepared(np.stack([p.trajectory for p in items]), note)
