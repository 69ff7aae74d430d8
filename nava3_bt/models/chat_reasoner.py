"""The Reasoning-VLM over any chat model (an OpenAI-compatible endpoint or a local checkpoint)."""

from __future__ import annotations

import json
import re
from typing import Any, Protocol

import numpy as np

from nava3_bt.models.interfaces import (
    Decision,
    ExplorationRecord,
    GoalInference,
    LocalView,
    ReasoningModel,
    RegionOption,
)
from nava3_bt.models.prompts import Prompts


class ModelError(RuntimeError):
    """A model call that failed: transport, HTTP status, timeout, or an empty or unusable reply."""


class Chat(Protocol):
    """What a reasoner needs of a model: messages in, text out."""

    def complete(self, messages: list[dict[str, Any]], json_reply: bool = False) -> str: ...


def user_message(text: str, image: np.ndarray | None = None) -> dict[str, Any]:
    """A user turn; the image (RGB array) is converted by each chat backend as it needs."""
    content: list[dict[str, Any]] = [{"type": "text", "text": text}]
    if image is not None:
        content.insert(0, {"type": "image", "image": image})
    return {"role": "user", "content": content}


class ChatReasoner(ReasoningModel):
    """NavA3's Reasoning-VLM over any chat model: the paper's global prompt with the view,
    then a structured extraction; the continue/switch question on the local map."""

    def __init__(self, chat: Chat, prompts: Prompts | None = None, name: str = "chat") -> None:
        self.chat = chat
        self.prompts = prompts or Prompts()
        self.name = name
        self.usage = getattr(chat, "usage", None)  # token counts, when the chat keeps them

    def infer_goal(
        self, instruction: str, regions: list[RegionOption], global_view: np.ndarray | None
    ) -> GoalInference:
        labels = [r.label for r in regions]
        listing = ", ".join(labels)
        first = user_message(
            self.prompts.global_reasoning.format(instruction=instruction, regions=listing),
            global_view,
        )
        thinking = self.chat.complete([first])
        history = [first, {"role": "assistant", "content": thinking}]
        try:
            extracted = self._extract_json(history, listing)
            target = str(extracted["object"]).strip()
            query = str(extracted.get("query") or target).strip()
            ranked = _canonical(extracted.get("regions", []), labels)
            alternatives = extracted.get("alternatives")
        except (ModelError, KeyError, TypeError):
            # The demo's way: two follow-up questions, for models without JSON.
            target = (
                self.chat.complete([*history, user_message(self.prompts.extraction_object)])
                .strip()
                .strip(".")
            )
            answer = self.chat.complete(
                [*history, user_message(self.prompts.extraction_region.format(regions=listing))]
            )
            ranked = _in_reply_order(answer, labels)
            query = target
            alternatives = None
        if not target:
            raise ModelError("the model named no object")
        ranked += [
            label for label in labels if label not in ranked and _level(regions, label) == "room"
        ]
        # Chat models give no probabilities: alternatives carry 0.0, the target 1.0.
        others = [str(a).strip() for a in (alternatives if isinstance(alternatives, list) else [])]
        others = [a for a in others if a and a.lower() != target.lower()][:2]
        return GoalInference(
            target_object=target,
            query=query,
            ranked_regions=tuple(ranked),
            rationale=thinking,
            raw_reply=thinking,
            candidates=((target, 1.0), *((a, 0.0) for a in others)) if others else (),
        )

    def _extract_json(self, history: list[dict[str, Any]], listing: str) -> dict[str, Any]:
        reply = self.chat.complete(
            [*history, user_message(self.prompts.extraction.format(regions=listing))],
            json_reply=True,
        )
        match = re.search(r"\{.*\}", reply, re.DOTALL)
        if match is None:
            raise ModelError("no JSON object in the extraction reply")
        try:
            data = json.loads(match.group(0))
        except json.JSONDecodeError:
            raise ModelError("malformed JSON in the extraction reply") from None
        if not isinstance(data, dict) or "object" not in data:
            raise ModelError("the extraction reply has no 'object'")
        return data

    def rerank(
        self,
        goal: GoalInference,
        remaining: list[str],
        history: list[ExplorationRecord],
        global_view: np.ndarray | None,
    ) -> tuple[str, ...]:
        """Ask again, with the searches so far, which of the remaining regions to try next."""
        if len(remaining) < 2:
            return tuple(remaining)
        prompt = self.prompts.rerank.format(
            target=goal.target_object,
            query=goal.query,
            history=history_summary(history),
            regions=", ".join(remaining),
        )
        reply = self.chat.complete([user_message(prompt, global_view)], json_reply=True)
        return _reranked(reply, remaining)

    def decide(
        self,
        goal: GoalInference,
        region: str,
        history: list[ExplorationRecord],
        local_view: LocalView | None,
        waypoints_left: int,
    ) -> Decision:
        here = [h for h in history if h.region == region]
        summary = (
            "; ".join(f"({h.waypoint[0]:.1f}, {h.waypoint[1]:.1f}) {h.outcome}" for h in here)
            or "none"
        )
        prompt = self.prompts.decide.format(
            target=goal.target_object,
            query=goal.query,
            region=region,
            waypoints=len(here),
            history=summary,
        )
        reply = self.chat.complete([user_message(prompt, local_view.image if local_view else None)])
        words = reply.strip().lower().split()
        action = "continue" if words and words[0].strip(".,:!") == "continue" else "switch"
        return Decision(action, reply.strip())


def history_summary(history: list[ExplorationRecord]) -> str:
    """The searches so far, per region in order: waypoints and what happened at each."""
    regions: dict[str, list[ExplorationRecord]] = {}
    for record in history:
        regions.setdefault(record.region, []).append(record)
    return (
        "; ".join(
            f"{region} at {len(records)} waypoint(s): "
            + ", ".join(f"({r.waypoint[0]:.1f}, {r.waypoint[1]:.1f}) {r.outcome}" for r in records)
            for region, records in regions.items()
        )
        or "nothing yet"
    )


def _canonical(names: object, labels: list[str]) -> list[str]:
    """The model's region names as the map spells them, in the model's order: models change
    case and spacing ("tea room" for "Tea Room"); names not on the map are dropped."""
    by_key = {" ".join(label.lower().split()): label for label in labels}
    ranked: list[str] = []
    for name in names if isinstance(names, list) else []:
        label = by_key.get(" ".join(str(name).lower().split()))
        if label is not None and label not in ranked:
            ranked.append(label)
    return ranked


def _in_reply_order(answer: str, labels: list[str]) -> list[str]:
    """The labels a free-text answer names, in the order it names them (not map order);
    a label inside a longer named label ("Room" in "Tea Room") is not counted there."""
    text = " ".join(answer.lower().split())
    hits: list[tuple[int, int, str]] = []
    for label in sorted(labels, key=len, reverse=True):
        key = " ".join(label.lower().split())
        for match in re.finditer(rf"(?<![a-z0-9]){re.escape(key)}(?![a-z0-9])", text):
            span = (match.start(), match.end())
            if not any(s <= span[0] and span[1] <= e for s, e, _ in hits):
                hits.append((*span, label))
    ranked: list[str] = []
    for _, _, label in sorted(hits):
        if label not in ranked:
            ranked.append(label)
    return ranked


def _reranked(reply: str, remaining: list[str]) -> tuple[str, ...]:
    """The remaining regions in the order the reply gives (JSON, else the names in its text);
    any the reply leaves out follow in their previous order."""
    ranked: list[str] = []
    match = re.search(r"\{.*\}", reply, re.DOTALL)
    if match is not None:
        try:
            data = json.loads(match.group(0))
            ranked = _canonical(data.get("regions") if isinstance(data, dict) else None, remaining)
        except json.JSONDecodeError:
            ranked = []
    if not ranked:
        ranked = _in_reply_order(reply, remaining)
    if not ranked:
        raise ModelError("the re-ranking reply names none of the remaining regions")
    return (*ranked, *(r for r in remaining if r not in ranked))


def _level(regions: list[RegionOption], label: str) -> str:
    return next((r.level for r in regions if r.label == label), "room")
