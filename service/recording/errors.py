"""Why a recording could not be written, for the transport's one code map (no rerun import here)."""


class RecorderClosed(Exception):
    """The server is shutting down: no new recording starts (gRPC UNAVAILABLE)."""
