"""The place an instruction puts its target in: "the cup on the window side of the workstation".

The map knows where "the window side of the workstation" is; an image does not. A pointer
asked for "cup" from a waypoint there points at the cup it sees best, which may stand in
the next room: the executive, not the pointer, keeps the search to the place named
(behaviours/point_target.py drops claims outside it). Backend-independent: computed from
the instruction and the map's labels, whatever reasoner inferred the goal.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

from nava3_bt.models.instruction_text import content_tokens
from nava3_bt.models.interfaces import RegionOption

# A place named to say where the target is NOT ("not the meeting room one") is no place to
# keep the search to.
NEGATION = re.compile(r"\b(?:not|no|never|except|instead|rather|other\s+than)\b|n't\b")


def label_words(label: str) -> set[str]:
    """A label's content words, with an identifier that ends it ("Meeting Room A", "Lab 2"):
    the article "a" is no content word, but in a label it tells two rooms apart."""
    words = set(content_tokens(label))
    last = label.split()[-1].lower() if label.split() else ""
    if len(last) == 1 or last.isdigit():
        words.add(last)
    return words


def _names(text: str, tokens: set[str], label: str) -> bool:
    words = label_words(label)
    if not words:
        return False
    if words - set(content_tokens(label)):  # an identifier: only the name in full names it
        phrase = r"\s+".join(re.escape(w) for w in label.lower().split())
        return re.search(rf"\b{phrase}\b", text) is not None
    return words <= tokens


def regions_named(text: str, labels: Sequence[str]) -> list[str]:
    """Labels the text names: every content word of the label is in it ("the balcony's north
    end" names "north end of the balcony"), or, for a label ending in an identifier, the
    label in full ("meeting room B" does not name "Meeting Room A"). Finest (most words)
    first."""
    lowered = " ".join(text.lower().split())
    tokens = set(content_tokens(text))
    named = [label for label in labels if _names(lowered, tokens, label)]
    return sorted(named, key=lambda label: -len(label_words(label)))


def named_place(instruction: str, regions: Sequence[RegionOption]) -> str:
    """The one region the instruction puts its target in, or "" when it names none, names
    places apart from each other (two rooms), or negates ("not the one in the tea room").

    Names are whole labels (every content word of "window side of the workstation"); a
    label whose words all lie in another one named is part of that name ("Workstation" and
    "Corridor" in "corridor side of the workstation"), not a place named besides.
    """
    if NEGATION.search(instruction.lower()):
        return ""
    named = regions_named(instruction, [r.label for r in regions])
    words = {label: label_words(label) for label in named}
    whole = [a for a in named if not any(b != a and words[a] < words[b] for b in named)]
    return whole[0] if len(whole) == 1 else ""
