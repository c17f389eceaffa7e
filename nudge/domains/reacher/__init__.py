"""The reacher domain, spec first: :mod:`.spec` (constants, layout, vocabulary, geometry; the state table)
imports none of the machinery; :mod:`.sim` (MuJoCo), :mod:`.dynamics` (identified from it), :mod:`.single`
and :mod:`.batch` (the trackers, ``_kernel.c`` their C loop) import the spec; :mod:`.domain` serves it and
reaches the machinery only inside the calls that execute a trajectory. :mod:`.gymnasium` reads a caller's
Gymnasium observations (or MuJoCo qpos/qvel) into the state layout."""

from nudge.domains.reacher.domain import REACHER, Reacher
from nudge.domains.reacher.gymnasium import from_gymnasium, from_qpos_qvel, state_of, target_of

__all__ = ["REACHER", "Reacher", "from_gymnasium", "from_qpos_qvel", "state_of", "target_of"]
