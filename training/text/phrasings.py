"""The evaluation phrasings (``training/data/phrasings/<domain>.tsv``): feedback written the way people and
language-model agents write it, each with what it means, its size class, its category and its split.

reacher rows give a direction (``up``, ``down-left``, ``stay``) or ``reject`` (the text must be refused:
it needs context or contradicts itself); nav2d rows give the exact cell change ``dx,dy`` or ``reject``.
The split is fixed in the file (``tune`` when sha1(text) % 3 == 0, else ``heldout``): calibration and any
tuning read ``tune`` rows only; the report scores ``heldout`` rows.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

DATA = Path(__file__).resolve().parents[1] / "data" / "phrasings"
SPLITS = ("tune", "heldout")
REJECT = "reject"
OFF_TOPIC = "off-topic"
"""The category of phrasings about no direction at all (calibration's negatives)."""


@dataclass(frozen=True)
class Phrasing:
    text: str
    # reacher: a direction name or "reject"; nav2d: "dx,dy" or "reject"
    meaning: str
    # small, plain, large, or mixed (clauses of different sizes)
    size: str
    category: str
    split: str

    @property
    def direction(self) -> tuple[int, int] | None:
        """(dx, dy) signs of what it asks for; None for a text that must be rejected."""
        if self.meaning == REJECT:
            return None
        if "," in self.meaning:
            dx, dy = (int(v) for v in self.meaning.split(","))
            return (int(dx > 0) - int(dx < 0), int(dy > 0) - int(dy < 0))
        m = self.meaning
        return (1 if "right" in m else -1 if "left" in m else 0, 1 if "up" in m else -1 if "down" in m else 0)

    @property
    def cells(self) -> tuple[int, int] | None:
        """nav2d: the exact cell change."""
        if "," not in self.meaning:
            return None
        dx, dy = (int(v) for v in self.meaning.split(","))
        return dx, dy


def load(domain: str, split: str | None = None) -> list[Phrasing]:
    path = DATA / f"{domain}.tsv"
    lines = [line for line in path.read_text().splitlines() if line and not line.startswith("#")]
    rows = list(csv.DictReader(lines, delimiter="\t", quoting=csv.QUOTE_NONE))
    out = [Phrasing(r["text"], r.get("direction") or r["cells"], r["size"], r["category"], r["split"]) for r in rows]
    bad = [p for p in out if p.split not in SPLITS]
    if bad:
        raise ValueError(f"{path}: rows with a split outside {SPLITS}: {bad[:3]}")
    return [p for p in out if split is None or p.split == split]
