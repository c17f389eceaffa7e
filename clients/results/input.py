"""What the server did to a request's own trajectories (sent with ``dt=``/``unit=``: any length, rate or
unit) to bring them into the model's layout, which the answer's trajectories are in.
"""

from __future__ import annotations

from dataclasses import dataclass

from nudge.v1 import nudge_pb2 as pb


@dataclass(frozen=True)
class InputReport:
    # one line for people: "resampled from 101 states at 0.01 s (1 s) to the model's 51 states at 0.02 s ..."
    # ("" when the trajectory was the model's layout already)
    note: str
    # the request's trajectory as sent: states, seconds between them, unit ("" the layout's own)
    states: int
    dt: float
    unit: str
    # the model's layout, which the answer's trajectories have
    model_states: int
    model_dt: float


def input_report_in(r) -> InputReport | None:
    """A response's input_report; None when the request sent the model's layout as it is."""
    if not r.HasField("input_report"):
        return None
    m: pb.InputReport = r.input_report
    return InputReport(m.note, m.states, m.dt, m.unit, m.model_states, m.model_dt)


@dataclass(frozen=True)
class InputRules:
    """How a domain resamples a request's own trajectory to its length and dt (Info)."""

    # states are samples of a motion (interpolated in time); False: moves on a grid (only the model's dt)
    continuous: bool
    # coarsest spacing of states still interpolated (seconds)
    max_dt: float
    # how far (display units) the plane point may move over a held or cut stretch
    rest: float


def input_rules_in(d: pb.DomainInfo) -> InputRules | None:
    if not d.HasField("input_rules"):
        return None
    m = d.input_rules
    return InputRules(m.continuous, m.max_dt, m.rest)
