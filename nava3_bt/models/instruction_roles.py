"""The roles words play in an instruction, from its grammar words alone (no per-object lists).

The reasoner needs three things besides the content words: which spans are negated ("not
the butter knife"), which object names stand in a verb's place ("watch the game"), and
whether a named object is one the user already has ("this apple core", "my phone") rather
than the one they ask for. All three are read off closed-class words (determiners,
pronouns, modals, negators), which hold for any object, so nothing here names an object.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from nava3_bt.models.instruction_text import STOPWORDS

_WORD = re.compile(r"[a-z0-9]+(?:'[a-z]+)?")
# Where a negated span stops: punctuation, a contrast or a new clause.
_CLAUSE_END = r"(?=$|[,.;!?]|\s+(?:but|i|i'd|i'll|i'm|i've|just|instead|so|and\s+i)\b)"
_NEGATION = re.compile(
    r"\b(?:not|no|never|without|except|forget|isn't|aren't|isnt|rather\s+than|instead\s+of"
    r"|other\s+than|(?:do|does|did|would|will)\s*n[o']?t|don't|dont|doesn't|won't|wont)"
    r"(?P<span>(?:\s+[a-z0-9']+)+?)" + _CLAUSE_END
)
# Two negations make a need: "won't sleep without her teddy" is "sleep with" it.
_DOUBLE_NEGATION = re.compile(
    r"\b(?:can't|cannot|can\s+not|cant|couldn't|won't|wont|will\s+not|never|don't|dont"
    r"|doesn't|didn't)\s+(?P<act>[^,.;!?]*?)\bwithout\b"
)
# "a plate won't do": the subject before the negation is the one refused.
_REFUSED_SUBJECT = re.compile(
    r"\b(?:a|an|the|that|this)\s+(?P<span>[a-z0-9']+(?:\s+[a-z0-9']+)?)\s+"
    r"(?:won't|will\s+not|wont|doesn't|does\s+not|isn't)\s+(?:do|work|help)\b"
)
# Verbs that only restate the request: what follows them is still negated ("don't want X").
_REQUEST_VERBS = frozenset(
    ["want", "need", "bring", "use", "give", "get", "take", "like", "have", "fetch", "grab", "mean"]
)
# A word in a verb's place: after these...
_BEFORE_VERB = frozenset(
    [
        "to",
        "i",
        "we",
        "you",
        "let's",
        "lets",
        "please",
        "can",
        "could",
        "will",
        "would",
        "should",
        "shall",
        "must",
        "might",
        "may",
        "i'd",
        "i'll",
        "we'll",
        "let's",
        "and",
        "then",
    ]
)
# ...and before a determiner or particle.
_AFTER_VERB = frozenset(
    [
        "the",
        "a",
        "an",
        "my",
        "your",
        "our",
        "his",
        "her",
        "their",
        "this",
        "that",
        "these",
        "those",
        "some",
        "it",
        "them",
        "up",
        "out",
    ]
)
# The user has it already: "this apple core", "these clothes", "my phone", "I have a ...".
HELD_DETERMINERS = frozenset(["this", "these", "my", "our"])
_HOLDING = re.compile(
    r"\b(?:i\s+have|i've\s+got|i\s+got|i'm\s+holding|i\s+am\s+holding|holding|i\s+bought"
    r"|i\s+made|i\s+picked|i\s+just|here's|here\s+is)\b"
)
# The user asks where the named thing is, or for it: then it is the goal even if it is theirs.
_LOCATE = re.compile(
    r"\b(?:where\s+(?:is|are|did|'s)|where's|find|fetch|bring|take\s+me|lead\s+me"
    r"|left|lost|forgot|misplaced|get\s+me|hand\s+me|pass\s+me|is\s+in|are\s+in|is\s+on)\b"
)


@dataclass(frozen=True)
class Roles:
    """What the grammar words say about an instruction (lower-cased)."""

    text: str
    positive: str  # the text without its negated spans
    negated: tuple[str, ...]  # the negated spans, request verbs stripped
    verbs: frozenset[str]  # words that stand in a verb's place here
    holding: bool  # "I have ...", "I'm holding ...": named objects are the user's
    locating: bool  # "where is", "I left my ...": the named object is the goal


def read_roles(instruction: str) -> Roles:
    text = " ".join(instruction.lower().replace("\u2019", "'").split())
    negated: list[str] = []

    def strip(match: re.Match[str]) -> str:
        words = match.group("span").split()
        while words and (words[0] in _REQUEST_VERBS or words[0] in ("to", "a", "an", "the")):
            words = words[1:]
        if words:
            negated.append(" ".join(words))
        return " "

    text_left = _REFUSED_SUBJECT.sub(strip, _DOUBLE_NEGATION.sub(r"\g<act>with", text))
    positive = " ".join(_NEGATION.sub(strip, text_left).split())
    return Roles(
        text=text,
        positive=positive,
        negated=tuple(negated),
        verbs=frozenset(_verb_words(positive)),
        holding=bool(_HOLDING.search(text)),
        locating=bool(_LOCATE.search(positive)),
    )


def _verb_words(text: str) -> list[str]:
    """Words between a subject/modal/"to" and a determiner: "(to) watch (the) game"."""
    words = _WORD.findall(text)
    out = []
    for i, word in enumerate(words):
        before = words[i - 1] if i > 0 else ""
        after = words[i + 1] if i + 1 < len(words) else ""
        if after in _AFTER_VERB and (before in _BEFORE_VERB or i == 0):
            out.append(word)
    return out


def determiner_before(text: str, phrase: str) -> str:
    """The determiner of the noun phrase ending in `phrase` ("" if none within 3 words)."""
    match = re.search(
        r"\b(?P<det>the|a|an|this|these|that|those|my|our|your|some|any)\b"
        r"(?:\s+[a-z0-9'-]+){0,3}?\s+" + re.escape(phrase) + r"\b",
        text,
    )
    return match.group("det") if match else ""


def acted_on(text: str, phrase: str) -> bool:
    """Whether `phrase` is an indefinite object of a content verb ("fry an egg").

    Any egg will do there, so the egg is material for the act and what serves the act
    (a pan) is the goal; "the plant in meeting room B" names one thing and is the goal.
    """
    match = re.search(
        r"\b(?P<verb>[a-z']+)\s+(?:a|an|some)\b(?:\s+[a-z0-9'-]+){0,2}?\s+"
        + re.escape(phrase)
        + r"\b",
        text,
    )
    return bool(match) and match.group("verb") not in STOPWORDS


def mask_phrase(text: str, phrase: str) -> str:
    """`text` with the noun phrase ending in `phrase` replaced by "it" (its role remains)."""
    masked = re.sub(
        r"\b(?:the|a|an|this|these|that|those|my|our|your|some|any)\b"
        r"(?:\s+[a-z0-9'-]+){0,3}?\s+" + re.escape(phrase) + r"\w*",
        "it",
        text,
        count=1,
    )
    if masked == text:
        masked = re.sub(r"\b" + re.escape(phrase) + r"\w*", "it", text, count=1)
    return masked
