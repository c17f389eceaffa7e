"""The body in 3-D, drawn from the domain's MuJoCo model (:meth:`nudge.domains.Domain.body_model`: the
reacher's Reacher-v5 MJCF): every geom as the shape the MJCF gives it (capsule, sphere, cylinder, box,
plane), in its own colour, placed at each state of a trajectory by MuJoCo's forward kinematics
(``mj_kinematics``), so the view replays the motion on the ``step`` and ``time`` time lines.

Entity tree: ``arm/geoms/<geom name>`` one shape each (static, in the geom's own frame) with a Transform3D
per step (static for geoms that never move); ``arm/traces/<name>`` the plane point's path of a
trajectory (static), for the paths the plane view shows. The MJCF's target body is placed at the target
the caller hands in (the reacher's: where the ask sends the end, see ``scene.target``).

MuJoCo is imported here, not at the recorder's import: a domain without a body model never loads it.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
import rerun as rr

from nudge.domains import Domain

ARM = "arm"
GEOMS, TRACES = f"{ARM}/geoms", f"{ARM}/traces"

PLANE_HALF_SIZE_MAX = 1.5
"""A plane geom is drawn no larger than this many times the reach of the world's fixed geoms: the MJCF's
ground (1 m half-size around a 0.21 m arm in a 0.3 m arena) would make the arm a speck."""


def log_body(rec: rr.RecordingStream, domain: Domain, trajectory: np.ndarray, *, target=None,
             traces: Sequence[tuple[str, np.ndarray, tuple]] = (), times: list | None = None) -> bool:
    """The body replaying ``trajectory`` (T, S); ``traces``: (name, trajectory, colour) paths of the plane
    point drawn beside it; ``times``: the time columns of the states (default: ``step`` and ``time``).
    False (nothing logged) for a domain without a body model."""
    model = domain.body_model()
    if model is None:
        return False
    import mujoco

    qpos = domain.body_qpos(trajectory, target)
    data = mujoco.MjData(model)
    steps = len(qpos)
    xpos = np.empty((steps, model.ngeom, 3))
    xmat = np.empty((steps, model.ngeom, 9))
    for t in range(steps):
        data.qpos[:] = qpos[t]
        mujoco.mj_kinematics(model, data)
        xpos[t], xmat[t] = data.geom_xpos, data.geom_xmat
    quat = quaternions(xmat.reshape(steps, model.ngeom, 3, 3))
    index = np.arange(steps)
    if times is None:
        times = [rr.TimeColumn("step", sequence=index), rr.TimeColumn("time", duration=index * domain.layout.dt)]
    for g in range(model.ngeom):
        path = f"{GEOMS}/{model.geom(g).name or f'geom{g}'}"
        rec.log(path, _shapes(model)[g], static=True)
        if np.allclose(xpos[:, g], xpos[0, g]) and np.allclose(quat[:, g], quat[0, g]):
            rec.log(path, rr.Transform3D(translation=xpos[0, g], quaternion=quat[0, g]), static=True)
        else:
            rec.send_columns(path, indexes=times,
                             columns=rr.Transform3D.columns(translation=xpos[:, g], quaternion=quat[:, g]))
    height = float(xpos[-1, -1, 2]) if model.ngeom else 0.0
    for name, tr, colour in traces:
        path = domain.plane_path(tr)
        rec.log(f"{TRACES}/{name}", rr.LineStrips3D([np.column_stack([path, np.full(len(path), height)])],
                                                    colors=[colour], radii=[-1.5]), static=True)
    return True


def quaternions(m: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotation matrices -> (..., 4) unit quaternions in rerun's order (x, y, z, w), each from
    its largest diagonal case (Shepperd's method: no division by a small number)."""
    m = np.asarray(m, np.float64)
    t = np.stack([1 + m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2], 1 + m[..., 0, 0] - m[..., 1, 1] - m[..., 2, 2],
                  1 - m[..., 0, 0] + m[..., 1, 1] - m[..., 2, 2], 1 - m[..., 0, 0] - m[..., 1, 1] + m[..., 2, 2]], -1)
    case = t.argmax(-1)
    r = np.sqrt(np.maximum(np.take_along_axis(t, case[..., None], -1)[..., 0], 1e-300))
    a, b, c = m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]
    d, e, f = m[..., 0, 1] + m[..., 1, 0], m[..., 0, 2] + m[..., 2, 0], m[..., 1, 2] + m[..., 2, 1]
    cases = [np.stack([a / r, b / r, c / r, r], -1), np.stack([r, d / r, e / r, a / r], -1),
             np.stack([d / r, r, f / r, b / r], -1), np.stack([e / r, f / r, r, c / r], -1)]
    q = np.choose(case[..., None], cases) * 0.5
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


_SHAPES: dict[int, tuple] = {}
"""id(model) -> each geom's shape, built once per model (models are compiled once per process)."""


def _shapes(model) -> tuple:
    shapes = _SHAPES.get(id(model))
    if shapes is None:
        reach = _reach(model)
        shapes = _SHAPES[id(model)] = tuple(_shape(model, g, reach) for g in range(model.ngeom))
    return shapes


def _reach(model) -> float:
    """How far from the origin the world's fixed solid geoms come (the reacher's arena walls), metres; 1 m
    where there are none."""
    import mujoco

    fixed = [g for g in range(model.ngeom)
             if model.geom_bodyid[g] == 0 and model.geom_type[g] != mujoco.mjtGeom.mjGEOM_PLANE]
    if not fixed:
        return 1.0
    return float((np.abs(model.geom_pos[fixed, :2]).max(axis=-1) + model.geom_size[fixed].max(axis=-1)).max())


def _shape(model, g: int, reach: float):
    """Geom ``g`` in its own frame, as MuJoCo defines it: ``size`` is (radius, half-length) for capsules and
    cylinders along the geom's z axis, the radius of a sphere, the half-sizes of a box and a plane."""
    import mujoco

    kind, size = model.geom_type[g], model.geom_size[g]
    colour = [np.clip(model.geom_rgba[g] * 255, 0, 255).astype(np.uint8)]
    G = mujoco.mjtGeom
    if kind == G.mjGEOM_CAPSULE:
        # rerun's capsule runs from its translation along +z for `lengths`
        return rr.Capsules3D(lengths=[2 * size[1]], radii=[size[0]], translations=[(0, 0, -size[1])], colors=colour)
    if kind == G.mjGEOM_SPHERE:
        return rr.Ellipsoids3D(half_sizes=[(size[0],) * 3], colors=colour, fill_mode="solid")
    if kind == G.mjGEOM_ELLIPSOID:
        return rr.Ellipsoids3D(half_sizes=[size[:3]], colors=colour, fill_mode="solid")
    if kind == G.mjGEOM_CYLINDER:
        return rr.Cylinders3D(lengths=[2 * size[1]], radii=[size[0]], colors=colour, fill_mode="solid")
    if kind == G.mjGEOM_PLANE:
        half = [min(s if s > 0 else np.inf, PLANE_HALF_SIZE_MAX * reach) for s in size[:2]]
        return rr.Boxes3D(half_sizes=[(half[0], half[1], 1e-4)], colors=colour, fill_mode="solid")
    # boxes, and anything else (a mesh, a height field) as its bounding box
    return rr.Boxes3D(half_sizes=[size[:3]], colors=colour, fill_mode="solid")
