"""Size words: how much of a feedback a caller asks for, as λ on the feedback vector.

A text's size words ("a bit", "much", "way further") fall in one of three classes; the class gives λ, the
factor on E_l(f) that Adjust applies (``z + λ E_l(f)``) and that Extrapolate multiplies with each of its
own λ. The table, and what each class moved the reacher's fingertip when it was chosen, is in
docs/feedback.md (``python -m tools.feedback_eval``):

==========  =====  ==============================================================================
 class       λ     words
==========  =====  ==============================================================================
 small       0.5   a bit, a little, slightly, a touch, a tad, somewhat, a hair, marginally, ...
 plain       1.0   no size word (also "more", "further", "again": they repeat the step)
 large       2.0   much, way, a lot, far, lots, significantly, considerably, a great deal, ...
==========  =====  ==============================================================================

Why 0.5 and 2: the reacher's data moves the target one STEP (5 cm) per feedback; the judging rule calls a
change a move from 0.35 of a step (nudge.judging), so half a step is the least size that is still a move
every time, and two steps is what "a lot" means to a person watching a 20 cm reach without leaving the
region the decoder was trained on (Extrapolate's own λ up to 10 is the caller's explicit choice). nav2d
counts cells exactly instead: with no number its move is one cell (the grid's least), "a lot" is
``NAV2D_LARGE_CELLS`` cells, and "a bit more than 5" is 6 (:data:`RELATIVE`).
"""

from __future__ import annotations

SMALL, PLAIN, LARGE = "small", "plain", "large"
CLASSES = (SMALL, PLAIN, LARGE)
LAMBDA = {SMALL: 0.5, PLAIN: 1.0, LARGE: 2.0}
"""λ of each size class (see the module docstring for why)."""
NAV2D_LARGE_CELLS = 5
"""Cells of a nav2d move that names no number but a large size word ("a lot further left")."""

SIZE_WORDS: dict[str, str] = {
    **{w: SMALL for w in (
        "a bit", "a little", "a little bit", "a wee bit", "a tiny bit", "a bit more", "a little more",
        "a touch", "a tad", "a hair", "a smidge", "a smidgen", "a notch", "a nudge", "a fraction", "a few cm",
        "slightly", "somewhat", "marginally", "barely", "a trifle", "mildly", "gently", "subtly", "lightly",
        "tiny", "little", "bit", "tad", "touch", "smidge", "fractionally", "half", "half as much", "minimally",
        "just a bit", "only a bit", "ever so slightly", "a tiny amount", "a small amount", "a little way",
        "a bit further", "a little further", "a little farther", "a bit farther", "not much", "not too much",
        "a hint", "a shade", "a skosh", "not too far", "not too much", "not very far", "small", "a small",
    )},
    **{w: LARGE for w in (
        "much", "way", "a lot", "far", "lots", "a great deal", "a good deal", "a ton", "tons", "loads",
        "heaps", "a whole lot", "a lot more", "much more", "way more", "far more", "significantly",
        "considerably", "substantially", "greatly", "massively", "hugely", "dramatically", "drastically",
        "strongly", "heavily", "very much", "really far", "very far", "much further", "way further", "far further",
        "a long way",
        "twice", "twice as much", "twice as far", "double", "big", "large", "largely", "plenty", "lot",
        "all the way", "seriously", "majorly", "loads more", "tons more", "miles",
    )},
    **{w: PLAIN for w in ("more", "further", "farther", "again", "some more", "a step", "one step", "even more")},
}
"""Every size word or phrase and its class. Longer phrases win over their parts ("a little more" is one
small phrase, not "little" and "more")."""

RELATIVE: dict[str, int] = {
    "a bit more than": 1, "a little more than": 1, "slightly more than": 1, "just over": 1,
    "a bit over": 1, "more than": 1, "over": 0,
    "a bit less than": -1, "a little less than": -1, "slightly less than": -1, "just under": -1,
    "less than": -1, "fewer than": -1, "under": -1, "almost": -1, "nearly": -1,
    "about": 0, "around": 0, "roughly": 0, "approximately": 0, "some": 0, "exactly": 0, "precisely": 0,
    "at least": 0, "at most": 0,
}
"""nav2d: a phrase before a number and the cells it adds ("a bit more than 5 right" = 6 right). "a lot more
than N" doubles N (:data:`RELATIVE_DOUBLE`)."""
RELATIVE_DOUBLE = ("a lot more than", "much more than", "way more than", "far more than")


def lambda_of(size: str) -> float:
    return LAMBDA[size]


def strongest(classes: list[str]) -> str:
    """The size of a clause that names several ("just a bit, really"): small wins over large when both are
    there (a hedge), else the one named; plain when none."""
    if SMALL in classes:
        return SMALL
    if LARGE in classes:
        return LARGE
    return PLAIN
