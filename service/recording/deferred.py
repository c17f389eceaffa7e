"""The Rerun recorder, imported in the background.

``import rerun`` takes about half a second, which would be half of the cold start to SERVING; calls that
do not record never need it. The server starts this at load time and serves at once; the first call that
records waits for the import if it is still running. The per-domain embedding contexts are checked before
(:class:`service.recording.context.EmbeddingContext` needs no rerun), so bad projections still stop the
start.
"""

from __future__ import annotations

import threading
from pathlib import Path
from typing import TYPE_CHECKING, Sequence

import numpy as np

from nudge.domains import Domain
from service.ops.retention import RetentionPolicy
from service.recording.context import EmbeddingContext

if TYPE_CHECKING:
    from service.recording.recorder import Recorder


class DeferredRecorder:
    """The methods of :class:`service.recording.recorder.Recorder`, with its signatures; each waits for the
    import, then calls the Recorder."""

    def __init__(self, directory: Path, contexts: dict[str, EmbeddingContext],
                 retention: RetentionPolicy | None = None, stopping: threading.Event | None = None):
        self.directory = Path(directory).resolve()
        self._recorder: Recorder | None = None
        self._error: BaseException | None = None
        self._ready = threading.Event()
        threading.Thread(target=self._build, args=(self.directory, contexts, retention, stopping),
                         name="recorder-import", daemon=True).start()

    def _build(self, directory: Path, contexts: dict[str, EmbeddingContext], retention, stopping) -> None:
        try:
            from service.recording.recorder import Recorder

            self._recorder = Recorder(directory, contexts, retention, stopping)
        except BaseException as e:  # handed to the first caller, who reports it
            self._error = e
        finally:
            self._ready.set()

    def get(self) -> Recorder:
        self._ready.wait()
        if self._error is not None:
            raise RuntimeError(f"the Rerun recorder could not be set up: {self._error!r}") from self._error
        return self._recorder

    def adjust(self, *, domain: Domain | str, original: np.ndarray, adjusted: np.ndarray,
               realized: np.ndarray | None, point_before: np.ndarray, point_after: np.ndarray,
               feedback_vector: np.ndarray, feedback_text: str, words: Sequence, summary: str,
               asked: np.ndarray | None = None, actions: np.ndarray | None = None) -> Path:
        return self.get().adjust(domain=domain, original=original, adjusted=adjusted, realized=realized,
                                 point_before=point_before, point_after=point_after,
                                 feedback_vector=feedback_vector, feedback_text=feedback_text, words=words,
                                 summary=summary, asked=asked, actions=actions)

    def describe(self, *, domain: Domain | str, before: np.ndarray, after: np.ndarray, point_before: np.ndarray,
                 point_after: np.ndarray, text: str, distributions: dict[str, np.ndarray],
                 confidence: float) -> Path:
        return self.get().describe(domain=domain, before=before, after=after, point_before=point_before,
                                   point_after=point_after, text=text, distributions=distributions,
                                   confidence=confidence)

    def extrapolate(self, *, domain: Domain | str, original: np.ndarray, lambdas: np.ndarray,
                    trajectories: np.ndarray, realized: np.ndarray | None, points: np.ndarray,
                    point_before: np.ndarray, feedback_vector: np.ndarray, feedback_text: str,
                    words: Sequence, actions: Sequence | None = None) -> Path:
        return self.get().extrapolate(domain=domain, original=original, lambdas=lambdas, trajectories=trajectories,
                                      realized=realized, points=points, point_before=point_before,
                                      feedback_vector=feedback_vector, feedback_text=feedback_text, words=words,
                                      actions=actions)

    def conversation(self, *, domain: Domain | str, original: np.ndarray, turns: Sequence) -> Path:
        return self.get().conversation(domain=domain, original=original, turns=turns)

    def stalled_for(self) -> float:
        """Seconds the write in progress has held the turn (0 while the import runs: nothing writes yet)."""
        return self._recorder.stalled_for() if self._recorder is not None else 0.0

    def close(self) -> None:
        self._ready.wait()
        if self._recorder is not None:
            self._recorder.close()
