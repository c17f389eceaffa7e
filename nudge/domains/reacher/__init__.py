"""The reacher domain, spec first: :mod:`.spec` (constants, layout, vocabulary, geometry; the state table)
imports none of the machinery; :mod:`.sim` (MuJoCo), :mod:`.dynamics` (identified from it), :mod:`.single`
and :mod:`.batch` (the trackers, ``_kernel.c`` their C loop) import the spec; :mod:`.domain` serves it and
reaches the machinery only inside the calls that execute a trajectory."""

from nudge.domains.reacher.domain import REACHER, Reacher

__all__ = ["REACHER", "Reacher"]
