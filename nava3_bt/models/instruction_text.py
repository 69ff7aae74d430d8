"""Plain-text handling of instructions: content words, stems, spatial qualifiers."""

from __future__ import annotations

import re

# Function words and request verbs: they say nothing about which object is wanted.
_STOPWORD_TEXT = """a an the i me my we our you your it its this that these those to of for in on at by
with and or but so please could would can will shall should may might must want wants wanted
need needs like get go find bring give help let lets some any is are was were be been am do does
did have has had there here just really very much also now then up out off"""
STOPWORDS = frozenset(_STOPWORD_TEXT.split())
# "a cup of coffee" means coffee: the measure noun is not the thing wanted.
MEASURE = re.compile(
    r"\b(?:a|one|some)?\s*(?:cup|glass|bottle|bowl|piece|slice|bit|mug|plate|can)s?\s+of\b"
)
SIDE_OF = re.compile(r"(?:on|at|in|to)\s+the\s+(?:left|right|far|near|back|front)\b")
SPATIAL = re.compile(
    r"\b(?P<phrase>(?:(?:on|at|in|to)\s+the\s+(?:left|right|far|near|back|front)(?:\s+(?:side|end|corner|part))?\s+of"
    r"|to\s+the\s+(?:left|right)\s+of|in\s+front\s+of|behind|next\s+to|beside|by|near|close\s+to|opposite"
    r"|on\s+top\s+of|under|in|on|inside)\s+(?:the\s+)?[a-z][a-z ]*?)(?=$|[,.;!?]|\s+(?:and|so|because|please)\b)"
)


def stem(word: str) -> str:
    """A deliberately crude stemmer: enough to match plurals and verb forms."""
    for suffix, replacement in (
        ("ies", "y"),
        ("ves", "f"),
        ("ing", ""),
        ("es", ""),
        ("ed", ""),
        ("s", ""),
    ):
        if word.endswith(suffix) and len(word) - len(suffix) >= 3:
            return word[: -len(suffix)] + replacement
    return word


def content_tokens(text: str) -> list[str]:
    words = re.findall(r"[a-z0-9]+", MEASURE.sub(" ", text.lower()))
    return [stem(w) for w in words if w not in STOPWORDS]


def spatial_qualifier(text: str, places: list[str] | None = None) -> str:
    """The instruction's spatial qualifier ("on the left side of the tea room"), or "".

    Bare "in"/"on" phrases count only when all they name is a place in `places` or a window,
    so that "turn on the light" is not a location and "turn on the TV in meeting room B" is
    "in meeting room b", not "on the tv in meeting room b". Phrases may start inside one
    another: every word is a candidate start, left to right, and a bare phrase holding a
    shorter bare one that also names a place gives way to it (the innermost place: "write on
    the whiteboard in meeting room A" is "in meeting room a", so the query does not repeat
    the whiteboard).
    """
    lowered = text.lower().strip()
    found: list[tuple[int, int, str, bool]] = []  # start, end, phrase, bare
    for start in (m.start() for m in re.finditer(r"\b[a-z]", lowered)):
        match = SPATIAL.match(lowered, start)
        if match is None:
            continue
        phrase = match.group("phrase").strip()
        head = phrase.split()[0]
        bare = head in ("in", "on", "inside") and not SIDE_OF.match(phrase)
        if bare and not _only_a_place(phrase, places or []):
            continue
        found.append((match.start("phrase"), match.end("phrase"), phrase, bare))
    if not found:
        return ""
    start, end, phrase, bare = found[0]
    if bare:
        inner = [f for f in found[1:] if f[3] and f[0] < end]
        if inner:
            phrase = inner[-1][2]
    return phrase


def _only_a_place(phrase: str, places: list[str]) -> bool:
    """Every content word of the phrase belongs to one place's name (or is "window")."""
    tokens = set(content_tokens(phrase)) - {"window"}
    if len(tokens) < len(set(content_tokens(phrase))):
        return not tokens
    return bool(tokens) and any(
        tokens <= set(content_tokens(p)) for p in places if content_tokens(p)
    )
