"""Why a recording could not be written, for the transport's one code map (no rerun import here)."""


class RecorderClosed(Exception):
    """The server is shutting down: no new recording starts (gRPC UNAVAILABLE)."""


class RecordingCutOff(RecorderClosed):
    """The shutdown grace ended while the call waited for its turn to write (files are written one at a
    time): the call is cut off like any other (UNAVAILABLE, service.transport.status.SHUT_DOWN)."""
