"""A chain of Reasoning-VLMs: when one fails, the next answers, and the reason is kept."""

from __future__ import annotations

import dataclasses

import numpy as np

from nava3_bt.models.chat_reasoner import ModelError
from nava3_bt.models.interfaces import (
    Decision,
    ExplorationRecord,
    GoalInference,
    LocalView,
    ReasoningModel,
    RegionOption,
)


class FallbackReasoner(ReasoningModel):
    def __init__(self, chain: list[ReasoningModel]) -> None:
        if not chain:
            raise ValueError("a fallback chain needs at least one reasoner")
        self.chain = chain
        self.name = " -> ".join(m.name for m in chain)
        self.fallbacks: list[str] = []  # why each fallback happened, for the run's record

    def infer_goal(
        self, instruction: str, regions: list[RegionOption], global_view: np.ndarray | None
    ) -> GoalInference:
        goal, note = self._first(lambda m: m.infer_goal(instruction, regions, global_view))
        return dataclasses.replace(goal, rationale=f"{note}{goal.rationale}") if note else goal

    def decide(
        self,
        goal: GoalInference,
        region: str,
        history: list[ExplorationRecord],
        local_view: LocalView | None,
        waypoints_left: int,
    ) -> Decision:
        decision, note = self._first(
            lambda m: m.decide(goal, region, history, local_view, waypoints_left)
        )
        return (
            dataclasses.replace(decision, rationale=f"{note}{decision.rationale}")
            if note
            else decision
        )

    def rerank(self, goal, remaining, history, global_view) -> tuple[str, ...]:
        return self._first(lambda m: m.rerank(goal, remaining, history, global_view))[0]

    def _first(self, ask):
        reasons = []
        for model in self.chain:
            try:
                answer = ask(model)
            except Exception as exc:  # any backend failure moves down the chain
                reasons.append(f"{model.name} failed ({exc})")
                continue
            note = f"[{'; '.join(reasons)}; answered by {model.name}] " if reasons else ""
            if reasons:
                self.fallbacks.append(note.strip())
            return answer, note
        raise ModelError("; ".join(reasons))
