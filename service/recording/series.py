"""Time series of a call's trajectories: every state field over time, grouped by unit (reacher: joint
angles in rad, joint rates in rad/s; nav2d: x and y in cells), the motor torques that executed the
realized one, and the tracking error (realized minus decoded), each group on its own plot with its unit.

Entity tree, on the ``step`` and ``time`` time lines: ``series/<group>/<field>/<line>`` (``<line>`` is a
trajectory: original, adjusted, realized, or one λ), ``series/torque/<joint>``, ``series/tracking/<field>``
and ``series/tracking_tip/<plane point>``. :func:`groups` names the plots; the blueprint shows one view per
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
    """The torque plot's y range (N·m): the torques of every given ``actions`` (T-1, A) with a margin; the
    viewer's own fit of that plot drew it zoomed in on a sliver of the curves. None without torques."""
    actions = [a for a in actions if a is not None]
    if not actions or not _has_torques(domain):
        return None
    model = domain.body_model()
    low = np.where(model.actuator_ctrllimited, model.actuator_ctrlrange[:, 0], -np.inf)
    high = np.where(model.actuator_ctrllimited, model.actuator_ctrlrange[:, 1], np.inf)
    torques = np.concatenate([np.clip(np.asarray(a, np.float64), low, high) * model.actuator_gear[:, 0] for a in actions])
    lo, hi = float(torques.min()), float(torques.max())
    pad = max(0.1 * (hi - lo), 1e-3)
    return (lo - pad, hi + pad)


def _has_torques(domain: Domain) -> bool:
    model = domain.body_model()
    return model is not None and model.nu > 0


def _times(domain: Domain, n: int) -> list:
    steps = np.arange(n)
    return [rr.TimeColumn("step", sequence=steps), rr.TimeColumn("time", duration=steps * domain.layout.dt)]


def _line(rec: rr.RecordingStream, path: str, name: str, colour, values: np.ndarray, times, *,
          points: bool = False) -> None:
    style = (rr.SeriesPoints(names=name, colors=[colour], marker_sizes=[2.5]) if points
             else rr.SeriesLines(names=name, colors=[colour], widths=[2.0]))
    rec.log(path, style, static=True)
    rec.send_columns(path, indexes=times, columns=rr.Scalars.columns(scalars=np.asarray(values, np.float64)))


def log_states(rec: rr.RecordingStream, domain: Domain, lines: Sequence[tuple[str, str, np.ndarray, tuple]],
               *, points: Sequence[str] = ()) -> None:
    """Every field of each trajectory over time. ``lines``: (entity name, legend name, (T, S) trajectory,
    colour); the names in ``points`` are drawn as dots (the realized one, over the decoded line it tracks)."""
    for group, cols in state_groups(domain):
        for k in cols:
            f = domain.layout.fields[k]
            factor = _shown(domain, f.unit)[1]
            for name, legend, trajectory, colour in lines:
                values = np.asarray(trajectory, np.float64)[:, k] * factor
                _line(rec, f"{SERIES}/{group.key}/{f.name}/{name}", f"{f.name} {legend}", colour, values,
                      _times(domain, len(values)), points=name in points)


TORQUE_COLOURS = ((200, 60, 40), (60, 140, 60), (120, 70, 180), (30, 150, 170))
"""One colour per joint's torque, told apart from the trajectories' grey, blue and orange."""


def log_torques(rec: rr.RecordingStream, domain: Domain, actions: np.ndarray, *,
                line: tuple[str, str] | None = None, colour=None) -> bool:
    """The joint torques each motor applied, ``actions`` (T-1, A) being the controls held for each step:
    control (clipped to its range) x gear, from the body model's actuators. ``line``: (entity name, legend
    name) of the trajectory when a call has several (Extrapolate's λ), drawn in ``colour``; one colour per
    joint otherwise. False where the domain has no actuators or no actions came."""
    if actions is None or not _has_torques(domain):
        return False
    model = domain.body_model()
    actions = np.asarray(actions, np.float64)
    if actions.shape != (domain.layout.length - 1, model.nu):
        raise InvalidInput(f"actions have shape {actions.shape}; expected ({domain.layout.length - 1}, {model.nu}): "
                           "one control per motor for each step")
    for a in range(model.nu):
        low, high = model.actuator_ctrlrange[a] if model.actuator_ctrllimited[a] else (-np.inf, np.inf)
        torque = np.clip(actions[:, a], low, high) * model.actuator_gear[a, 0]
        joint = model.joint(int(model.actuator_trnid[a, 0])).name
        path, legend = f"{SERIES}/{TORQUE}/{joint}", f"{joint} ({model.actuator(a).name})"
        if line is not None:
            path, legend = f"{path}/{line[0]}", f"{joint} {line[1]}"
        _line(rec, path, legend, colour or TORQUE_COLOURS[a % len(TORQUE_COLOURS)], torque,
              _times(domain, len(torque)))
    return True


def log_tracking(rec: rr.RecordingStream, domain: Domain, decoded: np.ndarray, realized: np.ndarray,
                 colour, *, line: tuple[str, str] | None = None) -> None:
    """Realized minus decoded, per positional field and (where those are not plane units) as the plane
    point's distance, in the units shown. ``line`` as for :func:`log_torques`."""
    decoded, realized = np.asarray(decoded, np.float64), np.asarray(realized, np.float64)
    sub, tag = ("", "") if line is None else (f"/{line[0]}", f" {line[1]}")
    units = set()
    for i, k in enumerate(_positional(domain)):
        f = domain.layout.fields[k]
        unit, factor = _shown(domain, f.unit)
        units.add(unit)
        _line(rec, f"{SERIES}/{TRACKING}/{f.name}{sub}", f"{f.name} error{tag}",
              colour if line is not None else TORQUE_COLOURS[i % len(TORQUE_COLOURS)],
              (realized[:, k] - decoded[:, k]) * factor, _times(domain, len(decoded)))
    if domain.display_unit not in units:
        gap = np.linalg.norm(domain.plane_path(realized) - domain.plane_path(decoded), axis=-1) * domain.display_scale
        _line(rec, f"{SERIES}/{TRACKING_TIP}/{domain.plane_point}{sub}",
              f"|{domain.plane_point} realized − decoded|{tag}", colour, gap, _times(domain, len(gap)))
