"""A caller's trajectory of any length, brought onto the model's time grid: ``layout.length`` states
``layout.dt`` apart, or refused where that would change what the behaviour is.

Feedback speaks of where a behaviour goes and where it ends, so resampling may change how finely it is
sampled but never its path nor its end:

- **Same duration, another rate** (101 states at 0.01 s for the reacher's 51 at 0.02 s): interpolated in
  time. A field whose rate the layout holds (``theta1`` with ``theta1_dot``) is a cubic Hermite spline
  through the states with the rates as its slopes, and the rate is that spline's derivative, so rates stay
  consistent with angles by construction (a ramp stays a ramp, a cubic stays the cubic); other fields are
  linear between states.
- **Shorter** than the model's horizon: held at its last state for the rest (rates 0) when it has come to
  rest there, i.e. when continuing its final motion for the missing time would move the plane point less
  than :attr:`TimeRules.rest`; else refused (it would have gone on). A walk on a grid is held always: a
  shorter walk is one whose agent stopped.
- **Longer**: cut at the horizon when the plane point moves less than ``rest`` after it; else refused
  (the model reads one horizon, and cutting would move the end).
- **Another dt than stated**: where the layout holds rates, the fields' changes must agree with their rates
  times the stated dt (within :data:`DT_AGREEMENT`; the training families agree within 1.2%), else the
  states were recorded at another rate than the request says, and resampling would change every speed.
- **Too coarse** (states further apart than :attr:`TimeRules.max_dt`), **too few** (under 2) or, on a grid
  (:attr:`TimeRules.continuous` false), any ``dt`` but the model's: refused, since the interpolation would
  invent the motion between states, or break the one-cell moves.

A domain's rules are its :class:`~nudge.layout.TimeRules` (``Domain.input_time``). Every refusal is an :class:`~nudge.errors.InvalidInput` naming the figures; :func:`to_model_time` returns
the states and one sentence saying what was done. Shared by the server (``service/transport/inputs.py``)
and clients; numpy only.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from nudge.errors import InvalidInput
from nudge.layout import TimeRules, TrajectoryLayout

if TYPE_CHECKING:
    from nudge.domains.base import Domain


@dataclass(frozen=True)
class Resampled:
    # (layout.length, S) float64 states on the model's time grid
    states: np.ndarray
    # one clause for people, "" when nothing was done (already the model's length and dt)
    note: str
    # whether the states were interpolated, held at the end, or cut
    interpolated: bool = False
    held: bool = False
    cut: bool = False


DT_AGREEMENT = 1.25
"""Largest factor between the dt that a trajectory's changes and rates imply and the dt stated, either way."""
MIN_MOTION = 0.05
"""Least total change (sum of |steps| over the fields with rates, in their units) from which the implied dt is
judged: a trajectory that barely moves says nothing of its rate."""


def implied_dt(states: np.ndarray, dt: float, layout: TrajectoryLayout) -> float | None:
    """The seconds between states that the fields' changes and their rates imply (least squares over every
    step of Δfield = dt · mean of the two rates); None where the layout holds no rates or nothing moves."""
    pairs = layout.rate_pairs()
    if not pairs or len(states) < 2:
        return None
    q, r = [p for p, _ in pairs], [v for _, v in pairs]
    change = np.diff(states[:, q], axis=0).ravel()
    per_second = ((states[:-1, r] + states[1:, r]) / 2).ravel()
    if np.abs(change).sum() < MIN_MOTION or not per_second.any():
        return None
    return float(change @ per_second / (per_second @ per_second))


def duration_text(n: int, dt: float) -> str:
    return f"{n} states at {dt:g} s ({(n - 1) * dt:g} s)"


def hermite(states: np.ndarray, dt: float, times: np.ndarray, layout: TrajectoryLayout) -> np.ndarray:
    """(N, S) states ``dt`` apart, sampled at ``times`` (seconds, within [0, (N - 1) dt]) -> (len(times), S):
    cubic Hermite for each field with a rate in the layout (its rate the spline's derivative), linear for
    the rest."""
    x = np.asarray(states, np.float64)
    n = len(x)
    k = np.clip(np.floor(times / dt).astype(np.int64), 0, n - 2)
    u = np.clip(times / dt - k, 0.0, 1.0)[:, None]
    a, b = x[k], x[k + 1]
    out = a + (b - a) * u  # linear everywhere first; the splined fields are overwritten below
    h00, h10, h01, h11 = 2 * u ** 3 - 3 * u ** 2 + 1, u ** 3 - 2 * u ** 2 + u, -2 * u ** 3 + 3 * u ** 2, u ** 3 - u ** 2
    d00, d10, d01, d11 = 6 * u ** 2 - 6 * u, 3 * u ** 2 - 4 * u + 1, -6 * u ** 2 + 6 * u, 3 * u ** 2 - 2 * u
    for q, r in layout.rate_pairs():
        pa, pb, va, vb = a[:, q:q + 1], b[:, q:q + 1], a[:, r:r + 1] * dt, b[:, r:r + 1] * dt
        out[:, q:q + 1] = h00 * pa + h10 * va + h01 * pb + h11 * vb
        out[:, r:r + 1] = (d00 * pa + d10 * va + d01 * pb + d11 * vb) / dt
    return out


def to_model_time(domain: Domain, states: np.ndarray, dt: float = 0.0, what: str = "trajectory") -> Resampled:
    """(N, S) states ``dt`` seconds apart (0: the layout's dt), in layout units -> the layout's length and dt.
    Raises :class:`InvalidInput` where resampling would change the behaviour (see the module docstring)."""
    layout, rules = domain.layout, domain.input_time
    x = np.asarray(states, np.float64)
    dt = float(dt) or layout.dt
    n, length, model_dt = len(x), layout.length, layout.dt
    horizon = (length - 1) * model_dt
    model = duration_text(length, model_dt)
    if not np.isfinite(dt) or dt <= 0:
        raise InvalidInput(f"{what}: input dt is {dt}; expected seconds between states > 0 (0: the model's "
                           f"{model_dt:g} s)")
    same_dt = abs(dt - model_dt) <= 1e-9 * model_dt
    if n == length and same_dt:
        return Resampled(x, "")
    if not rules.continuous and not same_dt:
        raise InvalidInput(f"{what}: input dt is {dt:g}; {domain.name} states are one move apart "
                           f"(dt {model_dt:g}), so only that dt is accepted: resampling a walk would break its "
                           f"one-cell moves")
    if rules.continuous and dt > rules.max_dt + 1e-12:
        raise InvalidInput(f"{what}: states {dt:g} s apart are too coarse to resample: at most {rules.max_dt:g} s "
                           f"(the model's are {model_dt:g} s); the motion between them would be invented")
    if n < 2 and rules.continuous:
        raise InvalidInput(f"{what} holds {n} state; at least 2 are needed to resample it to the model's {model}")
    if n < 2:
        x = np.concatenate([x, x])  # a walk of no moves: the agent stood there
        n = 2
    implied = implied_dt(x, dt, layout) if rules.continuous else None
    if implied is not None and not 1 / DT_AGREEMENT <= implied / dt <= DT_AGREEMENT:
        rates = ", ".join(layout.fields[v].name for _, v in layout.rate_pairs())
        raise InvalidInput(f"{what}: its states change as if they were {implied:.3g} s apart, not the stated {dt:g} s "
                           f"(its rates {rates} say so, within a factor {DT_AGREEMENT:g}); state the dt the states "
                           f"were recorded at")
    span = (n - 1) * dt
    tol = 1e-6 * model_dt
    path = domain.plane_path(x[None])[0]
    notes, held, cut = [], False, False
    if span > horizon + tol:
        # the plane point after the horizon, against where it is at the horizon
        at = domain.plane_path(hermite(x, dt, np.array([horizon]), layout)[None])[0, 0]
        after = path[np.arange(n) * dt > horizon + tol]
        moved = float(np.max(np.linalg.norm(after - at, axis=-1)))
        if moved > rules.rest:
            raise InvalidInput(
                f"{what} lasts {span:g} s ({duration_text(n, dt)}) and its {domain.plane_point} still moves "
                f"{domain.display(moved)} after the model's {horizon:g} s horizon: cutting it there would change "
                f"where it ends (more than {domain.display(rules.rest)}); send the {horizon:g} s that hold the "
                f"behaviour ({length} states at {model_dt:g} s)")
        cut = True
        notes.append(f"cut at the model's {horizon:g} s horizon (its {domain.plane_point} moves "
                     f"{domain.display(moved)} after it)")
    times = np.arange(length) * model_dt
    inside = times <= span + tol
    out = np.empty((length, x.shape[1]))
    out[inside] = hermite(x, dt, np.minimum(times[inside], span), layout)
    if not inside.all():
        missing = horizon - span
        speed = float(np.linalg.norm(path[-1] - path[-2])) / dt if rules.continuous else 0.0
        if speed * missing > rules.rest:
            raise InvalidInput(
                f"{what} lasts {span:g} s ({duration_text(n, dt)}), {missing:g} s short of the model's {horizon:g} s, "
                f"and its {domain.plane_point} is still moving at the end ({domain.display(speed)}/s): holding it "
                f"there would change where it ends (by about {domain.display(speed * missing)}); send "
                f"{horizon:g} s of it")
        out[~inside] = x[-1]
        for _, r in layout.rate_pairs():
            out[~inside, r] = 0.0
        held = True
        notes.append(f"held at its last state for the last {missing:g} s" if rules.continuous else
                     f"held at its last state for the last {int(round(missing / model_dt))} moves (the walk "
                     "had stopped)")
    interpolated = not same_dt  # at the model's dt every kept state is one of the caller's, as sent
    head = f"resampled from {duration_text(n, dt)} to the model's {model}" if interpolated else \
        f"from {duration_text(n, dt)} to the model's {model}"
    if interpolated:
        splined = [layout.fields[q].name for q, _ in layout.rate_pairs()]
        notes.insert(0, f"cubic Hermite in time on {', '.join(splined)} with their rates as slopes" if splined
                     else "linear in time")
    return Resampled(out, head + (": " + "; ".join(notes) if notes else ""), interpolated, held, cut)
