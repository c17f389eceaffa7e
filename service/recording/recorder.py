"""Rerun recordings of service calls: one `.rrd` per Adjust / Describe / Extrapolate call.

The server makes one :class:`Recorder` with its recordings directory and the per-domain
:class:`EmbeddingContext`; each call method writes a complete file (footer included, ``rerun rrd
verify`` passes) and returns its path. Names are chosen here (``adjust-reacher-20261212T231501-000042.rrd``).
A file is built in memory, written under a temporary name (``.NAME.partial``, made with an exclusive
create) and linked to its final name only once it is complete and verified
(:func:`service.ops.retention.is_complete`), after retention made room for its exact size under the
directory's turn (:class:`service.ops.retention.DirectoryTurn`): a crash leaves no incomplete file under a
final name, a full disk fails the write with RESOURCE_EXHAUSTED and no file, and concurrent calls and
servers sharing a directory never collide (the link fails on a taken name) nor exceed its limits together.
Thread-safe: files are written one at a time, and any number of them leaves threads and
memory flat (``service.recording.streams`` says how, ``python -m tools.recording_soak`` measures it).

What a file shows is in ``service.recording.scene``, its default layout in ``service.recording.blueprint``.
Every call takes the :class:`Domain` itself (the engine has it); a name is looked up for scripts.
"""

from __future__ import annotations

import contextlib
import errno
import os
import secrets
import threading
import time
from datetime import datetime, timezone
from pathlib import Path
from typing import Sequence

import numpy as np

from nudge.domains import Domain, get_domain
from nudge.errors import InvalidInput, UnknownDomain

from service.ops import deadlines, readiness
from service.ops.retention import (PARTIAL_SUFFIX, DirectoryTurn, RecordingsFull, RetentionPolicy, check_free,
                                   is_complete)
from service.recording import conversation, motion, scene, streams
from service.recording.blueprint import Layout, application_id, blueprint
from service.recording.context import EmbeddingContext
from service.recording.errors import RecorderClosed, RecordingCutOff, RecordingStalled, TurnExpired

TURN_POLL_S = 0.05
"""How often a call waiting for its turn to write asks whether it must stop waiting (see Recorder._waiting)."""



class Recorder:
    def __init__(self, directory: Path, contexts: dict[str, EmbeddingContext],
                 retention: RetentionPolicy | None = None, stopping: threading.Event | None = None):
        self.directory = Path(directory).resolve()
        # set when the server's shutdown grace is over: a call still waiting for its turn to write gives up
        self.stopping = stopping
        self.directory.mkdir(parents=True, exist_ok=True)
        self.contexts = dict(contexts)
        # keeps the directory within its limits; None: no limits
        self.retention = retention
        # opens one file's stream into memory (an attribute so that the soak script can swap in the leaking
        # pattern)
        self._open = streams.open_memory
        self._blueprints: dict[tuple[str, str], object] = {}
        # guards the counter, the blueprint cache and the closed flag
        self._lock = threading.Lock()
        self._counter = 0
        self._closed = False
        # held while a file is built and written, up to its final name; _writing_since: since when
        self._write_lock = threading.Lock()
        self._writing_since: float | None = None
        # the same, across the processes writing to the directory, from the room made to the final name
        self._directory_turn = DirectoryTurn(self.directory)

    # --- the three calls -----------------------------------------------------------------------------

    def adjust(self, *, domain: Domain | str, original: np.ndarray, adjusted: np.ndarray,
               realized: np.ndarray | None, point_before: np.ndarray, point_after: np.ndarray,
               feedback_vector: np.ndarray, feedback_text: str, words: Sequence, summary: str,
               asked: np.ndarray | None = None, actions: np.ndarray | None = None) -> Path:
        """``asked``: the sized change asked for (plane units), drawn instead of the label's one step;
        ``actions``: (T-1, A) the controls that executed ``realized`` (the reacher's torques)."""
        d, ctx = self._domain(domain)
        original, adjusted = _trajectory(d, original, "original"), _trajectory(d, adjusted, "adjusted")
        realized = None if realized is None else _trajectory(d, realized, "realized")
        words = scene.words_by_group(d, words)
        layout = _layout(d, ctx, realized is not None, [point_before, point_after],
                         actions=None if actions is None or realized is None else [actions])
        with self._file(d, "adjust", layout) as (rec, path):
            scene.log_plane_frame(rec, d)
            scene.log_path(rec, d, "original", original)
            scene.log_path(rec, d, "adjusted", adjusted)
            if realized is not None:
                scene.log_path(rec, d, "realized", realized)
            start = d.final_position(original)
            asked = scene.requested_change(d, words) if asked is None else np.asarray(asked, np.float64)
            scene.log_plane_arrow(rec, "feedback", start, asked)
            goal = scene.target(d, original, asked)
            scene.log_target(rec, d, goal)
            motion.log_adjust(rec, d, original, adjusted, realized, actions, goal)
            scene.log_legend(rec, d, _legend(("original", "original"), ("adjusted (decoded)", "adjusted"),
                                             *([("realized (executed), dots", "realized")] if realized is not None else []),
                                             (f"asked: {feedback_text}", "feedback"),
                                             ("target: original's end + the ask", "target")))
            scene.log_embedding_context(rec, ctx, [point_before, point_after])
            scene.log_point(rec, ctx, "before", point_before)
            scene.log_point(rec, ctx, "after", point_after)
            scene.log_embedding_arrow(rec, ctx, "feedback", point_before, feedback_vector)
            moved = d.final_position(adjusted) - start
            scene.log_document(rec, "request", "\n\n".join([
                f"## Adjust · {d.name}",
                f"**feedback**: {feedback_text}",
                scene.words_table(words),
                f"**asked**: the end moves by {scene.fmt_point(d, asked)} {d.display_unit}; "
                f"**decoded**: it moved by {scene.fmt_point(d, moved)} {d.display_unit}",
                f"**target**: {scene.fmt_point(d, goal)} {d.display_unit}, {scene.TARGET_NOTE}",
                f"**verification**: {scene.markdown_summary(summary)}",
                scene.embedding_key(["grey = z before (the caller's trajectory)", "blue = z after (adjusted)",
                                     "red arrow = the feedback's vector"]),
            ]))
        return path

    def describe(self, *, domain: Domain | str, before: np.ndarray, after: np.ndarray, point_before: np.ndarray,
                 point_after: np.ndarray, text: str, distributions: dict[str, np.ndarray],
                 confidence: float) -> Path:
        d, ctx = self._domain(domain)
        before, after = _trajectory(d, before, "before"), _trajectory(d, after, "after")
        with self._file(d, "describe", _layout(d, ctx, False, [point_before, point_after], body=False)) as (rec, path):
            scene.log_plane_frame(rec, d)
            scene.log_path(rec, d, "before", before)
            scene.log_path(rec, d, "after", after)
            motion.series.log_states(rec, d, [("before", "before", before, scene.COLORS["before"]),
                                              ("after", "after", after, scene.COLORS["after"])])
            start = d.final_position(before)
            scene.log_plane_arrow(rec, "change", start, d.final_position(after) - start)
            scene.log_legend(rec, d, _legend(("before", "before"), ("after", "after"),
                                             ("change of the end (described in the text)", "feedback")))
            scene.log_embedding_context(rec, ctx, [point_before, point_after])
            scene.log_point(rec, ctx, "before", point_before)
            scene.log_point(rec, ctx, "after", point_after)
            delta = np.asarray(point_after, np.float32) - np.asarray(point_before, np.float32)
            scene.log_embedding_arrow(rec, ctx, "difference", point_before, delta)
            table = scene.log_distributions(rec, d, distributions)
            scene.log_document(rec, "description", "\n\n".join([
                f"## Describe · {d.name}",
                f"**description**: {text}",
                f"**confidence**: {float(confidence):.3f}",
                f"**change of the end**: {scene.fmt_point(d, d.final_position(after) - start)} {d.display_unit}",
                table,
                scene.embedding_key(["grey = z before", "blue = z after", "red arrow = their difference"]),
            ]))
        return path

    def extrapolate(self, *, domain: Domain | str, original: np.ndarray, lambdas: np.ndarray,
                    trajectories: np.ndarray, realized: np.ndarray | None, points: np.ndarray,
                    point_before: np.ndarray, feedback_vector: np.ndarray, feedback_text: str,
                    words: Sequence, actions: Sequence | None = None) -> Path:
        """``actions``: per λ, the (T-1, A) controls that executed its realized trajectory, or None."""
        d, ctx = self._domain(domain)
        original = _trajectory(d, original, "original")
        lambdas = np.asarray(lambdas, np.float64).reshape(-1)
        n = len(lambdas)
        trajectories = _per_lambda(d, trajectories, n, "trajectories")
        realized = [None] * n if realized is None else _per_lambda(d, realized, n, "realized")
        points = np.asarray(points, np.float32)
        if points.shape != (n, ctx.dim):
            raise InvalidInput(f"points have shape {points.shape}; expected ({n}, {ctx.dim}), one per lambda")
        words = scene.words_by_group(d, words)
        verified = any(r is not None for r in realized)
        executed = None if actions is None else [a for a, r in zip(actions, realized) if r is not None]
        with self._file(d, "extrapolate", _layout(d, ctx, verified, [point_before, *points],
                                                  actions=executed)) as (rec, path):
            scene.log_plane_frame(rec, d)
            scene.log_path(rec, d, "original", original)
            start = d.final_position(original)
            step = scene.requested_change(d, words)
            scene.log_plane_arrow(rec, "feedback", start, step)
            colours = motion.lambda_colours(n)
            scene.log_lambda_fan(rec, d, trajectories, colours)
            goals = np.stack([scene.target(d, original, float(lam) * step) for lam in lambdas])
            scene.log_target(rec, d, goals[int(np.argmin(np.abs(lambdas - 1.0)))])
            motion.log_extrapolate(rec, d, original, lambdas, trajectories, realized, actions, goals)
            scene.log_legend(rec, d, _legend(("original", "original"),
                                             *[(f"λ = {lam:.3g}", colours[k]) for k, lam in enumerate(lambdas)
                                               if k in (0, n - 1)],
                                             *([("realized (executed)", "realized")] if verified else []),
                                             (f"asked (λ = 1): {feedback_text}", "feedback"),
                                             ("target at λ = 1", "target")))
            scene.log_embedding_context(rec, ctx, [point_before, *points])
            scene.log_point(rec, ctx, "before", point_before)
            scene.log_embedding_arrow(rec, ctx, "feedback", point_before, feedback_vector)
            scene.log_lambda_line(rec, ctx, points)
            scene.log_document(rec, "request", "\n\n".join([
                f"## Extrapolate · {d.name}",
                f"**feedback**: {feedback_text}",
                scene.words_table(words),
                f"**verified**: {sum(r is not None for r in realized)} of {n}",
                scene.embedding_key(["grey = z before", "blue line = z before + λ·v", "blue = this λ's point",
                                     "red arrow = the feedback's vector v"]),
            ]))
            scene.log_document(rec, "lambdas", scene.lambda_table(d, lambdas, trajectories, realized, start))
            for k, lam in enumerate(lambdas):
                rec.set_time(scene.LAMBDA, sequence=k)
                scene.log_lambda(rec, d, ctx, lam, trajectories[k], realized[k], points[k])
        return path

    def conversation(self, *, domain: Domain | str, original: np.ndarray, turns: Sequence) -> Path:
        """One recording of a whole conversation: ``original`` (T, S) then ``turns`` in order on the ``turn``
        time line; each turn a :class:`service.recording.conversation.Turn` or a (label, ask, executed
        states (T, S), verdict[, asked change (2,) plane units]) tuple."""
        d, _ = self._domain(domain)
        original = _trajectory(d, original, "original")
        turns = [conversation.Turn(t.label, str(t.ask), _trajectory(d, t.states, f"turn {k} states"), str(t.verdict or ""),
                                   None if t.asked is None else np.asarray(t.asked, np.float64).reshape(2))
                 for k, t in enumerate(conversation.turns_of(turns))]
        with self._file(d, "conversation", Layout(body=d.body_model() is not None)) as (rec, path):
            scene.log_plane_frame(rec, d)
            conversation.log_conversation(rec, d, original, turns)
            shades = motion.lambda_colours(len(turns))
            scene.log_legend(rec, d, [("original", scene.COLORS["original"]), ("turn 1", shades[0]),
                                      *([(f"turn {len(turns)}", shades[-1])] if len(turns) > 1 else []),
                                      *([("this turn's ask", scene.COLORS["feedback"])]
                                        if any(t.asked is not None for t in turns) else [])])
        return path

    def close(self) -> None:
        """Stop recording: later calls raise. Each file's stream is already freed when its call returns."""
        with self._lock:
            self._closed = True
        streams.release_orphans()

    # --- helpers -------------------------------------------------------------------------------------

    def _domain(self, domain) -> tuple[Domain, EmbeddingContext]:
        """A Domain or its name -> (Domain, its context)."""
        d = domain if isinstance(domain, Domain) else get_domain(str(domain))
        ctx = self.contexts.get(d.name)
        if ctx is None:
            raise UnknownDomain(f"no embedding context for domain {d.name!r}; recordings are set up for "
                                f"{sorted(self.contexts)}")
        return d, ctx

    def _blueprint(self, d: Domain, kind: str, layout: Layout | None = None):
        layout = layout or Layout()
        key = (d.name, kind, layout)
        with self._lock:
            if key not in self._blueprints:
                self._blueprints[key] = blueprint(d, kind, layout)
            return self._blueprints[key]

    def _name(self, d: Domain, kind: str) -> Path:
        with self._lock:
            if self._closed:
                raise RecorderClosed("the server shut down before this call's recording started; the call "
                                     "was not completed")
            self._counter += 1
            n = self._counter
        stamp = datetime.now(timezone.utc).strftime("%Y%m%dT%H%M%S")
        # the random part keeps names unique across servers sharing the directory
        return self.directory / f"{kind}-{d.name}-{stamp}-{n:06d}-{secrets.token_hex(3)}.rrd"

    def _reserve(self, d: Domain, kind: str) -> tuple[Path, Path]:
        """A new final name and its temporary file, created empty so that no other call or process takes it."""
        while True:
            final = self._name(d, kind)
            partial = final.with_name(f".{final.name}{PARTIAL_SUFFIX}")
            try:
                partial.open("x").close()
                return final, partial
            except FileExistsError:
                continue

    @staticmethod
    def _publish(partial: Path, final: Path) -> None:
        """Give the complete file its final name; a link (not a rename) never replaces another file."""
        os.link(partial, final)
        partial.unlink()

    def stalled_for(self) -> float:
        """Seconds the write now in progress has held the turn (0: none is)."""
        since = self._writing_since
        return 0.0 if since is None else time.monotonic() - since

    @contextlib.contextmanager
    def _turn(self, kind: str):
        """This process's turn to write (one file at a time: rerun-sdk builds one at a time anyway, see
        streams._lock). A call waiting for it gives up at the end of the shutdown grace, at its own deadline
        (its compute thread goes back to the pool) and at once when the write ahead has stalled."""
        while not self._write_lock.acquire(timeout=TURN_POLL_S):
            self._waiting(kind)
        self._writing_since = time.monotonic()
        try:
            yield
        finally:
            self._writing_since = None
            self._write_lock.release()

    def _waiting(self, kind: str) -> None:
        """Raise when a call waiting to write its ``kind`` recording must stop waiting."""
        if self.stopping is not None and self.stopping.is_set():
            raise RecordingCutOff(f"the server shut down while this call waited to write its {kind} recording")
        left = deadlines.remaining()
        if left is not None and left <= 0:
            raise TurnExpired(f"the call's deadline passed while it waited to write its {kind} recording")
        stalled = self.stalled_for()
        if stalled > readiness.STALLED_S:
            raise RecordingStalled(f"the recording being written ahead of this call has taken {stalled:.0f} s "
                                   f"(a write takes milliseconds; the recordings disk may be hung); no recording "
                                   "was written; retry without record, or on another server")

    @contextlib.contextmanager
    def _file(self, d: Domain, kind: str, layout: Layout | None = None):
        """A fresh stream into memory, written to a temporary file and published complete under its final
        name when the body ends; a body or a write that fails leaves no file behind."""
        with self._turn(kind):
            check_free(self.directory)
            final, partial = self._reserve(d, kind)
            try:
                with self._open(application_id=application_id(d, kind), blueprint=self._blueprint(d, kind, layout),
                                name=final.stem) as (rec, built):
                    yield rec, final
                self._store(partial, final, built.data, kind)
            finally:
                partial.unlink(missing_ok=True)

    def _store(self, partial: Path, final: Path, data: bytes, kind: str) -> None:
        """Write ``data`` to ``partial`` and publish it as ``final``, within the directory's limits: under
        the directory's turn (shared with the other processes writing there), room is made for exactly
        ``len(data)`` bytes first."""
        with self._directory_turn.held(lambda: self._waiting(kind)):
            if self.retention is not None:
                self.retention.make_room(len(data))
            try:
                with open(partial, "r+b") as f:
                    f.write(data)
                    f.flush()
                    os.fsync(f.fileno())
            except OSError as e:
                if e.errno in (errno.ENOSPC, errno.EDQUOT):
                    raise RecordingsFull(f"the recordings disk is full ({e.strerror}); no recording was "
                                         "written; retry without record, or free space on the server") from None
                raise
            if not is_complete(partial):
                check_free(self.directory)  # a full disk is the usual cause: say so
                raise RuntimeError(f"the recording {final.name} did not verify after writing")
            if self.stopping is not None and self.stopping.is_set():
                # its call was answered "cut off, no recording kept" at the end of the grace
                raise RecordingCutOff(f"the server shut down while this call wrote its {kind} recording")
            self._publish(partial, final)


def _legend(*entries: tuple[str, str | tuple]) -> list[tuple[str, tuple]]:
    """(text, colour name or colour) -> (text, colour) rows of a plane legend."""
    return [(text, scene.COLORS[c] if isinstance(c, str) else c) for text, c in entries]


def _layout(d: Domain, ctx: EmbeddingContext, verified: bool, points, body: bool = True,
            actions: Sequence | None = None) -> Layout:
    """The call's layout: its plots (``actions``: the controls that executed each verified trajectory, for
    the torque plot), the body in 3-D (``body``: where the call draws one and the domain has a model), and
    checks the call's points against the embedding."""
    for p in points:
        ctx.project(p)  # a point of the wrong size fails here, before a file is opened
    torques = motion.series.torque_range(d, actions) if verified and actions else None
    return Layout(verified=verified, body=body and d.body_model() is not None, torques=torques)


def _trajectory(d: Domain, x, what: str) -> np.ndarray:
    """Shape check only: the service validated values before the call; recordings draw what they get."""
    arr = np.asarray(x, np.float32)
    if arr.shape != d.layout.shape:
        raise InvalidInput(f"{what} has shape {arr.shape}; expected {d.layout.shape} for {d.name}")
    return arr


def _per_lambda(d: Domain, items, n: int, what: str) -> list:
    """A list per λ (entries may be None: not verified), or an array stacked along the first axis."""
    if len(items) != n:
        raise InvalidInput(f"{what} holds {len(items)} entries; expected {n}, one per lambda")
    return [None if x is None else _trajectory(d, x, f"{what}[{k}]") for k, x in enumerate(items)]
