"""The reacher arm's equations of motion, identified from the MuJoCo model once per model.

Why: the trackers that do not call MuJoCo for every substep (:mod:`nudge.domains.reacher.batch` over a batch,
:mod:`nudge.domains.reacher.single` for one trajectory) must integrate MuJoCo's own dynamics; reading them
from the model here, once, keeps one source for both. The arm is two hinge joints about z: its mass matrix
depends on the elbow angle only, M(q2) = A + B cos q2 + C sin q2, and with no gravity torque about z, no
springs and no contact, the equations of motion are M(q2) qacc = tau - damping qvel - c(q, qvel) with c
the Coriolis and centrifugal terms, which follow from dM/dq2 (Christoffel symbols). A, B, C are read from
MuJoCo (``mj_fullM`` at three elbow angles) and every term is checked against MuJoCo (``qfrc_bias``,
``qfrc_passive``, ``mj_inverse``) at random states; a model that does not fit is marked inexact, and the
trackers hand it to MuJoCo.

The joint limit (|theta2| <= JOINT1_RANGE, a soft constraint) is the one force this model leaves out: a
trajectory that comes within ``LIMIT_MARGIN`` of it is tracked by :func:`~nudge.domains.reacher.sim.track`.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import mujoco
import numpy as np

from nudge.domains.reacher.sim import ReacherSim
from nudge.domains.reacher.spec import JOINT1_RANGE

LIMIT_MARGIN = 0.05
"""rad: trajectories whose elbow comes this close to the joint limit are tracked by MuJoCo (the constraint)."""
ELBOW_CLEAR = JOINT1_RANGE - LIMIT_MARGIN
"""Largest |theta2| (rad), desired or reached, that the identified dynamics track."""
FIT_TOLERANCE = 1e-9
"""Largest relative misfit of the identified dynamics against MuJoCo's before they are marked inexact."""


@dataclass(frozen=True)
class ArmDynamics:
    # (2, 2) constant part of the mass matrix M(q2) = A + B cos q2 + C sin q2 (armature included)
    A: np.ndarray
    # (2, 2) part of M that goes with cos q2
    B: np.ndarray
    # (2, 2) part of M that goes with sin q2
    C: np.ndarray
    # (2,) joint damping (N·m·s/rad) of joint0, joint1
    damping: np.ndarray
    # (2,) motor gear (N·m per unit of action)
    gear: np.ndarray
    # (2,) lower end of each motor's control range
    low: np.ndarray
    # (2,) upper end of each motor's control range
    high: np.ndarray
    # every term matched MuJoCo's within FIT_TOLERANCE at random states; False: track with MuJoCo
    exact: bool

    def mass(self, q2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(B,) elbow angles -> M (B, 2, 2) and dM/dq2 (B, 2, 2) (for the fit check; the trackers use
        :attr:`coefficients`)."""
        cos, sin = np.cos(q2)[:, None, None], np.sin(q2)[:, None, None]
        return self.A + self.B * cos + self.C * sin, self.C * cos - self.B * sin

    @staticmethod
    def bias(dm: np.ndarray, v0: np.ndarray, v1: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Coriolis and centrifugal forces from dM/dq2 (M depends on q2 only): c_i = sum_jk G_ijk v_j v_k."""
        d00, d01, d11 = dm[:, 0, 0], dm[:, 0, 1], dm[:, 1, 1]
        c0 = v1 * (d00 * v0 + d01 * v1)
        c1 = v1 * (d01 * v0 + d11 * v1) - 0.5 * (d00 * v0 * v0 + 2.0 * d01 * v0 * v1 + d11 * v1 * v1)
        return c0, c1

    @functools.cached_property
    def coefficients(self) -> tuple[tuple[float, float, float], ...]:
        """(M00, M01, M11) of A, B and C as Python floats: loops on scalars or 1-D arrays need no (2, 2)."""
        return tuple((float(x[0, 0]), float(x[0, 1]), float(x[1, 1])) for x in (self.A, self.B, self.C))

    @functools.cached_property
    def packed(self) -> np.ndarray:
        """(17,) float64: the coefficients, damping, gear, low, high, in the order the C kernel of
        :mod:`nudge.domains.reacher.single` reads them (its struct Arm)."""
        return np.array([*sum(self.coefficients, ()), *self.damping, *self.gear, *self.low, *self.high],
                        np.float64)


@functools.lru_cache(maxsize=8)
def identify(model: mujoco.MjModel) -> ArmDynamics:
    """The arm's dynamics in ``model`` (read-only once built: trackers of every thread share it)."""
    sim = ReacherSim(model)
    m0, mpi, mhalf = (_full_m(sim, q2) for q2 in (0.0, math.pi, math.pi / 2))
    a = (m0 + mpi) / 2
    fields = dict(A=a, B=(m0 - mpi) / 2, C=mhalf - a, damping=model.dof_damping[sim._v].copy(),
                  gear=sim._gear.copy(), low=sim._ctrl_low.copy(), high=sim._ctrl_high.copy())
    for x in fields.values():
        x.flags.writeable = False
    guess = ArmDynamics(**fields, exact=False)
    return ArmDynamics(**fields, exact=_misfit(guess, sim, np.random.default_rng(0)) <= FIT_TOLERANCE)


def _full_m(sim: ReacherSim, q2: float) -> np.ndarray:
    sim.reset((0.0, q2), (0.0, 0.0))
    mujoco.mj_forward(sim.model, sim.data)
    full = np.zeros((sim.model.nv, sim.model.nv))
    mujoco.mj_fullM(sim.model, sim.data, full)
    return full[sim._v, sim._v]


def _misfit(dyn: ArmDynamics, sim: ReacherSim, rng: np.random.Generator) -> float:
    """Largest relative difference of mass matrix, bias, passive force and inverse dynamics against
    MuJoCo's at random states."""
    m, d, v_ = sim.model, sim.data, sim._v
    worst = 0.0
    for _ in range(8):
        q = rng.uniform([-math.pi, -2.5], [math.pi, 2.5])
        v = rng.uniform(-20, 20, size=2)
        acc = rng.uniform(-500, 500, size=2)
        sim.reset(q, v)
        mujoco.mj_forward(m, d)
        full = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, full)
        mq, dm = dyn.mass(np.array([q[1]]))
        c = np.array([x[0] for x in dyn.bias(dm, v[0:1], v[1:2])])
        d.qacc[:] = 0.0
        d.qacc[v_] = acc
        mujoco.mj_inverse(m, d)
        ours_inverse = mq[0] @ acc + c + dyn.damping * v
        for ours, theirs in ((mq[0], full[v_, v_]), (c, d.qfrc_bias[v_]), (-dyn.damping * v, d.qfrc_passive[v_]),
                             (ours_inverse, d.qfrc_inverse[v_])):
            worst = max(worst, float(np.abs(ours - theirs).max() / (np.abs(theirs).max() + 1.0)))
    return worst
