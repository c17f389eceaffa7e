"""Time series of a call's trajectories: every state field over time, grouped by unit (reacher: joint
angles in rad, joint rates in rad/s; nav2d: x and y in cells), the motor torques that executed the
realized one, and the tracking error (realized minus decoded), each group on its own plot with its unit.

Entity tree, on the ``step`` and ``time`` time lines, one entity per plot and trajectory (``<line>``:
original, adjusted, realized, or one λ such as ``lambda_2``) holding one scalar per field of the group, in
layout order (reacher ``series/rad/adjusted``: theta1, theta2): ``series/<group>/<line>``,
``series/torque/<line>`` (one per motor, in actuator order), ``series/tracking/<line>`` (one per
positional field) and ``series/tracking_tip/<line>``. A trajectory's second field is drawn in a deeper
shade of its colour, so that theta1 and theta2 tell apart without reading the legend. :func:`groups` names the plots; the blueprint shows one view per
group it returns, and a group is only logged where the call has its data (torques and tracking error need
a verified call).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import rerun as rr

from nudge.domains import Domain
from nudge.errors import InvalidInput

SERIES = "series"
TORQUE, TRACKING, TRACKING_TIP = "torque", "tracking", "tracking_tip"


@dataclass(frozen=True)
class Group:
    # entity under series/, e.g. "rad"
    key: str
    # the plot's title, e.g. "theta1, theta2 (rad)"
    title: str


def _slug(unit: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in unit)


def _shown(domain: Domain, unit: str) -> tuple[str, float]:
    """A field's unit as shown, and the factor to it: plane units in the CLI's (nav2d: arena -> cells)."""
    return (domain.display_unit, float(domain.display_scale)) if unit == domain.plane_unit else (unit, 1.0)


def state_groups(domain: Domain) -> list[tuple[Group, list[int]]]:
    """The state fields grouped by unit, in layout order: (group, the fields' columns)."""
    by_unit: dict[str, list[int]] = {}
    for k, f in enumerate(domain.layout.fields):
        by_unit.setdefault(f.unit, []).append(k)
    out = []
    for unit, cols in by_unit.items():
        names = ", ".join(domain.layout.fields[k].name for k in cols)
        out.append((Group(_slug(unit), f"{names} ({_shown(domain, unit)[0]}) over time"), cols))
    return out


def _positional(domain: Domain) -> list[int]:
    """The fields that are not the rate of another (reacher: the angles; nav2d: x, y): what tracking error
    is read on."""
    return [k for k, f in enumerate(domain.layout.fields) if not f.rate_of]


def groups(domain: Domain, verified: bool, torques: bool = True) -> list[Group]:
    """Every plot a recording of ``domain`` shows: the state groups, and for a verified call the tracking
    error and (``torques``: the call came with its controls; a domain with a body model's actuators) the
    torques."""
    out = [g for g, _ in state_groups(domain)]
    if verified:
        if torques and _has_torques(domain):
            out.append(Group(TORQUE, "motor torques (N·m), realized"))
        units = {_shown(domain, domain.layout.fields[k].unit)[0] for k in _positional(domain)}
        out.append(Group(TRACKING, f"tracking error: realized − decoded ({', '.join(sorted(units))})"))
        if domain.display_unit not in units:
            out.append(Group(TRACKING_TIP, f"{domain.plane_point} tracking error ({domain.display_unit})"))
    return out


def torque_range(domain: Domain, actions) -> tuple[float, float] | None:
    """The torque plot's y range (N·m): symmetric, the largest torque of every given ``actions`` (T-1, A)
    rounded up to 1, 2 or 5 x 10^k (the viewer's own fit of that plot drew it zoomed in on a sliver of the
    curves; a few rounded ranges keep the layouts few). None without torques."""
    actions = [a for a in actions if a is not None]
    if not actions or not _has_torques(domain):
        return None
    model = domain.body_model()
    low = np.where(model.actuator_ctrllimited, model.actuator_ctrlrange[:, 0], -np.inf)
    high = np.where(model.actuator_ctrllimited, model.actuator_ctrlrange[:, 1], np.inf)
    torques = np.concatenate([np.clip(np.asarray(a, np.float64), low, high) * model.actuator_gear[:, 0] for a in actions])
    top = max(float(np.abs(torques).max()) * 1.1, 1e-3)
    base = 10 ** np.floor(np.log10(top))
    bound = float(next(m * base for m in (1, 2, 5, 10) if m * base >= top))
    return (-bound, bound)


def _has_torques(domain: Domain) -> bool:
    model = domain.body_model()
    return model is not None and model.nu > 0


def _times(domain: Domain, n: int) -> list:
    steps = np.arange(n)
    return [rr.TimeColumn("step", sequence=steps), rr.TimeColumn("time", duration=steps * domain.layout.dt)]


def shades(colour, n: int) -> list[tuple[int, int, int]]:
    """``colour`` for the first of ``n`` fields, deeper ones after it."""
    c = np.asarray(colour[:3], np.float64)
    return [tuple(int(v) for v in c * (1.0 - 0.45 * k / max(n - 1, 1))) for k in range(n)]


def _lines(rec: rr.RecordingStream, path: str, names: Sequence[str], colours: Sequence, values: np.ndarray, times,
           *, points: bool = False) -> None:
    """One entity, ``values`` (T, k): k series over the time columns ``times``, named and coloured each."""
    values = np.asarray(values, np.float64).reshape(len(values), -1)
    k = values.shape[1]
    style = (rr.SeriesPoints(names=list(names), colors=list(colours), marker_sizes=[2.5] * k) if points
             else rr.SeriesLines(names=list(names), colors=list(colours), widths=[2.0] * k))
    rec.log(path, style, static=True)
    rec.send_columns(path, indexes=times, columns=rr.Scalars.columns(scalars=values))


def log_states(rec: rr.RecordingStream, domain: Domain, lines: Sequence[tuple[str, str, np.ndarray, tuple]],
               *, points: Sequence[str] = ()) -> None:
    """Every field of each trajectory over time. ``lines``: (entity name, legend name, (T, S) trajectory,
    colour); the names in ``points`` are drawn as dots (the realized one, over the decoded line it tracks)."""
    for group, cols in state_groups(domain):
        factor = _shown(domain, domain.layout.fields[cols[0]].unit)[1]
        names = [domain.layout.fields[k].name for k in cols]
        for name, legend, trajectory, colour in lines:
            values = np.asarray(trajectory, np.float64)[:, cols] * factor
            _lines(rec, f"{SERIES}/{group.key}/{name}", [f"{n} {legend}" for n in names], shades(colour, len(cols)),
                   values, _times(domain, len(values)), points=name in points)


TORQUE_COLOURS = ((200, 60, 40), (60, 140, 60), (120, 70, 180), (30, 150, 170))
"""One colour per joint's torque, told apart from the trajectories' grey, blue and orange."""


def log_torques(rec: rr.RecordingStream, domain: Domain, actions: np.ndarray, *,
                line: tuple[str, str] = ("realized", ""), colour=None) -> bool:
    """The joint torques each motor applied, ``actions`` (T-1, A) being the controls held for each step:
    control (clipped to its range) x gear, from the body model's actuators. ``line``: (entity name, legend
    suffix) of the trajectory (Extrapolate's λ); one colour per joint, or shades of ``colour``. False where
    the domain has no actuators or no actions came."""
    if actions is None or not _has_torques(domain):
        return False
    model = domain.body_model()
    actions = np.asarray(actions, np.float64)
    if actions.shape != (domain.layout.length - 1, model.nu):
        raise InvalidInput(f"actions have shape {actions.shape}; expected ({domain.layout.length - 1}, {model.nu}): "
                           "one control per motor for each step")
    low = np.where(model.actuator_ctrllimited, model.actuator_ctrlrange[:, 0], -np.inf)
    high = np.where(model.actuator_ctrllimited, model.actuator_ctrlrange[:, 1], np.inf)
    torques = np.clip(actions, low, high) * model.actuator_gear[:, 0]
    names = [f"{model.joint(int(model.actuator_trnid[a, 0])).name} ({model.actuator(a).name}){line[1]}"
             for a in range(model.nu)]
    colours = shades(colour, model.nu) if colour is not None else [TORQUE_COLOURS[a % len(TORQUE_COLOURS)]
                                                                   for a in range(model.nu)]
    _lines(rec, f"{SERIES}/{TORQUE}/{line[0]}", names, colours, torques, _times(domain, len(torques)))
    return True


def log_tracking(rec: rr.RecordingStream, domain: Domain, decoded: np.ndarray, realized: np.ndarray,
                 colour, *, line: tuple[str, str] | None = None) -> None:
    """Realized minus decoded, per positional field and (where those are not plane units) as the plane
    point's distance, in the units shown. ``line`` as for :func:`log_torques`: one colour per field without
    it, shades of ``colour`` with it."""
    decoded, realized = np.asarray(decoded, np.float64), np.asarray(realized, np.float64)
    name, tag = ("realized", "") if line is None else (line[0], f" {line[1]}")
    cols = _positional(domain)
    factors = [_shown(domain, domain.layout.fields[k].unit)[1] for k in cols]
    units = {_shown(domain, domain.layout.fields[k].unit)[0] for k in cols}
    colours = shades(colour, len(cols)) if line is not None else [TORQUE_COLOURS[i % len(TORQUE_COLOURS)]
                                                                  for i in range(len(cols))]
    _lines(rec, f"{SERIES}/{TRACKING}/{name}", [f"{domain.layout.fields[k].name} error{tag}" for k in cols], colours,
           (realized[:, cols] - decoded[:, cols]) * factors, _times(domain, len(decoded)))
    if domain.display_unit not in units:
        gap = np.linalg.norm(domain.plane_path(realized) - domain.plane_path(decoded), axis=-1) * domain.display_scale
        _lines(rec, f"{SERIES}/{TRACKING_TIP}/{name}", [f"|{domain.plane_point} realized − decoded|{tag}"], [colour],
               gap[:, None], _times(domain, len(gap)))
