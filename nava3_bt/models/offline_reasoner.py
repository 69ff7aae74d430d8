"""The offline Reasoning-VLM: knowledge base + sentence embeddings + room priors, no network.

It reads the instruction, not the image. The target is the candidate object whose names
and needs best match the instruction, by sentence embeddings (all-MiniLM-L6-v2, shipped
in a PyPI package) plus a lexical match against the knowledge base. Regions are ranked by
where the object usually is: the knowledge base's rooms, AI2-THOR's human-written
placement annotations (the `procthor` wheel), and embedding similarity to the scene's own
labels; a region the instruction names comes first. Spatial qualifiers go into the
pointing query.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

import numpy as np

from nava3_bt.models.instruction_text import content_tokens, spatial_qualifier
from nava3_bt.models.interfaces import (
    Decision,
    ExplorationRecord,
    GoalInference,
    LocalView,
    ReasoningModel,
    RegionOption,
)
from nava3_bt.models.object_knowledge import ObjectKnowledge, knowledge_base, lookup
from nava3_bt.models.sentence_embeddings import SentenceEmbedder

NAME_WEIGHT = 3.0
NEED_WEIGHT = 2.0
LEXICAL_WEIGHT = 0.1  # lexical score units (about 0-10) relative to cosine similarity (0-1)
LABEL_SIMILARITY_WEIGHT = 0.5  # embedding similarity of object and region label, as a weak prior
MIN_SIMILARITY = 0.3  # below this, with no word in common, nothing known serves the request
# Words too generic to tie a region label to a room type.
GENERIC_PLACE_WORDS = frozenset(
    {"room", "area", "side", "left", "right", "end", "corner", "part", "floor"}
)
PLACEMENT_ROOMS = {
    "inKitchens": "kitchen",
    "inLivingRooms": "living room",
    "inBedrooms": "bedroom",
    "inBathrooms": "bathroom",
}


class UnknownInstruction(ValueError):
    """Nothing in the instruction relates to any candidate object."""


@dataclass(frozen=True)
class Candidate:
    """An object the reasoner may choose: the caller's name for it and what it knows of it."""

    name: str
    words: str
    entry: ObjectKnowledge | None

    @property
    def texts(self) -> tuple[str, ...]:
        names = self.entry.names if self.entry else ()
        needs = self.entry.needs if self.entry else ()
        return tuple(dict.fromkeys([self.words, *names, *needs]))


def split_name(name: str) -> str:
    """ "CoffeeMachine" / "coffee_machine" -> "coffee machine"."""
    text = name.replace("_", " ").replace("-", " ")
    spaced = re.sub(r"(?<=[a-z0-9])(?=[A-Z])|(?<=[A-Z])(?=[A-Z][a-z])", " ", text)
    return " ".join(spaced.lower().split())


@lru_cache(maxsize=1)
def placement_priors() -> dict[str, dict[str, float]]:
    """object words -> room type -> 0 (never), 1 (sometimes), 2 (usually), from procthor."""
    try:
        text = (
            resources.files("procthor") / "databases" / "placement-annotations.json"
        ).read_text()
    except (ModuleNotFoundError, FileNotFoundError):
        return {}
    data = json.loads(text)
    priors: dict[str, dict[str, float]] = {}
    for key, room in PLACEMENT_ROOMS.items():
        for object_type, value in data.get(key, {}).items():
            if value is not None:
                priors.setdefault(split_name(object_type), {})[room] = float(value)
    return priors


class OfflineReasoner(ReasoningModel):
    name = "offline"

    @classmethod
    def from_config(cls, options, *, prompts, embedder_factory) -> OfflineReasoner:
        return cls(embedder=embedder_factory())

    def __init__(
        self,
        *,
        embedder: SentenceEmbedder | None = None,
        vocabulary: list[str] | None = None,
        knowledge: tuple[ObjectKnowledge, ...] | None = None,
    ) -> None:
        self.embedder = embedder
        self.knowledge = knowledge or knowledge_base()
        self.closed_vocabulary = bool(vocabulary)
        if vocabulary:
            self.candidates = [
                Candidate(name, split_name(name), lookup(split_name(name))) for name in vocabulary
            ]
        else:
            self.candidates = [Candidate(e.name, e.name, e) for e in self.knowledge]

    def infer_goal(
        self, instruction: str, regions: list[RegionOption], global_view: np.ndarray | None
    ) -> GoalInference:
        text = " ".join(instruction.split())
        if not text:
            raise UnknownInstruction("the instruction is empty")
        qualifier = spatial_qualifier(text, [r.label for r in regions])
        object_text = text.lower().replace(qualifier, " ").strip() if qualifier else text
        best, score = self._choose(object_text)
        if score <= 0.0:
            raise UnknownInstruction(f"no known object serves {instruction!r}")
        ranked, named = self._rank_regions(best, regions, text)
        query = f"{best.words} {qualifier}".strip()
        rationale = self._rationale(text, best, set(content_tokens(object_text)), ranked, named)
        return GoalInference(
            target_object=best.name,
            query=query,
            ranked_regions=tuple(ranked),
            rationale=rationale,
            raw_reply=rationale,
        )

    def decide(
        self,
        goal: GoalInference,
        region: str,
        history: list[ExplorationRecord],
        local_view: LocalView | None,
        waypoints_left: int,
    ) -> Decision:
        here = [h for h in history if h.region == region]
        if waypoints_left > 0:
            return Decision(
                "continue",
                f"{goal.target_object} not seen after {len(here)} waypoint(s) in {region};"
                f" {waypoints_left} more to try",
            )
        return Decision(
            "switch",
            f"{region} explored at {len(here)} waypoint(s) without seeing {goal.target_object}",
        )

    # -- the target object -------------------------------------------------------------
    def _choose(self, object_text: str) -> tuple[Candidate, float]:
        """The best candidate and its score; a score <= 0 means nothing fits."""
        tokens = set(content_tokens(object_text))
        lexical = np.array([self._lexical(c, tokens) for c in self.candidates])
        if self.embedder is None:
            best = int(np.argmax(lexical))
            return self.candidates[best], float(lexical[best])
        semantic = self._semantic(object_text)
        scores = semantic + LEXICAL_WEIGHT * lexical
        best = int(np.argmax(scores))
        if not self.closed_vocabulary and lexical[best] <= 0.0 and semantic[best] < MIN_SIMILARITY:
            return self.candidates[best], 0.0  # open vocabulary: say so rather than guess
        return self.candidates[best], float(scores[best])

    def _semantic(self, object_text: str) -> np.ndarray:
        assert self.embedder is not None
        texts = [t for c in self.candidates for t in c.texts]
        vectors = self.embedder.encode([object_text, *texts])
        similarity = vectors[1:] @ vectors[0]
        scores, start = [], 0
        for candidate in self.candidates:
            count = len(candidate.texts)
            scores.append(float(similarity[start : start + count].max()))
            start += count
        return np.asarray(scores)

    @staticmethod
    def _lexical(candidate: Candidate, tokens: set[str]) -> float:
        def best(phrases: tuple[str, ...], weight: float) -> float:
            top = 0.0
            for phrase in phrases:
                words = set(content_tokens(phrase))
                if words:
                    hits = len(words & tokens)
                    top = max(top, weight * hits * hits / len(words))
            return top

        entry = candidate.entry
        names = (candidate.words, *(entry.names if entry else ()))
        return best(names, NAME_WEIGHT) + (best(entry.needs, NEED_WEIGHT) if entry else 0.0)

    # -- the regions -------------------------------------------------------------------
    def _rank_regions(
        self, target: Candidate, regions: list[RegionOption], text: str
    ) -> tuple[list[str], list[str]]:
        tokens = set(content_tokens(text))
        named = [
            r.label for r in regions if (words := set(content_tokens(r.label))) and words <= tokens
        ]
        # A finer region named in full ("left side of the tea room") beats its room.
        named.sort(key=lambda label: -len(content_tokens(label)))
        rooms = [r for r in regions if r.level == "room"]
        priors = [self._room_prior(target, r.label) for r in rooms]
        if self.embedder is not None and rooms:
            vectors = self.embedder.encode([target.words, *(r.label for r in rooms)])
            priors = [
                p + LABEL_SIMILARITY_WEIGHT * float(v @ vectors[0])
                for p, v in zip(priors, vectors[1:], strict=True)
            ]
        order = sorted(range(len(rooms)), key=lambda i: -priors[i])
        ranked = list(dict.fromkeys([*named, *(rooms[i].label for i in order)]))
        return ranked, named

    @staticmethod
    def _room_prior(target: Candidate, label: str) -> float:
        """How usual the object is in a room with this label: KB rooms first, then procthor's."""
        words = set(content_tokens(label)) - GENERIC_PLACE_WORDS
        if not words:
            return 0.0
        entry = target.entry
        if entry is not None:
            for rank, room in enumerate(entry.rooms):
                room_words = set(content_tokens(room)) - GENERIC_PLACE_WORDS
                if room_words and (room_words <= words or words <= room_words):
                    return 2.0 + (len(entry.rooms) - rank) / len(entry.rooms)
        placements = placement_priors().get(target.words) or (
            placement_priors().get(entry.name) if entry else None
        )
        if placements:
            for room, value in placements.items():
                if set(content_tokens(room)) - GENERIC_PLACE_WORDS <= words:
                    return value
        return 0.0

    @staticmethod
    def _rationale(
        text: str, target: Candidate, tokens: set[str], ranked: list[str], named: list[str]
    ) -> str:
        entry = target.entry
        serves = (
            next((n for n in entry.needs if set(content_tokens(n)) & tokens), None)
            if entry
            else None
        )
        why = f"it serves '{serves}'" if serves else "it best matches the request"
        rooms = ", ".join(entry.rooms[:3]) if entry else "places like the ones ranked first"
        where = (
            f"the instruction names {named[0]}"
            if named
            else f"{target.words}s are usually found in {rooms}"
        )
        if not ranked:
            return f"To do '{text}' I should find a {target.words}: {why}; they are usually in {rooms}."
        order = ", then ".join(ranked[:3])
        return (
            f"To do '{text}' I should find a {target.words}: {why}. Search {order}, since {where}."
        )
