"""Trajectory layout: what one state holds, how many states a trajectory has, checking a trajectory, and how
a domain lets a caller's trajectory of another rate or length be resampled onto it (:class:`TimeRules`).

A trajectory is a float32 array of shape ``(length, len(fields))``: states s_0..s_T, one row each, the
columns in field order. Batches add a leading axis. Networks see exactly this shape; flattening happens
inside the graphs.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np

from nudge.errors import InvalidInput


@dataclass(frozen=True)
class StateField:
    # column name, e.g. "theta1"
    name: str
    # physical unit, e.g. "rad"
    unit: str
    # what the column is, for people and for the discovery RPC
    description: str
    # smallest accepted value (inclusive); the default only rejects absurd inputs
    low: float = -1e3
    # largest accepted value (inclusive)
    high: float = 1e3
    # the field this one is the time derivative of (e.g. "theta1" for "theta1_dot"); "" for none
    rate_of: str = ""
    # The fields below say how a caller's own trajectory is brought into the layout (nudge.inputs), not what
    # the graphs were trained on: they take no part in comparing an export's layout with this build's.
    # values this far apart are the same physical state (an angle: 2π); 0 for none. A caller's series is
    # unwrapped (made continuous) and shifted by whole periods so that its first state is within ±period/2
    period: float = field(default=0.0, compare=False)
    # after that shift, every value must be within ±wrap_limit (what the model covers); 0 for no limit
    # beyond [low, high]
    wrap_limit: float = field(default=0.0, compare=False)
    # other units a request may state for this field: (name, how many of it make one of ``unit``), e.g.
    # ("cells", 30.0) for nav2d's arena units
    input_units: tuple[tuple[str, float], ...] = field(default=(), compare=False)


@dataclass(frozen=True)
class TrajectoryLayout:
    # the columns of one state, in order
    fields: tuple[StateField, ...]
    # number of states, s_0..s_{length-1}
    length: int
    # seconds between consecutive states
    dt: float

    @property
    def state_dim(self) -> int:
        return len(self.fields)

    @property
    def shape(self) -> tuple[int, int]:
        return (self.length, self.state_dim)

    @property
    def flat_dim(self) -> int:
        return self.length * self.state_dim

    def column(self, name: str) -> int:
        for i, f in enumerate(self.fields):
            if f.name == name:
                return i
        raise KeyError(f"no state field {name!r}; fields are {[f.name for f in self.fields]}")

    def validate(self, trajectory, *, batched: bool = False, what: str = "trajectory") -> np.ndarray:
        """Return ``trajectory`` as float32 of shape (length, S), or (n, length, S) if ``batched``.

        Raises :class:`InvalidInput` naming the expected shape, the first non-finite entry, or the first
        value outside its field's range.
        """
        arr = np.asarray(trajectory, dtype=np.float32)
        expected = ("n",) + self.shape if batched else self.shape
        if arr.size == 0:
            raise InvalidInput(f"{what} is empty; expected shape {expected} ({self._columns()})")
        if (batched and (arr.ndim != 3 or arr.shape[1:] != self.shape)) or (not batched and arr.shape != self.shape):
            raise InvalidInput(f"{what} has shape {tuple(arr.shape)}; expected {expected} ({self._columns()})")
        bad = ~np.isfinite(arr)
        if bad.any():
            idx = tuple(int(i) for i in np.argwhere(bad)[0])
            raise InvalidInput(f"{what} holds a non-finite value ({arr[idx]}) at index {idx}; "
                               f"field {self.fields[idx[-1]].name!r}")
        for j, f in enumerate(self.fields):
            col = arr[..., j]
            out = (col < f.low) | (col > f.high)
            if out.any():
                idx = tuple(int(i) for i in np.argwhere(out)[0])
                raise InvalidInput(f"{what} field {f.name!r} is {float(col[idx]):.4g} {f.unit} at state "
                                   f"{idx[-1]}; expected within [{f.low}, {f.high}] {f.unit}")
        return arr

    def _columns(self) -> str:
        return "states x [" + ", ".join(f"{f.name} ({f.unit})" for f in self.fields) + "]"

    def to_json(self) -> dict:
        return {
            "length": self.length,
            "dt": self.dt,
            "fields": [{"name": f.name, "unit": f.unit, "description": f.description,
                        "low": f.low, "high": f.high, "rate_of": f.rate_of} for f in self.fields],
        }

    @classmethod
    def from_json(cls, d: dict) -> "TrajectoryLayout":
        return cls(tuple(StateField(**f) for f in d["fields"]), int(d["length"]), float(d["dt"]))

    def rate_pairs(self) -> list[tuple[int, int]]:
        """(column of a field, column of its time derivative) for every field whose rate the layout holds."""
        return [(self.column(f.rate_of), j) for j, f in enumerate(self.fields) if f.rate_of]

    @functools.cached_property
    def rate_bounds(self) -> tuple[slice | list[int], np.ndarray | None]:
        """The rate fields' columns (a slice where adjacent: indexing gives a view, not a copy) and each one's
        bound, the larger |limit| (at least 1e-9); ``([], None)`` without rate fields. Once per layout: every
        Adjust's error prediction reads them."""
        rates = [j for j, f in enumerate(self.fields) if f.rate_of]
        if not rates:
            return [], None
        bound = np.array([max(abs(self.fields[j].low), abs(self.fields[j].high), 1e-9) for j in rates])
        adjacent = rates == list(range(rates[0], rates[-1] + 1))
        return (slice(rates[0], rates[-1] + 1) if adjacent else rates), bound


@dataclass(frozen=True)
class TimeRules:
    """How a domain's trajectories may be resampled in time (each domain states its own: ``Domain.input_time``)."""

    # time is continuous (states are samples of a motion: interpolate); False: states are moves on a grid,
    # one per layout.dt, and only holding a stopped walk or cutting a resting tail is allowed
    continuous: bool = True
    # coarsest spacing of a caller's states (seconds) that is still interpolated; 0: only the layout's dt
    max_dt: float = 0.0
    # plane units the plane point may move over a held or cut stretch without changing the behaviour's end
    rest: float = 0.0
