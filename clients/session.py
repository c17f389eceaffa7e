"""A conversation with the service, kept on the client: turns of feedback that may refer to the turns
before them ("a bit more", "undo", "no, I meant left").

    session = client.session(trajectory, domain="reacher")
    session.adjust("move 3 cm left")
    session.adjust("a bit more")          # 1.5 cm more to the left, from where the robot is now
    session.adjust("no, I meant up")      # replaces that change
    session.undo()
    session.trajectory, session.history

The server keeps nothing between calls: every turn's request carries the conversation's start and the
earlier turns as their answers returned them, so any replica answers any turn. Each turn starts from the
behaviour the last one executed (its realized states when verified): :attr:`Session.trajectory`. The
session is an ordinary object: :meth:`Session.save` and :meth:`Session.load` keep it in a JSON file (the
CLI's ``--session``).
"""

from __future__ import annotations

import base64
import binascii
import json
from pathlib import Path

import numpy as np
from google.protobuf import json_format

from clients import results as R
from clients.arrays import from_tensor
from clients.examples import example_trajectory
from nudge.v1 import nudge_pb2 as pb

FORMAT = 1
"""Version of the session file's layout."""


class Session:
    """One conversation: its start, and its turns as the server returned them."""

    def __init__(self, client, trajectory=None, *, domain: str = "reacher", verify: bool = True,
                 turns: list[pb.Turn] | None = None):
        self.client = client
        self.domain = domain
        # each turn's default for `verify` (the realized states are where the next turn starts)
        self.verify = verify
        self.start = np.asarray(example_trajectory(domain) if trajectory is None else trajectory, np.float32)
        self._turns: list[pb.Turn] = list(turns or [])

    @property
    def trajectory(self) -> np.ndarray:
        """The current behaviour: what the last turn executed, or the start."""
        return from_tensor(self._turns[-1].executed) if self._turns else self.start

    @property
    def history(self) -> list[R.TurnResult]:
        """The turns so far, oldest first."""
        return [R.turn_of(t) for t in self._turns]

    def adjust(self, feedback: str | None = None, *, ask=None, verify: bool | None = None, record: bool = False,
               strict: bool = False) -> R.AdjustResult:
        """One turn: ``feedback`` text (which may refer to earlier turns) or a structured ``ask`` ((dx, dy) in
        the display unit), from where the robot is. The session moves on only when the server answers."""
        from clients.client import _text_or_ask

        conversation = pb.Conversation(start=self.client._tensor(self.start, "session start"), turns=self._turns)
        request = pb.AdjustRequest(domain=self.domain, trajectory=self.client._tensor(self.trajectory, "trajectory"),
                                   verify=self.verify if verify is None else verify, record=record, strict=strict,
                                   conversation=conversation, **_text_or_ask(feedback, ask))
        result, turn = self.client._turn(request)
        self._turns.append(turn)
        return result

    def undo(self, **kwargs) -> R.AdjustResult:
        """The turn "undo": back to the behaviour before the last turn, exactly (itself a turn, so that
        "undo" again redoes)."""
        return self.adjust("undo", **kwargs)

    def reset(self) -> None:
        """Forget the turns: the next turn starts from the start again, as the conversation's first."""
        self._turns.clear()

    # --- a session in a file -------------------------------------------------------------------------------

    def to_json(self) -> dict:
        return {"format": FORMAT, "domain": self.domain, "verify": self.verify,
                "start": json_format.MessageToDict(self.client._tensor(self.start, "session start")),
                "turns": [json_format.MessageToDict(t) for t in self._turns]}

    def save(self, path) -> None:
        """Write the session to ``path`` (JSON; tensors as their wire bytes, so nothing is rounded)."""
        path = Path(path)
        partial = path.with_name(f".{path.name}.part")
        partial.write_text(json.dumps(self.to_json(), indent=1))
        partial.replace(path)

    def token(self) -> str:
        """The whole conversation (its start and turns) as one opaque string, for callers that keep state as
        text (an MCP client): :meth:`from_token` rebuilds the session from it."""
        conv = pb.Conversation(start=self.client._tensor(self.start, "session start"), turns=self._turns)
        return base64.urlsafe_b64encode(conv.SerializeToString()).decode("ascii")

    @classmethod
    def from_token(cls, client, token: str, *, domain: str, verify: bool = True) -> "Session":
        """A session from :meth:`token`'s string; anything else is refused, saying what was expected."""
        try:
            conv = pb.Conversation.FromString(base64.urlsafe_b64decode(token.encode("ascii")))
            start = from_tensor(conv.start, "conversation start")
        except (ValueError, binascii.Error, UnicodeError) as e:
            raise ValueError(f"the conversation token is not one an earlier answer returned ({e}); pass the "
                             "`conversation` string of the last answer unchanged, or none to start anew") from None
        return cls(client, start, domain=domain, verify=verify, turns=list(conv.turns))

    @classmethod
    def load(cls, client, path) -> "Session":
        """A session written by :meth:`save`; a file of another layout is refused, naming what was expected."""
        try:
            data = json.loads(Path(path).read_text())
            if data.get("format") != FORMAT:
                raise ValueError(f"format {data.get('format')!r}; expected {FORMAT}")
            start = from_tensor(json_format.ParseDict(data["start"], pb.Tensor()), "session start")
            turns = [json_format.ParseDict(t, pb.Turn()) for t in data["turns"]]
            return cls(client, start, domain=data["domain"], verify=bool(data.get("verify", True)), turns=turns)
        except (OSError, ValueError, KeyError, TypeError, json_format.ParseError) as e:
            raise ValueError(f"{path} is not a nudge session file ({e}); start one with `adjust --session {path}` "
                             "and no file there, or `session reset`") from None
