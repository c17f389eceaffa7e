"""The nav2d domain, spec first: :mod:`.spec` (constants, layout, vocabulary; the state table) imports
nothing of the grid; :mod:`.grid` (the recorded walk and the follower that executes a path) imports the
spec; :mod:`.domain` serves both."""

from nudge.domains.nav2d.domain import NAV2D, Nav2D

__all__ = ["NAV2D", "Nav2D"]
