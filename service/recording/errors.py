"""Why a recording could not be written, for the transport's one code map (no rerun import here)."""


class RecorderClosed(Exception):
    """The server is shutting down: no new recording starts (gRPC UNAVAILABLE)."""


class RecordingCutOff(RecorderClosed):
    """The shutdown grace ended while the call waited for its turn to write (files are written one at a
    time): the call is cut off like any other (UNAVAILABLE, service.transport.status.SHUT_DOWN)."""


class TurnExpired(Exception):
    """The call's own deadline passed while it waited for its turn to write (gRPC DEADLINE_EXCEEDED): it
    gives its compute thread back instead of waiting on."""


class RecordingStalled(Exception):
    """Another recording's write has held the turn for longer than a write can take (a hung disk): the call
    is refused at once (gRPC UNAVAILABLE) rather than queued behind it."""
