"""What the tools take: a trajectory by value or by the name of a built-in example, and the structured ask.

A trajectory is a list of states, each a list of numbers in the order and units of the domain's state
fields (``info`` lists them); ``"example"`` is the domain's built-in expert episode and ``"example_after"``
the one that differs from it by the domain's first example feedback (``clients/examples.py``).
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from clients.examples import TrajectoryFileError, example_trajectory
from clients.results import Ask

EXAMPLES = {"example": "before", "example_after": "after"}
"""Example names a trajectory argument takes -> the client's name for the file (clients/examples.py)."""

States = list[list[float]]


class ArgumentError(ValueError):
    """Arguments refused here, before any call: the schema cannot say them (exactly one of two fields, ...)."""


Trajectory = Annotated[
    States | Literal["example", "example_after"],
    Field(description="The behaviour: a list of states (each a list of numbers, in the order and units of "
                      "the domain's state_fields from `info`, trajectory_length states), or \"example\" "
                      "(the domain's built-in expert episode) or \"example_after\" (that episode changed by "
                      "the domain's first example feedback)."),
]

Domain = Annotated[str, Field(description="The domain: \"reacher\" (a 2-link arm; changes in cm of "
                                          "fingertip travel) or \"nav2d\" (a grid agent; changes in whole "
                                          "cells). `info` lists what the service serves.")]


class AskIn(BaseModel):
    """A change of where the plane point ends (reacher: the fingertip, nav2d: the agent), x right, y up."""

    model_config = ConfigDict(extra="forbid")

    dx: float = Field(0.0, description="Change along x in the domain's display unit (reacher cm, nav2d "
                                       "cells): positive right, negative left.")
    dy: float = Field(0.0, description="Change along y in the display unit: positive up, negative down.")
    sized: bool = Field(True, description="true: (dx, dy) is the change to realize, met in execution within "
                                          "the domain's tolerance (nav2d: exact whole cells); false: only "
                                          "its direction counts, at `steps` one-step sizes.")
    steps: float = Field(1.0, description="Feedback steps of an unsized ask (0.5 is \"a bit\"); ignored when "
                                          "sized.")

    def ask(self) -> Ask:
        return Ask.change(self.dx, self.dy) if self.sized else Ask.direction(self.dx, self.dy, self.steps)


def states(trajectory: States | str, domain: str) -> np.ndarray:
    """A trajectory argument -> a float32 array; the service checks its shape and ranges (and says what it
    expected), so a list is sent as given."""
    if isinstance(trajectory, str):
        try:
            return example_trajectory(domain, EXAMPLES[trajectory])
        except TrajectoryFileError as e:
            raise ArgumentError(str(e)) from None
    widths = sorted({len(s) for s in trajectory})
    if len(widths) > 1:
        raise ArgumentError(f"the trajectory's states hold {widths[0]} to {widths[-1]} numbers; every state holds "
                            f"the same number (the domain's state_fields, from `info`)")
    return np.asarray(trajectory, dtype=np.float32)


def text_or_ask(feedback: str | None, ask: AskIn | None) -> dict:
    """The call's feedback keywords: exactly one of the text and the ask."""
    if (feedback is None) == (ask is None):
        raise ArgumentError("give exactly one of `feedback` (text such as \"reach higher\") and `ask` "
                         "({\"dx\": ..., \"dy\": ...} in the domain's display unit)"
                         + ("; both were given" if feedback is not None else "; neither was given"))
    return {"feedback": feedback} if ask is None else {"ask": ask.ask()}
