"""What the tools return: their output schemas (``outputSchema``) and ``structuredContent``.

Every change on the plane is in the domain's display unit (``unit``: reacher cm, nav2d cells), x right and
y up; state arrays are in the units of the domain's state fields. A field is null when the service did not
say (verification not asked for, an unsized ask has no realization, ...).
"""

from __future__ import annotations

from pydantic import BaseModel, Field


class Change(BaseModel):
    """A change of the final plane position, in the display unit."""

    dx: float = Field(description="along x, positive right")
    dy: float = Field(description="along y, positive up")
    length: float = Field(description="|(dx, dy)|")
    words: str = Field(description="the change in words, e.g. \"4.8 cm up\"")


class StateArray(BaseModel):
    """An array of states or controls: inline `values`, or, when large, a resource `uri` to read."""

    shape: list[int] = Field(description="rows x columns, e.g. [51, 4]")
    values: list[list[float]] | None = Field(description="the rows; null when the array is served at `uri`")
    uri: str | None = Field(description="nudge://arrays/ID holding {shape, values} as JSON; null when inline")


class Recording(BaseModel):
    """A Rerun recording of the call, written by the service."""

    name: str = Field(description="the file's name on the service")
    uri: str = Field(description="nudge://recordings/NAME: read it to get the .rrd bytes (open with `rerun`)")


class Familiarity(BaseModel):
    """How familiar a trajectory is to the served model; past the calibrated percentile, answers are guesses."""

    familiar: bool = Field(description="false: the input is unlike the training behaviour; answers are guesses")
    reconstruction_percentile: float = Field(description="percentile of its reconstruction error among "
                                                         "validation behaviour (high = unusual)")
    nearest_percentile: float = Field(description="percentile of its distance to the nearest training point")
    consistency_percentile: float = Field(description="percentile of its distance from the domain's dynamics")


class Reading(BaseModel):
    """How the service read the feedback (or the ask) - check it before acting on the answer."""

    label: str = Field(description="the direction read, in the service's canonical words, e.g. \"reach higher\"")
    lam: float = Field(description="λ applied along that direction's feedback vector (1 = one plain step)")
    size: str = Field(description="small, plain, large or mixed")
    confidence: float = Field(description="1 for the grammar, the rules and a structured ask; the sentence "
                                          "encoder's calibrated probability otherwise")
    path: str = Field(description="grammar, rules, encoder or ask")
    exact: bool = Field(description="every word came from the grammar's or the rules' own tables")
    notes: list[str] = Field(description="what the rules did, e.g. \"'less' reverses the direction\"")
    sized: bool = Field(description="what will be executed is a size to realize (true) or a direction at "
                                    "`steps` one-step sizes (false)")
    steps: float = Field(description="feedback steps of an unsized reading")


class Realization(BaseModel):
    """How a sized ask was met in execution (verification in the loop), or how a verified unsized ask was
    corrected there after its first decoding failed."""

    met: bool = Field(description="the realized change is within tolerance of the ask (nav2d: exact cells)")
    asked: Change | None
    realized: Change | None
    closest: Change | None = Field(description="the most of the ask this start allows")
    limit: str = Field(description="\"\" when the workspace allows the ask; else why not (e.g. beyond the reach)")
    iterations: int
    summary: str
    corrected: bool = Field(default=False, description="an unsized ask whose first decoding failed verification, "
                                                       "corrected in execution towards its nominal step")
    reprojected: bool = Field(default=False, description="the search from the behaviour's own point failed and "
                                                         "the answer was found from its reconstruction's point")


class Verdict(BaseModel):
    """What executing the decoded trajectory showed."""

    passed: bool = Field(description="the executed change is the one asked for (direction, and size for a "
                                     "sized ask)")
    summary: str = Field(description="the service's one line: change, angle, tolerance, tracking")
    realized: Change | None = Field(description="how far the final position moved in execution")
    angle_deg: float = Field(description="angle between the realized change and the asked direction")
    angle_threshold_deg: float
    limit: str = Field(description="\"\" when the workspace allows the ask from this start; else why not")
    executed_by: str | None = Field(description="identified-dynamics, mujoco or grid-walk")
    realized_states: StateArray | None = Field(description="the states actually reached")
    actions: StateArray | None = Field(description="reacher: the controls applied, in [-1, 1]; null for nav2d")


class AdjustOutput(BaseModel):
    domain: str
    unit: str = Field(description="the display unit of every change here (cm, cells)")
    read_as: Reading | None
    passed: bool | None = Field(description="the verdict (null when verify was false); for a sized ask, met "
                                            "within tolerance")
    asked: Change | None = Field(description="the change asked for")
    realized: Change | None = Field(description="the change realized in execution (null without verify)")
    verification: Verdict | None
    realization: Realization | None = Field(description="sized asks, and unsized ones corrected in execution")
    familiarity: Familiarity | None
    trajectory: StateArray = Field(description="the adjusted behaviour, anchored at the input's first state")
    recording: Recording | None
    notes: list[str] = Field(description="what to make of the answer and what to do next")


class TurnOut(BaseModel):
    """How a conversation's turn was read against the turns before it."""

    number: int = Field(description="this turn's number, 1 for the first")
    kind: str = Field(description="new, more, less, undo, restart or replace")
    read_as: str = Field(description="how it was read in terms of the history, e.g. \"0.5 times the last change "
                                     "more: 1.5 cm left (turn 1 asked 3.0 cm left)\" or \"undoes turn 2\"")
    refers_to: list[int] = Field(description="the turns (1-based) it refers to")
    own_change: Change = Field(description="the turn's own change, from the behaviour it started from")
    total: Change = Field(description="the measured change since the conversation's start, after this turn")


class TurnOutput(AdjustOutput):
    turn: TurnOut
    conversation: str = Field(description="the whole conversation so far: pass it unchanged as the next "
                                          "adjust_turn's `conversation`")


class DescribeOutput(BaseModel):
    domain: str
    unit: str
    text: str = Field(description="the feedback that takes `before` to `after`, e.g. \"reach higher\"")
    sized_text: str = Field(description="it with its size, e.g. \"reach higher by about 4.8 cm\"")
    change: Change | None = Field(description="the measured change of the final position; its dx and dy "
                                              "are an `ask` adjust takes back")
    words: dict[str, str] = Field(description="the word chosen per vocabulary group")
    confidence: float = Field(description="product over groups of the chosen word's probability")
    familiarity_before: Familiarity | None
    familiarity_after: Familiarity | None
    recording: Recording | None
    notes: list[str]


class Step(BaseModel):
    lam: float = Field(description="λ: the feedback applied this many times")
    passed: bool | None
    realized: Change | None
    verification: Verdict | None
    trajectory: StateArray


class ExtrapolateOutput(BaseModel):
    domain: str
    unit: str
    read_as: Reading | None
    steps: list[Step] = Field(description="one per λ, in request order")
    familiarity: Familiarity | None
    recording: Recording | None
    notes: list[str]


class StateFieldOut(BaseModel):
    name: str
    unit: str
    description: str
    low: float
    high: float


class StepSizeOut(BaseModel):
    label: str = Field(description="a feedback direction, e.g. \"reach higher\"")
    nominal: float = Field(description="its one unsized step in the display unit")
    decoded_median: float = Field(description="the size the decoder makes it (median over training behaviour)")


class DomainOut(BaseModel):
    name: str
    description: str
    trajectory_length: int = Field(description="states per trajectory")
    dt: float = Field(description="seconds between states")
    state_fields: list[StateFieldOut] = Field(description="the columns of a state, in order")
    unit: str = Field(description="the display unit of asks and changes (cm, cells)")
    plane_point: str = Field(description="what a change moves: fingertip, agent")
    whole_units: bool = Field(description="a sized ask must be whole display units (nav2d cells)")
    length_tolerance: str = Field(description="how close a sized ask's realized length must be")
    direction_tolerance_deg: float
    step_sizes: list[StepSizeOut]
    vocabulary: dict[str, list[str]] = Field(description="the feedback words, one group per axis")
    example_feedback: list[str] = Field(description="texts the service reads")
    size_words: dict[str, list[str]] = Field(description="size class -> words that set it (\"a bit\", ...)")
    free_text: bool = Field(description="a sentence encoder reads paraphrases beyond the grammar's words")
    model_version: str


class InfoOutput(BaseModel):
    server_version: str
    default_domain: str
    domains: list[DomainOut]
    max_lambdas: int = Field(description="most λ values one extrapolate may ask for")
    max_abs_lambda: float
    max_message_bytes: int
