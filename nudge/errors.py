"""The error tree shared by training, serving and clients.

Every error a caller can cause or fix is a :class:`NudgeError`. The service maps each class to one gRPC
status code in exactly one place (``service/transport/status.py``); anything else is a bug and becomes INTERNAL.
"""


class NudgeError(Exception):
    """Base class of every expected error."""


class InvalidInput(NudgeError):
    """The request itself is wrong: a shape, a value, an empty field (gRPC INVALID_ARGUMENT)."""


class UnknownWord(InvalidInput):
    """Feedback text holds a word outside the vocabulary."""

    def __init__(self, word: str, suggestion: str | None, vocabulary: list[str]):
        self.word = word
        self.suggestion = suggestion
        self.vocabulary = vocabulary
        hint = f"; did you mean {suggestion!r}?" if suggestion else ""
        shown = repr(word) if len(word) <= 48 else f"{word[:48]!r}... ({len(word)} characters)"
        super().__init__(f"unknown word {shown}{hint} known words: {', '.join(vocabulary)}")


class UnknownDomain(InvalidInput):
    """A request names a domain that is not served."""


class ArtifactError(NudgeError):
    """Model files are missing, corrupt or do not match the manifest (gRPC FAILED_PRECONDITION)."""


class NotFound(NudgeError):
    """A request names something the server does not have, e.g. a recording (gRPC NOT_FOUND)."""


class TooLarge(NudgeError):
    """What a request asks for is past a size bound of the server (gRPC RESOURCE_EXHAUSTED)."""
