"""A request's ``input_layout`` (nudge.v1.InputLayout) -> its trajectories in the model's layout, and the
answer's ``input_report``: the transport's side of :mod:`nudge.inputs`, which does the work.

Without ``input_layout`` nothing here touches a request: its tensors go to the engine as before (and must be
the model's exact shape).
"""

from __future__ import annotations

import numpy as np

from nudge import wire
from nudge.errors import InvalidInput
from nudge.inputs import InputLayout, Prepared, prepare


def layout_of(request) -> InputLayout | None:
    """The request's InputLayout, or None when it carries none (the model's own layout)."""
    if not request.HasField("input_layout"):
        return None
    m = request.input_layout
    if "conversation" in request.DESCRIPTOR.fields_by_name and request.HasField("conversation"):
        raise InvalidInput("`input_layout` does not go with a `conversation`: its turns are the model's layout, as the "
                           "answers returned them; send the conversation's start in the model's layout (convert it "
                           "with nudge.inputs.prepare, as the client's session does)")
    return InputLayout(dt=m.dt, unit=m.unit)


def tensor(request, field: str, s, layout: InputLayout | None) -> tuple[np.ndarray, Prepared | None]:
    """The request's tensor ``field`` as an array the engine checks: the model's layout, prepared from the
    caller's when ``layout`` is set."""
    spec = s.domain.layout
    x = wire.to_array(getattr(request, field), field, spec.shape)
    if layout is None:
        if x.ndim == 2 and x.shape[1] == spec.state_dim and x.shape[0] != spec.length:
            hint_other_length(spec, x, field)
        return x, None
    prepared = prepare(s.domain, x, layout, field)
    return prepared.trajectory, Report(x.shape, prepared)


def hint_other_length(spec, x: np.ndarray, field: str) -> None:
    """Refuse a trajectory of another length sent without an input_layout, as the layout's check words it,
    saying how such a trajectory is sent."""
    try:
        spec.validate(x, what=field)
    except InvalidInput as e:
        raise InvalidInput(f"{e}; a trajectory of another length, rate or unit is read when the request states "
                           f"its input_layout (dt, unit), and resampled (Info: input_rules)") from None


class Report:
    """What :func:`tensor` did to one tensor: its shape as sent and its preparation."""

    def __init__(self, sent_shape, prepared: Prepared):
        self.sent_shape, self.prepared = tuple(sent_shape), prepared


def reported(out, s, layout: InputLayout | None, *reports: tuple[str, Report | None]):
    """``out`` (a response) with its ``input_report`` filled from the named reports; unchanged without a
    layout."""
    if layout is None:
        return out
    r = out.input_report
    first = reports[0][1]
    r.states = int(first.sent_shape[-2]) if len(first.sent_shape) >= 2 else 0
    r.dt = float(layout.dt) or s.domain.layout.dt
    r.unit = layout.unit
    r.model_states, r.model_dt = s.domain.layout.length, s.domain.layout.dt
    notes = [(name, rep.prepared.note) for name, rep in reports]
    if len({n for _, n in notes}) <= 1:
        r.note = notes[0][1]
    else:
        r.note = "; ".join(f"{name}: {n or 'as sent'}" for name, n in notes)
    return out
