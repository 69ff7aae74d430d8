"""Reasoning-VLM and Pointing-VLM over any OpenAI-compatible chat-completions endpoint
(GPT-4o, Qwen-VL-Max, vLLM, SGLang, LM Studio, Ollama), through the `openai` client.

Images go as base64 PNG data URLs. The API key is read from a named environment variable
and never logged; neither are image bytes. Replies and errors are redacted of the key (an
endpoint may echo the request's headers), so nothing downstream can print or record it.
"""

from __future__ import annotations

import base64
import json
import os
import socket
from dataclasses import dataclass, field
from typing import Any
from urllib.parse import urlparse

import cv2
import numpy as np

from nava3_bt.drivers.camera import RGBDFrame
from nava3_bt.errors import UserError
from nava3_bt.models.chat_reasoner import ChatReasoner, ModelError, user_message
from nava3_bt.models.goal_check import check_goal
from nava3_bt.models.interfaces import GoalInference, LocalView, PointingModel, RegionOption
from nava3_bt.models.point_conventions import preset
from nava3_bt.models.prompts import Prompts
from nava3_bt.redaction import redact, register_secret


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
    # Pointer only: the point-convention preset (models/point_conventions.py), which sets both
    # the answer format the prompt asks for and how the reply is read; RoboPoint's by default.
    convention: str = "normalized"
    verify: bool = True  # pointer only: a yes/no presence check before a detection is used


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
        register_secret(key)
        _check_reachable(self.endpoint.base_url)
        from openai import OpenAI

        self._client = OpenAI(
            base_url=self.endpoint.base_url,
            api_key=key,
            timeout=self.endpoint.timeout,
            max_retries=self.endpoint.max_retries,
        )

    def complete(self, messages: list[dict[str, Any]], json_reply: bool = False) -> str:
        try:
            return redact(self._complete(messages, json_reply))
        except ModelError as error:
            raise ModelError(redact(str(error))) from None

    def _complete(self, messages: list[dict[str, Any]], json_reply: bool) -> str:
        import openai

        options: dict[str, Any] = {}
        if json_reply and self.endpoint.json_mode:
            options["response_format"] = {"type": "json_object"}
        try:
            response = self._client.chat.completions.create(
                model=self.endpoint.model,
                messages=to_openai(messages),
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
            if _hung_up(exc):
                # It answered, then hung up: a crashed or overloaded server, not a wrong URL.
                raise ModelError(
                    f"{self.endpoint.model}: {self.endpoint.base_url} closed the connection"
                    f" before the reply was complete ({exc.__cause__})"
                ) from None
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


def _hung_up(error: BaseException) -> bool:
    """The server accepted the request and closed the connection mid-reply. By the transport's
    class names: the client's HTTP library (httpx or its successor) is its own business."""
    cause = error.__cause__ or error.__context__
    while cause is not None:
        if type(cause).__name__ in ("RemoteProtocolError", "ReadError", "ProtocolError"):
            return True
        cause = cause.__cause__ or cause.__context__
    return False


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


def to_openai(messages: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Neutral chat messages (images as arrays) as OpenAI content parts (images as data URLs)."""
    out = []
    for message in messages:
        content = message["content"]
        if isinstance(content, list):
            content = [image_part(p["image"]) if p["type"] == "image" else p for p in content]
        out.append({"role": message["role"], "content": content})
    return out


class OpenAIPointer(PointingModel):
    name = "openai"
    OPTIONS = OpenAIEndpoint

    @classmethod
    def from_config(cls, options, *, prompts, embedder_factory) -> OpenAIPointer:
        return cls(OpenAIChat(OpenAIEndpoint(**options)), prompts)

    def __init__(self, chat: OpenAIChat, prompts: Prompts | None = None) -> None:
        self.chat = chat
        self.prompts = prompts or Prompts()
        self.name = f"openai:{chat.endpoint.model}"
        self.preset = preset(chat.endpoint.convention)
        self.convention = self.preset.convention.value
        self.verifies = chat.endpoint.verify
        self.usage = chat.usage

    def point(self, frame: RGBDFrame, query: str) -> str:
        text = self.prompts.point.format(query=query, format=self.preset.suffix)
        return self.chat.complete([user_message(text, frame.rgb)])

    def exploration_point(self, view: LocalView, target: str) -> str:
        text = self.prompts.exploration_point.format(target=target, format=self.preset.suffix)
        return self.chat.complete([user_message(text, view.image)])

    def verify(self, frame: RGBDFrame, query: str) -> str:
        return self.chat.complete(
            [user_message(self.prompts.verify.format(query=query), frame.rgb)]
        )


class OpenAIReasoner(ChatReasoner):
    """The chat reasoner over an OpenAI-compatible endpoint."""

    OPTIONS = OpenAIEndpoint

    @classmethod
    def from_config(cls, options, *, prompts, embedder_factory) -> OpenAIReasoner:
        return cls(OpenAIChat(OpenAIEndpoint(**options)), prompts)

    def __init__(self, chat: OpenAIChat, prompts: Prompts | None = None) -> None:
        super().__init__(chat, prompts, name=f"openai:{chat.endpoint.model}")

    def infer_goal(
        self, instruction: str, regions: list[RegionOption], global_view: np.ndarray | None
    ) -> GoalInference:
        goal = super().infer_goal(instruction, regions, global_view)
        check_goal(self.name, goal, regions)  # nonsense is a failure: the fallback answers
        return goal
