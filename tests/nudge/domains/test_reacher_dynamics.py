"""The arm's dynamics identified from MuJoCo (nudge.domains.reacher.dynamics) fit Reacher-v5's model, and
are marked inexact for a model with a force they leave out."""

from __future__ import annotations

import mujoco
import numpy as np

from nudge.domains.reacher import sim as rs
from nudge.domains.reacher.dynamics import identify


def test_reacher_v5_fits_and_is_identified_once():
    dyn = identify(rs.load_model())
    assert dyn.exact and identify(rs.load_model()) is dyn
    # two hinges about z: the elbow's own inertia does not depend on the elbow angle
    assert abs(dyn.B[1, 1]) < 1e-12 and abs(dyn.C[1, 1]) < 1e-12
    assert dyn.packed.shape == (17,) and not dyn.A.flags.writeable


def test_a_spring_on_the_elbow_does_not_fit():
    model = mujoco.MjModel.from_xml_string(rs.MJCF)
    model.jnt_stiffness[model.joint("joint1").id] = 5.0
    dyn = identify(model)
    assert not dyn.exact
    np.testing.assert_allclose(dyn.A, identify(rs.load_model()).A)  # the mass matrix is the same
