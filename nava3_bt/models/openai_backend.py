"""Reasoning-VLM and Pointing-VLM over any OpenAI-compatible chat-completions endpoint
(GPT-4o, Qwen-VL-Max, vLLM, SGLang, LM Studio, Ollama), through the `openai` client.

Images go as base64 PNG data URLs. The API key is read from a named environment variable
and never logged; neither are image bytes.
"""

from __future__ import annotations

import base64
import json
import os
import re
import socket
from dataclasses import dataclass, field
from typing import Any
from urllib.parse import urlparse

import cv2
import numpy as np

from nava3_bt.drivers.camera import RGBDFrame
from nava3_bt.errors import UserError
from nava3_bt.models.interfaces import (
    Decision,
    ExplorationRecord,
    GoalInference,
    LocalView,
    PointingModel,
    ReasoningModel,
    RegionOption,
)
from nava3_bt.models.prompts import Prompts


class ModelError(RuntimeError):
    """A model call that failed: transport, HTTP status, timeout, or an empty or unusable reply."""


@dataclass(frozen=True)
class OpenAIEndpoint:
    base_url: str = "https://api.openai.com/v1"
    model: str = "gpt-4o"
    api_key_env: str = "OPENAI_API_KEY"
    timeout: float = 30.0  # s per request
    max_retries: int = 2  # with the client's exponential backoff; honours Retry-After
    max_tokens: int = 400
    temperature: float = 0.0
    json_mode: bool = True  # ask for JSON with response_format when extracting
    convention: str = "normalized"  # how the pointing replies' coordinates are to be read


@dataclass
class Usage:
    prompt_tokens: int = 0
    completion_tokens: int = 0


@dataclass
class OpenAIChat:
    """One endpoint: checked at start-up, then text + image chat completions."""

    endpoint: OpenAIEndpoint
    usage: Usage = field(default_factory=Usage)

    def __post_init__(self) -> None:
        key = os.environ.get(self.endpoint.api_key_env)
        if not key:
            raise UserError(
                f"the API key variable {self.endpoint.api_key_env} is not set (endpoint {self.endpoint.base_url})"
            )
        _check_reachable(self.endpoint.base_url)
        from openai import OpenAI

        self._client = OpenAI(
            base_url=self.endpoint.base_url,
            api_key=key,
            timeout=self.endpoint.timeout,
            max_retries=self.endpoint.max_retries,
        )

    def complete(self, messages: list[dict[str, Any]], json_reply: bool = False) -> str:
        import openai

        options: dict[str, Any] = {}
        if json_reply and self.endpoint.json_mode:
            options["response_format"] = {"type": "json_object"}
        try:
            response = self._client.chat.completions.create(
                model=self.endpoint.model,
                messages=messages,
                max_tokens=self.endpoint.max_tokens,
                temperature=self.endpoint.temperature,
                **options,
            )
        except openai.APITimeoutError:
            raise ModelError(
                f"{self.endpoint.model}: no reply within {self.endpoint.timeout:g} s"
            ) from None
        except openai.APIStatusError as exc:
            raise ModelError(f"{self.endpoint.model}: HTTP {exc.status_code}") from None
        except openai.APIConnectionError as exc:
            raise ModelError(
                f"{self.endpoint.model}: cannot reach {self.endpoint.base_url} ({exc})"
            ) from None
        except (openai.APIResponseValidationError, json.JSONDecodeError, ValueError) as exc:
            raise ModelError(
                f"{self.endpoint.model}: unreadable response ({type(exc).__name__})"
            ) from None
        choices = getattr(response, "choices", None)
        if not choices:
            raise ModelError(f"{self.endpoint.model}: the response has no choices")
        text = choices[0].message.content if choices[0].message is not None else None
        if not text:
            raise ModelError(f"{self.endpoint.model}: the reply is empty")
        if response.usage is not None:
            self.usage.prompt_tokens += response.usage.prompt_tokens or 0
            self.usage.completion_tokens += response.usage.completion_tokens or 0
        return text


def _check_reachable(base_url: str) -> None:
    """Fail at start-up, before the robot moves, when nothing listens at the endpoint."""
    parsed = urlparse(base_url)
    if parsed.scheme not in ("http", "https") or not parsed.hostname:
        raise UserError(f"model endpoint {base_url!r} is not an http(s) URL")
    port = parsed.port or (443 if parsed.scheme == "https" else 80)
    try:
        with socket.create_connection((parsed.hostname, port), timeout=3.0):
            pass
    except OSError as exc:
        raise UserError(
            f"model endpoint {base_url} refuses connections ({exc.strerror or exc})"
        ) from None


def image_part(image: np.ndarray) -> dict[str, Any]:
    """An RGB image as an OpenAI `image_url` content part (base64 PNG data URL)."""
    ok, png = cv2.imencode(".png", cv2.cvtColor(image, cv2.COLOR_RGB2BGR))
    if not ok:
        raise ModelError("cannot encode the image as PNG")
    return {
        "type": "image_url",
        "image_url": {"url": "data:image/png;base64," + base64.b64encode(png).decode()},
    }


def user(text: str, image: np.ndarray | None = None) -> dict[str, Any]:
    content: list[dict[str, Any]] = [{"type": "text", "text": text}]
    if image is not None:
        content.insert(0, image_part(image))
    return {"role": "user", "content": content}


class OpenAIReasoner(ReasoningModel):
    name = "openai"

    def __init__(self, chat: OpenAIChat, prompts: Prompts | None = None) -> None:
        self.chat = chat
        self.prompts = prompts or Prompts()
        self.name = f"openai:{chat.endpoint.model}"

    def infer_goal(
        self, instruction: str, regions: list[RegionOption], global_view: np.ndarray | None
    ) -> GoalInference:
        labels = [r.label for r in regions]
        listing = ", ".join(labels)
        first = user(
            self.prompts.global_reasoning.format(instruction=instruction, regions=listing),
            global_view,
        )
        thinking = self.chat.complete([first])
        history = [first, {"role": "assistant", "content": thinking}]
        try:
            extracted = self._extract_json(history, listing)
            target = str(extracted["object"]).strip()
            query = str(extracted.get("query") or target).strip()
            ranked = [r for r in extracted.get("regions", []) if r in labels]
        except (ModelError, KeyError, TypeError):
            # The demo's way: two follow-up questions, for models without JSON.
            target = (
                self.chat.complete([*history, user(self.prompts.extraction_object)])
                .strip()
                .strip(".")
            )
            answer = self.chat.complete(
                [*history, user(self.prompts.extraction_region.format(regions=listing))]
            )
            ranked = [label for label in labels if label.lower() in answer.lower()]
            query = target
        if not target:
            raise ModelError("the model named no object")
        ranked += [
            label for label in labels if label not in ranked and _level(regions, label) == "room"
        ]
        return GoalInference(
            target_object=target,
            query=query,
            ranked_regions=tuple(ranked),
            rationale=thinking,
            raw_reply=thinking,
        )

    def _extract_json(self, history: list[dict[str, Any]], listing: str) -> dict[str, Any]:
        reply = self.chat.complete(
            [*history, user(self.prompts.extraction.format(regions=listing))], json_reply=True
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
        reply = self.chat.complete([user(prompt, local_view.image if local_view else None)])
        words = reply.strip().lower().split()
        action = "continue" if words and words[0].strip(".,:!") == "continue" else "switch"
        return Decision(action, reply.strip())


class OpenAIPointer(PointingModel):
    name = "openai"

    def __init__(self, chat: OpenAIChat, prompts: Prompts | None = None) -> None:
        self.chat = chat
        self.prompts = prompts or Prompts()
        self.name = f"openai:{chat.endpoint.model}"
        self.convention = chat.endpoint.convention

    def point(self, frame: RGBDFrame, query: str) -> str:
        return self.chat.complete([user(self.prompts.point.format(query=query), frame.rgb)])

    def exploration_point(self, view: LocalView, target: str) -> str:
        return self.chat.complete(
            [user(self.prompts.exploration_point.format(target=target), view.image)]
        )


def _level(regions: list[RegionOption], label: str) -> str:
    return next((r.level for r in regions if r.label == label), "room")
