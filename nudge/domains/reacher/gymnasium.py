"""Gymnasium's Reacher observations and MuJoCo state -> the reacher's state layout (:mod:`.spec`).

A Reacher-v5 observation (``gymnasium/envs/mujoco/reacher_v5.py``, ``_get_obs``) holds the arm's angles
only as cosines and sines, so the angles are read back with ``atan2`` (within ±π) and unwrapped over the
episode (:func:`nudge.inputs.unwrap`: each step's change is the 2π-copy nearest what the joint rates say,
so the shoulder goes on continuously through ±π rather than jumping by 2π):

=====  ===========================  ====================================  ===========================
 obs   Reacher-v5 field             unit                                  state column
=====  ===========================  ====================================  ===========================
 0     cos(qpos[0]), cos(joint0)    1                                     theta1 = atan2(obs 2, obs 0)
 1     cos(qpos[1]), cos(joint1)    1                                     theta2 = atan2(obs 3, obs 1)
 2     sin(qpos[0])                 1                                     (theta1)
 3     sin(qpos[1])                 1                                     (theta2)
 4     target x (qpos[2])           m                                     not in the state (:func:`target_of`)
 5     target y (qpos[3])           m                                     not in the state
 6     qvel[0], joint0's rate       rad/s                                 theta1_dot
 7     qvel[1], joint1's rate       rad/s                                 theta2_dot
 8     fingertip - target, x        m                                     checked against the angles
 9     fingertip - target, y        m                                     checked against the angles
 10    fingertip - target, z        m (Reacher-v4 and earlier, always 0)  ignored
=====  ===========================  ====================================  ===========================

The fingertip columns check that an array really is this layout: the fingertip that the angles put
(:func:`~nudge.domains.reacher.spec.fingertip`) minus the target must match them. ``qpos``/``qvel`` (or
``env.unwrapped.data``) give the angles directly: :func:`from_qpos_qvel`, :func:`state_of`.

A Reacher-v5 episode is the reset observation and 50 steps' (dt 0.02 s): exactly the model's 51 states.
Another length or rate is sent with its dt (``InputLayout``), and the service resamples it
(:mod:`nudge.resampling`). Numpy only: nothing here imports Gymnasium or MuJoCo.
"""

from __future__ import annotations

import numpy as np

from nudge.domains.reacher.spec import DT, LAYOUT, fingertip
from nudge.errors import InvalidInput

OBSERVATION_FIELDS = ("cos_theta1", "cos_theta2", "sin_theta1", "sin_theta2", "target_x", "target_y",
                      "theta1_dot", "theta2_dot", "fingertip_minus_target_x", "fingertip_minus_target_y")
"""Reacher-v5's observation, by name, in order (Reacher-v4 adds ``fingertip_minus_target_z``)."""
V4_FIELDS = OBSERVATION_FIELDS + ("fingertip_minus_target_z",)
"""Reacher-v4's (and v2's) 11-dim observation."""
FINGERTIP_TOLERANCE = 0.01
"""Metres the fingertip columns may differ from the fingertip the angles put. Reacher-v5 reads the
fingertip's position from MuJoCo's kinematics of before the step's last integration, so at speed it lags the
angles: by up to 1.5 mm over 20 episodes of full or random torque (0.7 mm at 19 rad/s); another layout
is off by centimetres to decimetres."""


def _column(names: tuple[str, ...], name: str) -> int:
    return names.index(name)


def _names(observations: np.ndarray) -> tuple[str, ...]:
    width = observations.shape[-1] if observations.ndim == 2 else None
    if width == len(OBSERVATION_FIELDS):
        return OBSERVATION_FIELDS
    if width == len(V4_FIELDS):
        return V4_FIELDS
    raise InvalidInput(f"observations have shape {list(observations.shape)}; expected [steps, 10] (Reacher-v5: "
                       f"{', '.join(OBSERVATION_FIELDS)}) or [steps, 11] (Reacher-v4, with the z difference)")


def from_qpos_qvel(qpos, qvel) -> np.ndarray:
    """(N, nq) qpos and (N, nv) qvel of Reacher's MuJoCo model (joint0, joint1, target x, target y) ->
    (N, 4) float32 states in the layout. qpos holds the true angles: no unwrapping is needed."""
    qpos, qvel = np.atleast_2d(np.asarray(qpos, np.float64)), np.atleast_2d(np.asarray(qvel, np.float64))
    if qpos.shape[-1] < 2 or qvel.shape[-1] < 2 or len(qpos) != len(qvel):
        raise InvalidInput(f"qpos {list(qpos.shape)} and qvel {list(qvel.shape)}; expected [steps, >= 2] each, as "
                           "many steps (joint0, joint1 first)")
    out = np.empty((len(qpos), LAYOUT.state_dim))
    out[:, LAYOUT.column("theta1")], out[:, LAYOUT.column("theta2")] = qpos[:, 0], qpos[:, 1]
    out[:, LAYOUT.column("theta1_dot")], out[:, LAYOUT.column("theta2_dot")] = qvel[:, 0], qvel[:, 1]
    return out.astype(np.float32)


def state_of(data) -> np.ndarray:
    """One state (4,) from a MuJoCo ``MjData`` of Reacher (``env.unwrapped.data``)."""
    return from_qpos_qvel(np.asarray(data.qpos)[None], np.asarray(data.qvel)[None])[0]


def target_of(observations) -> np.ndarray:
    """(2,) the episode's target (metres) from its first observation: it is in no state of the layout."""
    obs = np.atleast_2d(np.asarray(observations, np.float64))
    names = _names(obs)
    return obs[0, [_column(names, "target_x"), _column(names, "target_y")]]


def from_gymnasium(observations, dt: float = DT) -> np.ndarray:
    """(N, 10) Reacher-v5 observations (or (N, 11) Reacher-v4's), ``dt`` seconds apart -> (N, 4) float32
    states in the layout, the angles unwrapped (see the module's table). Raises
    :class:`~nudge.errors.InvalidInput` when the array is not that layout (cosine/sine pairs off the unit
    circle, fingertip columns that disagree with the angles) or holds a non-finite value."""
    from nudge.domains.reacher.domain import REACHER
    from nudge.inputs import unwrap

    obs = np.asarray(observations, np.float64)
    names = _names(obs)
    if not np.isfinite(obs).all():
        i, j = (int(v) for v in np.argwhere(~np.isfinite(obs))[0])
        raise InvalidInput(f"observation {i} holds a non-finite {names[j]} ({obs[i, j]})")
    col = {n: _column(names, n) for n in names}
    angles = []
    for joint in ("theta1", "theta2"):
        c, s = obs[:, col[f"cos_{joint}"]], obs[:, col[f"sin_{joint}"]]
        radius = np.hypot(c, s)
        worst = int(np.argmax(np.abs(radius - 1)))
        if abs(radius[worst] - 1) > 1e-3:
            raise InvalidInput(f"observation {worst}: cos_{joint}² + sin_{joint}² is {radius[worst] ** 2:.4g}, not 1: "
                               f"not a Reacher observation (expected {', '.join(names)})")
        angles.append(np.arctan2(s, c))
    tip = fingertip(angles[0], angles[1]) - obs[:, [col["target_x"], col["target_y"]]]
    off = np.linalg.norm(tip - obs[:, [col["fingertip_minus_target_x"], col["fingertip_minus_target_y"]]], axis=-1)
    if off.max() > FINGERTIP_TOLERANCE:
        worst = int(np.argmax(off))
        raise InvalidInput(f"observation {worst}: the fingertip columns are {off[worst]:.3g} m from the fingertip "
                           f"the angles put: not Reacher-v5's observation layout (expected {', '.join(names)})")
    states = np.empty((len(obs), LAYOUT.state_dim))
    states[:, LAYOUT.column("theta1")], states[:, LAYOUT.column("theta2")] = angles
    states[:, LAYOUT.column("theta1_dot")] = obs[:, col["theta1_dot"]]
    states[:, LAYOUT.column("theta2_dot")] = obs[:, col["theta2_dot"]]
    return unwrap(REACHER, states, dt)[0].astype(np.float32)
