"""The offline Reasoning-VLM: a knowledge-base reasoner that needs no network or weights.

It reads the instruction, not the image: the target object is the knowledge-base object
whose names and needs best cover the instruction's content words; regions are ranked by
the object's usual rooms matched against the scene's own region labels, with any region
the instruction names first; spatial qualifiers go into the pointing query.
"""

from __future__ import annotations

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
from nava3_bt.models.object_knowledge import ObjectKnowledge, knowledge_base

NAME_WEIGHT = 3.0
NEED_WEIGHT = 2.0
# Words too generic to tie a region label to a room type.
GENERIC_PLACE_WORDS = frozenset(
    {"room", "area", "side", "left", "right", "end", "corner", "part", "floor"}
)


class UnknownInstruction(ValueError):
    """Nothing in the instruction relates to any known object."""


class OfflineReasoner(ReasoningModel):
    name = "offline"

    def __init__(self, knowledge: tuple[ObjectKnowledge, ...] | None = None) -> None:
        self.knowledge = knowledge or knowledge_base()

    def infer_goal(
        self, instruction: str, regions: list[RegionOption], global_view: np.ndarray | None
    ) -> GoalInference:
        text = instruction.strip()
        if not text:
            raise UnknownInstruction("the instruction is empty")
        places = [r.label for r in regions]
        qualifier = spatial_qualifier(text, places)
        object_text = text.lower().replace(qualifier, " ") if qualifier else text
        tokens = set(content_tokens(object_text))
        scored = sorted(
            ((self._score(entry, tokens), i, entry) for i, entry in enumerate(self.knowledge)),
            key=lambda s: (-s[0], s[1]),
        )
        best_score, _, best = scored[0]
        if best_score <= 0.0:
            raise UnknownInstruction(f"no known object serves {instruction!r}")
        ranked, named = self._rank_regions(best, regions, text)
        query = f"{best.name} {qualifier}".strip()
        rationale = self._rationale(text, best, tokens, ranked, named)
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
                f"{goal.target_object} not seen after {len(here)} waypoint(s) in {region}; "
                f"{waypoints_left} more to try here",
            )
        return Decision(
            "switch",
            f"{region} explored at {len(here)} waypoint(s) without seeing {goal.target_object}",
        )

    @staticmethod
    def _score(entry: ObjectKnowledge, tokens: set[str]) -> float:
        def best(phrases: tuple[str, ...], weight: float) -> float:
            top = 0.0
            for phrase in phrases:
                words = set(content_tokens(phrase))
                if words:
                    hits = len(words & tokens)
                    top = max(top, weight * hits * hits / len(words))
            return top

        return best(entry.names, NAME_WEIGHT) + best(entry.needs, NEED_WEIGHT)

    @staticmethod
    def _rank_regions(
        entry: ObjectKnowledge, regions: list[RegionOption], text: str
    ) -> tuple[list[str], list[str]]:
        tokens = set(content_tokens(text))
        named = [
            r.label for r in regions if (words := set(content_tokens(r.label))) and words <= tokens
        ]
        # A finer region named in full ("left side of the tea room") beats its room.
        named.sort(key=lambda label: -len(content_tokens(label)))

        def prior(region: RegionOption) -> float:
            label = set(content_tokens(region.label)) - GENERIC_PLACE_WORDS
            for rank, room in enumerate(entry.rooms):
                words = set(content_tokens(room)) - GENERIC_PLACE_WORDS
                if words and (words <= label or (label and label <= words)):
                    return float(len(entry.rooms) - rank)
            return 0.0

        rooms = [r for r in regions if r.level == "room"]
        by_prior = sorted(rooms, key=lambda r: -prior(r))
        ranked = list(dict.fromkeys([*named, *(r.label for r in by_prior)]))
        return ranked, named

    @staticmethod
    def _rationale(
        text: str, entry: ObjectKnowledge, tokens: set[str], ranked: list[str], named: list[str]
    ) -> str:
        serves = next((n for n in entry.needs if set(content_tokens(n)) & tokens), None)
        why = f"it serves '{serves}'" if serves else "the instruction names it"
        where = (
            f"the instruction names {named[0]}"
            if named
            else f"{entry.name}s are usually found in {', '.join(entry.rooms[:3])}"
        )
        order = ", then ".join(ranked[:3])
        return f"To do '{text}' I should find a {entry.name}: {why}. Search {order}, since {where}."
