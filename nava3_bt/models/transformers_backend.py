"""Pointing-VLM in-process: a local Qwen2.5-VL-family checkpoint (NaviAfford, RoboPoint-style
fine-tunes, Qwen2.5-VL-7B) loaded once with transformers.

The prompt asks for the `convention` preset's format (default "resized": Qwen2.5-VL's native
grounding, pixels of the resized model input) and the reply is read the same way; the backend
rescales with the size the processor actually used (`image_grid_thw`) and hands the leaves
absolute pixels of the original image.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from nava3_bt.drivers.camera import RGBDFrame
from nava3_bt.errors import UserError
from nava3_bt.models.chat_reasoner import ChatReasoner, user_message
from nava3_bt.models.interfaces import LocalView, PointingModel
from nava3_bt.models.point_conventions import preset
from nava3_bt.models.point_parsing import Convention, PointParseError, format_points, parse_points
from nava3_bt.models.prompts import Prompts

DTYPES = ("float32", "bfloat16", "float16")


@dataclass(frozen=True)
class LocalCheckpoint:
    path: Path
    dtype: str = "bfloat16"
    device: str = "cpu"
    min_pixels: int = 4 * 28 * 28
    max_pixels: int = 1280 * 28 * 28  # caps the visual tokens a 640x480 frame costs
    max_new_tokens: int = 128
    # Pointer only: the point-convention preset (models/point_conventions.py): the format the
    # prompt asks for and the way the reply is read. Qwen2.5-VL's native grounding by default.
    convention: str = Convention.RESIZED.value
    verify: bool = True  # pointer only: a yes/no presence check before a detection is used


class QwenVL:
    """A loaded checkpoint: chat template, processor, `generate` under inference_mode."""

    @classmethod
    def from_options(cls, options: dict[str, Any]) -> QwenVL:
        """From a models-file section's checked options (`path` may start with ~)."""
        return cls(LocalCheckpoint(**{**options, "path": Path(options["path"]).expanduser()}))

    def __init__(self, checkpoint: LocalCheckpoint) -> None:
        if not (checkpoint.path / "config.json").is_file():
            raise UserError(f"checkpoint directory {checkpoint.path} has no config.json")
        if checkpoint.dtype not in DTYPES:
            raise UserError(f"unknown dtype {checkpoint.dtype!r}: use one of {', '.join(DTYPES)}")
        import torch
        from transformers import AutoProcessor, Qwen2_5_VLForConditionalGeneration

        self.checkpoint = checkpoint
        self._torch = torch
        self.processor = AutoProcessor.from_pretrained(
            checkpoint.path,
            min_pixels=checkpoint.min_pixels,
            max_pixels=checkpoint.max_pixels,
            use_fast=False,
        )
        self.model = Qwen2_5_VLForConditionalGeneration.from_pretrained(
            checkpoint.path, torch_dtype=getattr(torch, checkpoint.dtype)
        ).to(checkpoint.device)
        self.model.eval()
        self._lock = threading.Lock()  # one generation at a time per model

    def inputs(self, messages: list[dict[str, Any]]):
        """Processor inputs for neutral chat messages (images as RGB arrays)."""
        from PIL import Image

        images, chat = [], []
        for message in messages:
            content = message["content"]
            if isinstance(content, list):
                parts = []
                for part in content:
                    if part["type"] == "image":
                        images.append(Image.fromarray(part["image"]))
                        parts.append({"type": "image"})
                    else:
                        parts.append({"type": "text", "text": part["text"]})
                content = parts
            chat.append({"role": message["role"], "content": content})
        prompt = self.processor.apply_chat_template(chat, add_generation_prompt=True)
        batch = self.processor(text=[prompt], images=images or None, return_tensors="pt")
        return batch.to(self.checkpoint.device)

    def run(self, batch) -> str:
        with self._lock, self._torch.inference_mode():
            output = self.model.generate(
                **batch, max_new_tokens=self.checkpoint.max_new_tokens, do_sample=False
            )
        return self.processor.batch_decode(
            output[:, batch["input_ids"].shape[1] :], skip_special_tokens=True
        )[0]

    def complete(self, messages: list[dict[str, Any]], json_reply: bool = False) -> str:
        """The `Chat` protocol, for the reasoner."""
        return self.run(self.inputs(messages))

    def generate(self, image: np.ndarray, text: str) -> tuple[str, tuple[int, int]]:
        """One image and a question: the reply and the (height, width) the model saw."""
        batch = self.inputs([user_message(text, image)])
        _, grid_h, grid_w = (int(v) for v in batch["image_grid_thw"][0])
        patch = self.processor.image_processor.patch_size
        return self.run(batch), (grid_h * patch, grid_w * patch)


class TransformersPointer(PointingModel):
    name = "transformers"
    convention = Convention.ABSOLUTE.value  # replies are converted before they leave
    OPTIONS = LocalCheckpoint

    @classmethod
    def from_config(cls, options, *, prompts, embedder_factory) -> TransformersPointer:
        return cls(QwenVL.from_options(options), prompts)

    def __init__(self, model: QwenVL, prompts: Prompts | None = None) -> None:
        self.qwen = model
        self.prompts = prompts or Prompts()
        self.name = f"transformers:{model.checkpoint.path.name}"
        self.preset = preset(model.checkpoint.convention)
        self.verifies = model.checkpoint.verify

    def point(self, frame: RGBDFrame, query: str) -> str:
        return self._ask(
            frame.rgb, self.prompts.point.format(query=query, format=self.preset.suffix)
        )

    def exploration_point(self, view: LocalView, target: str) -> str:
        text = self.prompts.exploration_point.format(target=target, format=self.preset.suffix)
        return self._ask(view.image, text)

    def verify(self, frame: RGBDFrame, query: str) -> str:
        return self.qwen.generate(frame.rgb, self.prompts.verify.format(query=query))[0]

    def _ask(self, image: np.ndarray, text: str) -> str:
        reply, input_size = self.qwen.generate(image, text)
        height, width = image.shape[:2]
        try:
            parsed = parse_points(
                reply, width, height, self.preset.convention, input_size=input_size
            )
        except PointParseError:
            return reply  # unreadable: the leaf sees it as such, retries, moves on
        return format_points(list(parsed.points)) if parsed.points else "[]"


class TransformersReasoner(ChatReasoner):
    """The chat reasoner on a local checkpoint."""

    OPTIONS = LocalCheckpoint

    @classmethod
    def from_config(cls, options, *, prompts, embedder_factory) -> TransformersReasoner:
        return cls(QwenVL.from_options(options), prompts)

    def __init__(self, model: QwenVL, prompts: Prompts | None = None) -> None:
        super().__init__(model, prompts, name=f"transformers:{model.checkpoint.path.name}")
