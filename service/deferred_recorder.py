"""The Rerun recorder, imported in the background.

``import rerun`` takes about half a second, which would be half of the cold start to SERVING; calls that
do not record never need it. The server starts this at load time and serves at once; the first call that
records waits for the import if it is still running. The per-domain embedding contexts are checked before
(:class:`service.recording_context.EmbeddingContext` needs no rerun), so bad projections still stop the
start.
"""

from __future__ import annotations

import threading
from pathlib import Path

from service.recording_context import EmbeddingContext


class DeferredRecorder:
    """Same methods as :class:`service.recording.Recorder`; each waits for the import, then forwards."""

    def __init__(self, directory: Path, contexts: dict[str, EmbeddingContext]):
        self._recorder = None
        self._error: BaseException | None = None
        self._ready = threading.Event()
        threading.Thread(target=self._build, args=(Path(directory), contexts), name="recorder-import",
                         daemon=True).start()

    def _build(self, directory: Path, contexts: dict[str, EmbeddingContext]) -> None:
        try:
            from service.recording import Recorder

            self._recorder = Recorder(directory, contexts)
        except BaseException as e:  # handed to the first caller, who reports it
            self._error = e
        finally:
            self._ready.set()

    def get(self):
        self._ready.wait()
        if self._error is not None:
            raise RuntimeError(f"the Rerun recorder could not be set up: {self._error!r}") from self._error
        return self._recorder

    def adjust(self, **kw):
        return self.get().adjust(**kw)

    def describe(self, **kw):
        return self.get().describe(**kw)

    def extrapolate(self, **kw):
        return self.get().extrapolate(**kw)

    def close(self) -> None:
        self._ready.wait()
        if self._recorder is not None:
            self._recorder.close()
