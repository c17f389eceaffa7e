"""The engine's batched paths: each of the four calls on a batch of B items, one graph call per network for
the whole batch (where the single calls run one per item).

:class:`BatchCalls` is mixed into :class:`service.engine.Engine`. It works through what the engine holds:
``s`` is the request's :class:`service.engine.Served` (its checks, models and parsed feedback), and ``self``
gives the engine's limits, its feedback parser, λ check, verification and recording, and the result types
the single calls answer with (``self.Adjusted``, ``self.Described``, ``self.Extrapolated``). So this module
imports nothing from the engine, which imports it.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from nudge.anchoring import anchor
from nudge.asks import measured
from nudge.errors import InvalidInput


class BatchCalls:
    """``encode_trajectories``, ``encode_feedbacks``, ``adjust_batch``, ``describe_batch`` and
    ``extrapolate_batch`` of :class:`service.engine.Engine`."""

    def encode_trajectories(self, s, trajectories: np.ndarray) -> tuple[np.ndarray, list]:
        """(B, T, S) -> points (B, D) and each trajectory's familiarity."""
        taus = s.trajectories(trajectories, self.limits.max_batch)
        points = s.model.trajectory_encoder(taus)
        return points, s.familiarity(taus, s.model.trajectory_decoder(points), points)

    def encode_feedbacks(self, s, texts: list[str]) -> list:
        """-> each text's :class:`service.engine.Feedback`."""
        if not 1 <= len(texts) <= self.limits.max_batch:
            raise InvalidInput(f"{len(texts)} feedback texts; expected 1 to {self.limits.max_batch} per call")
        return [self.feedback(s, t) for t in texts]

    def adjust_batch(self, s, trajectories: np.ndarray, texts: list[str], *, decoding: str = "anchored",
                     verify: bool = False, record: bool = False, alive: Callable[[], bool] | None = None,
                     open_loop: bool = False) -> list:
        """Adjust of each (T, S) item of ``trajectories`` (B, T, S) by its feedback (``texts``: one for all or
        one each): E_tau once on the batch, D_tau once on its 2B points (:meth:`Served.adjusted`). Verified,
        an item whose first decoding fails is corrected in execution as a single Adjust's would be (unless
        ``open_loop``)."""
        taus = s.trajectories(trajectories, self.limits.max_batch)
        fbs = self.feedbacks(s, texts, len(taus))
        vectors = np.stack([fb.vector for fb in fbs])
        # one graph run where exported; each item's familiarity with P(its Adjust fails)
        before, adjusted, familiarity = s.adjusted(taus, vectors, decoding, [fb.label for fb in fbs],
                                                   [fb.lam for fb in fbs])
        after = before + vectors
        outs = [self.Adjusted(s.domain.name, fb, adjusted[i], before[i], after[i], familiarity[i], decoding)
                for i, fb in enumerate(fbs)]
        if verify:
            checks = self._verify_all(s, taus, adjusted, [fb.label for fb in fbs], [fb.lam for fb in fbs], alive,
                                      observe=False)
            for i, v in enumerate(checks):
                outs[i].verification = v
                if not (open_loop or v.passed):
                    outs[i] = self._correct(s, taus[i], before[i:i + 1], fbs[i], decoding, alive, outs[i])
                if outs[i].realization is None:  # a corrected answer's verification is counted by the loop's
                    self._observe(s, v)
        for tau, out in zip(taus, outs):
            if self._recording(record, alive):
                out.recording = self._record_adjust(s, tau, out)
        return outs

    def describe_batch(self, s, befores: np.ndarray, afters: np.ndarray, *, record: bool = False,
                       alive: Callable[[], bool] | None = None) -> list:
        """Describe of each pair: E_tau, D_tau and D_l once each on the whole batch."""
        b = s.trajectories(befores, self.limits.max_batch, "before")
        a = s.trajectories(afters, self.limits.max_batch, "after")
        if len(a) != len(b):
            raise InvalidInput(f"before holds {len(b)} trajectories and after {len(a)}; expected as many")
        n = len(b)
        both = np.concatenate([b, a])  # (2B, T, S)
        points = s.model.trajectory_encoder(both)
        recon = s.model.trajectory_decoder(points)
        familiarity = s.familiarity(both, recon, points)
        probs = s.model.feedback_decoder(points[n:] - points[:n])  # (B, V)
        familiarity = [f for half in s.predict_describe(familiarity[:n], familiarity[n:], probs, b, a, recon[:n],
                                                        recon[n:]) for f in half]
        vocab = s.domain.vocab
        labels = vocab.argmax(probs)
        outs = []
        for i in range(n):
            label = tuple(int(k) for k in labels[i])
            distributions = {g.name: probs[i, sl] for g, sl in zip(vocab.groups, vocab.slices)}
            confidence = math.prod(float(probs[i, sl][k]) for sl, k in zip(vocab.slices, label))
            out = self.Described(s.domain.name, s.by_label[label], distributions, confidence, points[i],
                                 points[n + i], familiarity[i], familiarity[n + i])
            out.change, out.sized_text = measured(s.domain, b[i], a[i])
            if self._recording(record, alive):
                out.recording = self._record_describe(s, b[i], a[i], out)
            outs.append(out)
        return outs

    def extrapolate_batch(self, s, trajectories: np.ndarray, texts: list[str], *, lambdas=None,
                          lambda_range=None, decoding: str = "anchored", verify: bool = False, record: bool = False,
                          alive: Callable[[], bool] | None = None) -> list:
        """Extrapolate of each item with the same λ values: one E_tau call and one D_tau call on B(1 + n)
        points."""
        taus = s.trajectories(trajectories, self.limits.max_batch)
        fbs = self.feedbacks(s, texts, len(taus))
        lam = self.resolve_lambdas(lambdas, lambda_range)
        s.check_decoding(decoding)
        before = s.model.trajectory_encoder(taus)  # (B, D)
        vectors = np.stack([fb.vector for fb in fbs])  # (B, D)
        points = (before[:, None] + lam[None, :, None].astype(np.float32) * vectors[:, None]).astype(np.float32)
        b, k = len(taus), len(lam)
        decoded = s.model.trajectory_decoder(np.concatenate([before, points.reshape(b * k, -1)]).astype(np.float32))
        recon, moved = decoded[:b], decoded[b:].reshape(b, k, *decoded.shape[1:])
        familiarity = s.familiarity(taus, recon, before)
        if decoding == "anchored":
            moved = anchor(s.domain.layout, taus[:, None], recon[:, None], moved)
        checks = []
        if verify:  # every item's every λ executed together
            checks = self._verify_all(s, np.repeat(taus, k, axis=0), moved.reshape(b * k, *moved.shape[2:]),
                                      [fb.label for fb in fbs for _ in range(k)],
                                      [float(v) * fb.lam for fb in fbs for v in lam], alive)
        outs = []
        for i, fb in enumerate(fbs):
            out = self.Extrapolated(s.domain.name, fb, lam, moved[i], points[i], s.domain.final_position(moved[i]),
                                    checks[i * k:(i + 1) * k], before[i], familiarity[i], decoding)
            if self._recording(record, alive):
                out.recording = self._record_extrapolate(s, taus[i], out)
            outs.append(out)
        return outs

    def feedbacks(self, s, texts: list[str], n: int) -> list:
        """A batch's feedback: one text for all ``n`` items, or one per item (each length-checked)."""
        if len(texts) not in (1, n):
            raise InvalidInput(f"{len(texts)} feedback texts for a batch of {n}; expected one for all or {n}")
        parsed = [self.feedback(s, t) for t in texts]
        return parsed * n if len(parsed) == 1 else parsed
