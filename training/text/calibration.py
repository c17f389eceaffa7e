"""Calibrating the encoder's reading on the tune phrasings (never the held-out ones).

The phrases calibrated on are direction phrases as the rules leave them: the direction phrase of every
tune phrasing with one clause that the lexicon cannot read word for word, with its true direction (reversed back when the
clause is a correction), and the tune off-topic phrasings, which must be refused. The temperature
minimises the direction phrases' negative log-likelihood; the probability threshold and the least score
(``min_score``) together maximise correct readings minus ``WRONG_COST`` times wrong or off-topic ones
among the accepted (a wrong move is worse than a question back).
"""

from __future__ import annotations

import numpy as np

from nudge.errors import InvalidInput
from nudge.feedback import FILLER, STAY, SYNONYMS
from nudge.text.rules import clauses_of, lexicon_direction, parse_clause, words
from training.text import phrasings

WRONG_COST = 4.0
TEMPERATURES = np.geomspace(0.002, 0.5, 60)
THRESHOLDS = np.round(np.arange(0.30, 0.91, 0.05), 2)
MIN_SCORES = np.round(np.arange(0.30, 0.71, 0.02), 2)


def encoder_phrases(domain: str = "reacher", split: str = "tune") -> list[tuple[str, tuple[int, int] | None]]:
    """(direction phrase, its true direction) for every one-clause phrasing the lexicon cannot read; the
    off-topic phrasings with None (they must be refused)."""
    out = []
    for p in phrasings.load(domain, split):
        if p.category == phrasings.OFF_TOPIC:
            out.append((" ".join(words(p.text)), None))
            continue
        if p.direction is None:
            continue
        try:
            parts = clauses_of(p.text)
            clauses = [parse_clause(c, sized=False) for c in parts]
        except InvalidInput:
            continue
        clauses = [c for c in clauses if c.phrase]
        if len(clauses) != 1 or clauses[0].negated:
            continue
        # phrases the lexicon reads word for word never reach the encoder; those it reads only by their
        # direction words among unknown ones stay in: at serve time the rules take them, but they are the
        # bulk of the evidence of how the encoder reads a direction phrase (5 tune phrases remain otherwise)
        # the grammar's own words (direction words, stay words, fillers) are what the lexicon reads for
        # sure; the rules' wider table of courtesy words must not thin the evidence as it grows
        if all(w in SYNONYMS or w in STAY or w in FILLER for w in clauses[0].phrase.split()):
            continue
        try:
            lexicon_direction(clauses[0].phrase)
        except InvalidInput:  # a contradiction: the rules refuse it before any encoder
            continue
        c = clauses[0]
        d = (-p.direction[0], -p.direction[1]) if c.reversed else p.direction
        out.append((c.phrase, d))
    return out


def calibrate(encoder) -> tuple[float, float, float, dict]:
    """-> (temperature, threshold, min_score, what was measured) for a ``nudge.text.encoder.TextEncoder``."""
    everything = encoder_phrases()
    if not any(d is not None for _, d in everything):
        raise ValueError("no tune phrasings reach the encoder; the phrasings file is missing rows")
    all_scores = encoder.scores(encoder.embed([p for p, _ in everything]))
    on_topic = np.array([d is not None for _, d in everything])
    pairs = [pd for pd in everything if pd[1] is not None]
    truth = np.array([encoder.directions.index(d) for _, d in pairs])
    scores = all_scores[on_topic]
    nll = []
    for t in TEMPERATURES:
        s = scores / t
        s = s - s.max(axis=1, keepdims=True)
        logp = s - np.log(np.exp(s).sum(axis=1, keepdims=True))
        nll.append(-logp[np.arange(len(truth)), truth].mean())
    temperature = float(TEMPERATURES[int(np.argmin(nll))])
    p = encoder.probabilities_of(all_scores, temperature)
    conf, best_score = p.max(axis=1), all_scores.max(axis=1)
    right = np.zeros(len(everything), bool)
    right[on_topic] = p[on_topic].argmax(axis=1) == truth
    best = (-np.inf, 0.0, 0.0)
    for th in THRESHOLDS:
        for ms in MIN_SCORES:
            accepted = (conf >= th) & (best_score >= ms)
            u = (right & accepted).sum() - WRONG_COST * (~right & accepted).sum()
            if u > best[0]:
                best = (u, float(th), float(ms))
    _, threshold, min_score = best
    accepted = (conf >= threshold) & (best_score >= min_score)
    return temperature, threshold, min_score, {
        "tune_phrases": int(on_topic.sum()), "tune_off_topic": int((~on_topic).sum()),
        "top1_accuracy": round(float(right[on_topic].mean()), 4),
        "accepted": round(float(accepted[on_topic].mean()), 4),
        "accepted_accuracy": round(float(right[accepted & on_topic].mean()) if (accepted & on_topic).any() else 0.0, 4),
        "off_topic_refused": round(float(1 - accepted[~on_topic].mean()) if (~on_topic).any() else 1.0, 4),
        "nll": round(float(min(nll)), 4)}
