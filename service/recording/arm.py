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
"""A plane geom is drawn no larger than this many times the reach of the other geoms: the MJCF's ground
(1 m half-size around a 0.21 m arm) would make the arm a speck when the view frames the scene."""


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
    quat = np.empty((steps, model.ngeom, 4))  # rerun's order: x, y, z, w
    q = np.empty(4)
    for t in range(steps):
        data.qpos[:] = qpos[t]
        mujoco.mj_kinematics(model, data)
        xpos[t] = data.geom_xpos
        for g in range(model.ngeom):
            mujoco.mju_mat2Quat(q, data.geom_xmat[g])
            quat[t, g] = (q[1], q[2], q[3], q[0])
    reach = _reach(model, xpos)
    index = np.arange(steps)
    if times is None:
        times = [rr.TimeColumn("step", sequence=index), rr.TimeColumn("time", duration=index * domain.layout.dt)]
    for g in range(model.ngeom):
        path = f"{GEOMS}/{model.geom(g).name or f'geom{g}'}"
        rec.log(path, _shape(model, g, reach), static=True)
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


def _reach(model, xpos: np.ndarray) -> float:
    """How far from the origin the non-plane geoms ever come (their positions plus their size), metres."""
    import mujoco

    solid = [g for g in range(model.ngeom) if model.geom_type[g] != mujoco.mjtGeom.mjGEOM_PLANE]
    if not solid:
        return 1.0
    extent = np.abs(xpos[:, solid, :2]).max(axis=0).max(axis=-1) + model.geom_size[solid].max(axis=-1)
    return float(extent.max())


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
