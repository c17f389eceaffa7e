"""What the client returns: small frozen dataclasses with numpy arrays, built from the wire messages in this
package and nowhere else, so no protobuf type reaches a caller.

Points on the plane are ``(x, y)`` tuples in the domain's plane units (reacher: metres, nav2d: arena
units), except in asks and their realization, which speak the domain's display unit (reacher cm, nav2d
cells: ``DomainInfo.display_unit``); trajectories are float32 arrays of shape ``(length, state_dim)``. :func:`as_json` turns any result
into plain JSON values (arrays become nested lists) for scripts.

One module per thing a result describes, each with its dataclasses and the ``*_of`` function that builds
them from the wire; every name is also importable from here:

- :mod:`~clients.results.info`: what a server serves (Info, DomainInfo, Limits)
- :mod:`~clients.results.ask`: the structured ask (in display units), how a sized one was realized, and
  each direction's one-step size
- :mod:`~clients.results.familiarity`: how familiar an input is, and the calibration behind the flag
- :mod:`~clients.results.reading`: what free text a domain reads, what a text parsed to, how it was read
- :mod:`~clients.results.verification`: what executing a decoded trajectory showed
- :mod:`~clients.results.input`: what was done to a request's own trajectories (any length, rate, unit)
- :mod:`~clients.results.turn`: a conversation's turn (how it was read against the turns before it)
- :mod:`~clients.results.encode`, :mod:`~clients.results.adjust`, :mod:`~clients.results.describe`,
  :mod:`~clients.results.extrapolate`: each call's answer
- :mod:`~clients.results.convert`: what they share (optional wire fields, results -> JSON)
"""

from clients.results.adjust import AdjustResult, adjust_of
from clients.results.ask import Ask, LabelLambda, Realization, StepSize, ask_of, realization_of
from clients.results.convert import Point2, as_json
from clients.results.describe import DescribeResult, GroupDistribution, describe_of
from clients.results.encode import EncodeResult, encode_of
from clients.results.extrapolate import ExtrapolateResult, ExtrapolationStep, extrapolate_of
from clients.results.familiarity import Familiarity, FamiliarityCalibration
from clients.results.info import DomainInfo, Info, Limits, info_of
from clients.results.input import InputReport, InputRules, input_report_in
from clients.results.reading import (PATH_NAMES, ClauseReading, FeedbackReading, ParsedFeedback, Understanding,
                                     feedback_of, reading_of)
from clients.results.turn import TurnResult, turn_of
from clients.results.verification import VerificationResult, verification_of
from nudge.layout import StateField  # the types of DomainInfo's fields, from the shared contract
from nudge.vocab import WordGroup

__all__ = [
    # what a server serves
    "Info", "DomainInfo", "Limits", "StateField", "WordGroup", "info_of",
    # familiarity
    "Familiarity", "FamiliarityCalibration",
    # structured asks
    "Ask", "Realization", "LabelLambda", "StepSize", "ask_of", "realization_of",
    # feedback text
    "Understanding", "ParsedFeedback", "ClauseReading", "FeedbackReading", "PATH_NAMES", "feedback_of", "reading_of",
    # verification
    "VerificationResult", "verification_of",
    # conversations
    "TurnResult", "turn_of",
    # each call's answer
    "EncodeResult", "encode_of",
    "AdjustResult", "adjust_of",
    "GroupDistribution", "DescribeResult", "describe_of",
    "ExtrapolationStep", "ExtrapolateResult", "extrapolate_of",
    # a caller's own trajectories, brought into the model's layout
    "InputReport", "InputRules", "input_report_in",
    # shared
    "Point2", "as_json",
]
